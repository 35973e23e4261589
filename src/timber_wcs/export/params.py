"""Read back ``output_parameters.yaml`` for export and push, validated key by key.

A BASE is only handed on when the file is complete, says ``verdict: ok``, and its X Y Z A B C agree with the
4x4 ``quality.world_T_wcs`` it was computed from (a hand edit of one of them is caught here).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..io.yamlio import as_float, as_matrix, load_yaml, require
from ..kuka import xyzabc_to_matrix
from ..transforms import check_transform

KEYS = ("X", "Y", "Z", "A", "B", "C", "Width", "Height")


@dataclass(frozen=True)
class MeasuredBase:
    """A measured KUKA BASE: ``xyzabc`` mm/deg in the robot world frame, section mm."""

    xyzabc: tuple[float, float, float, float, float, float]
    width_mm: float
    height_mm: float
    world_T_wcs: np.ndarray
    verdict: str
    section_y_range_mm: tuple[float, float] | None = None
    section_z_range_mm: tuple[float, float] | None = None
    quality: dict[str, Any] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.verdict == "ok"


def read_output_parameters(path: str | Path) -> MeasuredBase:
    src = str(path)
    data = load_yaml(path, "output parameters")
    vals = [as_float(require(data, k, src), k, src) for k in KEYS]
    quality = data.get("quality")
    if not isinstance(quality, dict):
        raise InputError(f"{src}: missing or malformed 'quality' block")
    units = data.get("units", {})
    if not isinstance(units, dict) or units.get("X Y Z Width Height") != "mm" or units.get("A B C") != "deg":
        raise InputError(f"{src}: 'units' must say mm for X Y Z Width Height and deg for A B C")
    verdict = str(quality.get("verdict", "missing"))
    M = as_matrix(require(quality, "world_T_wcs", f"{src}: quality"), "quality.world_T_wcs", src)
    M = check_transform(M, f"{src}: 'quality.world_T_wcs'")
    K = xyzabc_to_matrix(vals[:6])
    if np.abs(K[:3, 3] - M[:3, 3]).max() > 1e-3 or np.abs(K[:3, :3] - M[:3, :3]).max() > 1e-5:
        raise InputError(f"{src}: X Y Z A B C do not match quality.world_T_wcs — the file was edited or corrupted")
    for k, v in (("Width", vals[6]), ("Height", vals[7])):
        if not (1.0 < v < 2000.0):
            raise InputError(f"{src}: '{k}' = {v} mm is not a plausible section size")

    def rng(key: str) -> tuple[float, float] | None:
        r = quality.get(key)
        return None if r is None else (float(r[0]), float(r[1]))

    return MeasuredBase(tuple(vals[:6]), vals[6], vals[7], M, verdict, rng("section_y_range_mm"),
                        rng("section_z_range_mm"), quality, data.get("provenance") or {})
