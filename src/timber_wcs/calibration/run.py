"""``wcs calibrate``: dataset -> detections -> hand-eye solve -> residuals and a verdict."""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import CalibrationError, ConfigError, TimberWcsError
from ..io.yamlio import load_yaml
from ..transforms import invert
from .boards import BoardSpec, board_from_dict
from .dataset import load_capture, read_dataset
from .detect import detect_board
from .handeye import solve_hand_eye

DEFAULTS = {"mode": "eye-in-hand", "board": {"kind": "checkerboard", "cols": 9, "rows": 6, "square_mm": 30.0},
            "min_poses": 4, "recommended_poses": 10, "residual_mm_warn": 0.5, "residual_mm_fail": 2.0,
            "residual_deg_warn": 0.1, "residual_deg_fail": 0.5, "min_axis_spread": 0.15, "outlier_mad": 4.0}


def load_calibration_settings(path: Path | None) -> dict[str, Any]:
    s = dict(DEFAULTS)
    if path is not None:
        d = load_yaml(path, "calibration settings").get("calibration", {})
        unknown = set(d) - set(DEFAULTS)
        if unknown:
            raise ConfigError(f"{path}: unknown calibration setting(s) {sorted(unknown)}")
        s |= d
    return s


@dataclass(frozen=True)
class CalibrationOutcome:
    mode: str
    X: np.ndarray
    Z: np.ndarray
    method: str
    per_pose: list[dict]
    summary: dict
    verdict: str
    reasons: list[str]
    board: BoardSpec
    initial: dict = field(default_factory=dict)


def axis_spread(A: list[np.ndarray]) -> float:
    """2nd / 1st singular value of the (angle-weighted) axes of the relative rotations between stops.

    Near 0 when every motion turns about (nearly) the same axis: X is then not determined (degenerate).
    """
    axes = []
    for i in range(len(A)):
        for j in range(i + 1, len(A)):
            rv = Rotation.from_matrix(A[i][:3, :3].T @ A[j][:3, :3]).as_rotvec()
            if np.linalg.norm(rv) > np.radians(2):
                axes.append(rv)
    if len(axes) < 2:
        return 0.0
    s = np.linalg.svd(np.array(axes), compute_uv=False)
    return float(s[1] / s[0]) if s[0] > 0 else 0.0


def calibrate(records, mode: str, settings: dict[str, Any], log=lambda m: print(m, file=sys.stderr)
              ) -> CalibrationOutcome:
    if mode not in ("eye-in-hand", "eye-to-hand"):
        raise ConfigError(f"mode must be eye-in-hand or eye-to-hand, got {mode!r}")
    board = board_from_dict(settings["board"], "calibration settings")
    t_norm = np.median([np.linalg.norm(r.base_T_flange[:3, 3]) for r in records])
    if t_norm < 5.0:
        raise CalibrationError(f"flange positions are {t_norm:.3g} from the base on median — looks like metres; "
                               "base_T_flange must be in mm")
    A, B, C, per_pose = [], [], [], []
    n = len(records)
    for k, r in enumerate(records, 1):
        info: dict[str, Any] = {"pose": r.index}
        if r.camera_T_board is not None:
            B_i, corners = r.camera_T_board, None
            if np.linalg.norm(r.camera_T_board[:3, 3]) < 5.0:
                raise CalibrationError(f"pose {r.index}: camera_T_board translation looks like metres; must be mm")
        else:
            try:
                cloud = load_capture(r.capture)
                det = detect_board(cloud.rgb, cloud.xyz, board)
            except TimberWcsError as exc:
                info["skipped"] = str(exc)
                per_pose.append(info)
                log(f"[{k:>2}/{n}] pose {r.index}: skipped — {exc}")
                continue
            B_i, corners = det.camera_T_board, (det.corners_camera, det.model_ids)
            info |= {"corners": det.corners_found, "corners_total": det.corners_total,
                     "board_fit_rms_mm": round(det.fit_rms_mm, 4)}
            log(f"[{k:>2}/{n}] pose {r.index}: board found, {det.corners_found}/{det.corners_total} corners, "
                f"fit RMS {det.fit_rms_mm:.3f} mm")
        A.append(r.base_T_flange if mode == "eye-in-hand" else invert(r.base_T_flange))
        B.append(B_i)
        C.append(corners)
        per_pose.append(info)
    reasons: list[str] = []
    found = len(A)
    if found < max(3, int(settings["min_poses"])):
        raise CalibrationError(f"too few poses with the board found: {found} of {n} (need >= "
                               f"{max(3, int(settings['min_poses']))}) — check the board and the poses")
    spread = axis_spread(A)
    if spread < float(settings["min_axis_spread"]):
        raise CalibrationError(f"degenerate poses: the robot turned about nearly parallel axes (axis spread "
                               f"{spread:.3f} < {settings['min_axis_spread']}) — add poses rotated about other axes")
    res = solve_hand_eye(A, B, board.corner_model(), None if all(c is None for c in C) else C,
                         outlier_mad=float(settings["outlier_mad"]))
    k = 0
    for info in per_pose:
        if "skipped" in info:
            continue
        info |= {"residual_mm": round(float(res.residual_mm[k]), 4),
                 "residual_deg": round(float(res.residual_deg[k]), 5), "used": bool(res.used[k])}
        k += 1
    used_mm, used_deg = res.residual_mm[res.used], res.residual_deg[res.used]
    summary = {"poses": n, "board_found": found, "used": int(res.used.sum()),
               "residual_mm": {"mean": float(used_mm.mean()), "median": float(np.median(used_mm)),
                               "max": float(used_mm.max())},
               "residual_deg": {"mean": float(used_deg.mean()), "median": float(np.median(used_deg)),
                                "max": float(used_deg.max())},
               "axis_spread": spread}
    verdict = "ok"
    med_mm, med_deg = float(np.median(used_mm)), float(np.median(used_deg))
    if med_mm > settings["residual_mm_fail"] or med_deg > settings["residual_deg_fail"]:
        verdict = "fail"
        reasons.append(f"residuals too large: median {med_mm:.3f} mm / {med_deg:.4f}° (fail above "
                       f"{settings['residual_mm_fail']} mm / {settings['residual_deg_fail']}°)")
    elif med_mm > settings["residual_mm_warn"] or med_deg > settings["residual_deg_warn"]:
        verdict = "warn"
        reasons.append(f"residuals high: median {med_mm:.3f} mm / {med_deg:.4f}°")
    if found < int(settings["recommended_poses"]):
        verdict = "warn" if verdict == "ok" else verdict
        reasons.append(f"only {found} poses with the board found ({settings['recommended_poses']} recommended)")
    if (~res.used).any():
        reasons.append(f"{int((~res.used).sum())} pose(s) rejected as outliers (residual > median + "
                       f"{settings['outlier_mad']} MAD)")
    if found < n:
        reasons.append(f"board not found in {n - found} of {n} poses")
    return CalibrationOutcome(mode, res.X, res.Z, res.method, per_pose, summary, verdict, reasons, board,
                              res.initial)


def calibrate_folder(folder: str | Path, mode: str, settings: dict[str, Any], log=None) -> CalibrationOutcome:
    records = read_dataset(folder)
    return calibrate(records, mode, settings, **({} if log is None else {"log": log}))
