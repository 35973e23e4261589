"""Calibration datasets on disk: one ``pose_NNN.yaml`` per robot stop.

Each holds ``base_T_flange`` (4x4, mm: the flange pose in the robot base, from forward kinematics) and either
``camera_T_board`` (4x4, mm: a board pose already detected) or ``capture: capture_NNN.npz|ply`` (an organized
colour capture in which the board is detected).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CalibrationError, InputError
from ..io.clouds import Cloud, read_cloud, write_cloud
from ..io.yamlio import as_matrix, load_yaml, require, write_yaml_atomic
from ..transforms import check_transform


@dataclass(frozen=True)
class PoseRecord:
    index: int
    base_T_flange: np.ndarray
    camera_T_board: np.ndarray | None = None
    capture: Path | None = None


def write_pose(folder: Path, index: int, base_T_flange: np.ndarray, camera_T_board: np.ndarray | None = None,
               capture: Cloud | None = None, capture_format: str = "npz") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    data = {"schema_version": 1, "units": {"length": "mm"},
            "base_T_flange": np.round(base_T_flange, 9).tolist()}
    if capture is not None:
        name = f"capture_{index:03d}.{capture_format}"
        write_cloud(folder / name, capture, compress=True)
        data["capture"] = name
    if camera_T_board is not None:
        data["camera_T_board"] = np.round(camera_T_board, 9).tolist()
    return write_yaml_atomic(folder / f"pose_{index:03d}.yaml", data, "timber-wcs calibration stop (mm)")


def read_dataset(folder: str | Path) -> list[PoseRecord]:
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"calibration dataset folder not found: {folder}")
    files = sorted(folder.glob("pose_*.yaml"))
    if not files:
        raise CalibrationError(f"{folder}: no pose_NNN.yaml files — not a calibration dataset")
    out = []
    for f in files:
        d = load_yaml(f, "calibration pose")
        A = check_transform(as_matrix(require(d, "base_T_flange", str(f)), "base_T_flange", str(f)),
                            f"{f}: 'base_T_flange'")
        B = None
        if "camera_T_board" in d:
            B = check_transform(as_matrix(d["camera_T_board"], "camera_T_board", str(f)), f"{f}: 'camera_T_board'")
        cap = folder / str(d["capture"]) if "capture" in d else None
        if B is None and cap is None:
            raise InputError(f"{f}: needs 'camera_T_board' or 'capture'")
        out.append(PoseRecord(int(f.stem.split("_")[-1]), A, B, cap))
    return out


def load_capture(path: Path) -> Cloud:
    return read_cloud(path)
