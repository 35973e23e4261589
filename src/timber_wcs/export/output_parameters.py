"""``output_parameters.yaml``: the measured BASE and section for the Grasshopper / KUKA|prc step.

Top level holds exactly ``X Y Z A B C Width Height`` (mm, degrees; what the Grasshopper component reads)
plus ``units``, ``quality`` and ``provenance``.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..io.yamlio import write_yaml_atomic
from ..wcs.settings import SolverSettings
from ..wcs.solver import WcsResult

SCHEMA_VERSION = 1
HEADER = """timber-wcs measured workpiece coordinate system (KUKA BASE) and cross-section.
X Y Z: mm, in the robot world/base frame; A B C: degrees, R = Rz(A)·Ry(B)·Rx(C).
WCS datum: origin = intersection of the end, top and camera-side face planes; z = outward normal of the
top face; x = along the top/side edge into the material; y = z × x.
Width (along y) and Height (along z), mm, through the centre of the section in the end plane."""


def _r(v: float, nd: int) -> float:
    return float(round(float(v), nd))


def output_parameters(result: WcsResult, provenance: dict[str, Any], settings: SolverSettings) -> dict[str, Any]:
    X, Y, Z, A, B, C = result.xyzabc
    q = result.quality
    sec = result.section.section
    quality = {
        "verdict": "ok",
        "world_T_wcs": np.round(result.world_T_wcs, 9).tolist(),
        "section_y_range_mm": [_r(v, 3) for v in sec.y_range_mm],
        "section_z_range_mm": [_r(v, 3) for v in sec.z_range_mm],
        "section_corners_yz_mm": (np.round(sec.corners_yz, 3) + 0.0).tolist(),  # + 0.0: no "-0.0"
        "planes": {k: {"rms_mm": _r(v["rms_mm"], 4), "inliers": v["inliers"]} for k, v in q["planes"].items()},
        "squareness_deg": {k.removesuffix("_deg"): _r(v, 3) for k, v in q["squareness"].items()},
        "sigma_1": {
            "origin_mm": _r(q["sigma"]["origin_mm"], 4),
            "origin_xyz_mm": [_r(v, 4) for v in q["sigma"]["origin_xyz_mm"]],
            "x_axis_deg": _r(q["sigma"]["x_axis_deg"], 4),
            "y_axis_deg": _r(q["sigma"]["y_axis_deg"], 4),
            "z_axis_deg": _r(q["sigma"]["z_axis_deg"], 4),
            "width_mm": _r(q["sigma"]["width_mm"], 4),
            "height_mm": _r(q["sigma"]["height_mm"], 4),
        },
        "points": q["points"],
        "height_from": q.get("height_from"),
        "section_fit": {k: (_r(v, 4) if isinstance(v, float) else v) for k, v in q["section_fit"].items()
                        if k not in ("y_range_mm", "z_range_mm")},
    }
    prov = {
        "schema_version": SCHEMA_VERSION,
        "software": f"timber-wcs {__version__}",
        "computed_at": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        **provenance,
        "timings_s": {k: _r(v, 4) for k, v in result.timings_s.items()},
        "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(settings).items()},
    }
    return {
        "X": _r(X, 4), "Y": _r(Y, 4), "Z": _r(Z, 4),
        "A": _r(A, 5), "B": _r(B, 5), "C": _r(C, 5),
        "Width": _r(result.width_mm, 3), "Height": _r(result.height_mm, 3),
        "units": {"X Y Z Width Height": "mm", "A B C": "deg", "frame": "robot world/base"},
        "quality": quality,
        "provenance": prov,
    }


def write_output_parameters(path: str | Path, data: dict[str, Any]) -> Path:
    return write_yaml_atomic(path, data, HEADER)
