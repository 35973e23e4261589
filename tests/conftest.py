"""Shared test helpers: simulated scans are cached per session (rendering a full scan takes ~1.5 s)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

FIXTURES = Path(__file__).parent / "fixtures"
SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@lru_cache(maxsize=16)
def sim_scan(seed: int, **kwargs):
    from timber_wcs.sim import simulate_scan

    return simulate_scan(seed, **kwargs)


def wcs_errors(result, truth) -> dict[str, float]:
    """Origin (mm), axis (deg) and section (mm) errors of a result against simulator truth."""
    T, M = truth.world_T_wcs, result.world_T_wcs

    def ang(i: int) -> float:
        return float(np.degrees(np.arccos(np.clip(M[:3, i] @ T[:3, i], -1, 1))))

    return {
        "origin_mm": float(np.linalg.norm(M[:3, 3] - T[:3, 3])),
        "x_deg": ang(0), "y_deg": ang(1), "z_deg": ang(2),
        "width_mm": result.width_mm - truth.section.width_mm,
        "height_mm": result.height_mm - truth.section.height_mm,
    }


@pytest.fixture
def sim():
    return sim_scan
