"""``calibration_results.yaml``: the camera transform, its residuals and verdict; validated when read."""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import CalibrationError, InputError
from ..io.yamlio import as_matrix, load_yaml, require, write_yaml_atomic
from ..transforms import check_transform

KEY = {"eye-in-hand": "flange_T_camera", "eye-to-hand": "base_T_camera"}


@dataclass(frozen=True)
class Calibration:
    mode: str
    transform: np.ndarray  # flange_T_camera or base_T_camera, mm
    verdict: str
    camera_id: str | None
    data: dict[str, Any]


def write_results(path: str | Path, data: dict[str, Any]) -> Path:
    header = ("timber-wcs camera-to-robot calibration. Matrices 4x4, mm. eye-in-hand: flange_T_camera maps camera\n"
              "points into the flange frame; eye-to-hand: base_T_camera maps them into the robot base.")
    return write_yaml_atomic(path, data, header)


def results_dict(mode: str, X: np.ndarray, Z: np.ndarray, method: str, per_pose: list[dict], summary: dict,
                 verdict: str, reasons: list[str], board: dict, camera_id: str | None, extra: dict) -> dict:
    return {
        "schema_version": 1,
        "mode": mode,
        KEY[mode]: np.round(X, 9).tolist(),
        ("base_T_board" if mode == "eye-in-hand" else "flange_T_board"): np.round(Z, 9).tolist(),
        "units": {"length": "mm", "angle": "deg"},
        "method": method,
        "verdict": verdict,
        "reasons": reasons,
        "summary": summary,
        "per_pose": per_pose,
        "board": board,
        "camera_id": camera_id,
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "software": f"timber-wcs {__version__}",
        **extra,
    }


def read_calibration(path: str | Path, require_ok: bool = True, camera_id: str | None = None) -> Calibration:
    """Validated calibration: shape, rigid rotation, mm (not metres), verdict, camera."""
    src = str(path)
    d = load_yaml(path, "calibration results")
    mode = require(d, "mode", src)
    if mode not in KEY:
        raise InputError(f"{src}: 'mode' must be eye-in-hand or eye-to-hand, got {mode!r}")
    M = check_transform(as_matrix(require(d, KEY[mode], src), KEY[mode], src), f"{src}: '{KEY[mode]}'")
    t = float(np.linalg.norm(M[:3, 3]))
    if mode == "eye-in-hand" and t < 5.0:
        raise CalibrationError(f"{src}: camera offset from the flange is {t:.3g} — looks like metres, must be mm")
    if mode == "eye-to-hand" and t < 20.0:
        raise CalibrationError(f"{src}: camera {t:.3g} from the robot base — looks like metres, must be mm")
    verdict = str(d.get("verdict", "missing"))
    if require_ok and verdict == "fail":
        raise CalibrationError(f"{src}: calibration verdict is 'fail' ({'; '.join(d.get('reasons', []))}) — "
                               "calibrate again before measuring")
    cam = d.get("camera_id")
    if camera_id is not None and cam is not None and str(cam) != str(camera_id):
        raise CalibrationError(f"{src}: made for camera {cam!r}, but the connected camera is {camera_id!r}")
    return Calibration(mode, M, verdict, None if cam is None else str(cam), d)
