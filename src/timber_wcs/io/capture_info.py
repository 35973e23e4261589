"""``pose_capture_info.yaml``: where the camera was when a scan was taken.

Keys: ``world_to_camera`` (4x4, mm; maps camera-frame points into the robot world/base frame,
``p_world = world_to_camera @ p_cam`` — the study's name for what we call ``world_T_camera``), optional
``robot_joints_deg``, ``calibration`` (which calibration file it came from), ``captured_at``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..transforms import check_transform
from .yamlio import as_float, as_matrix, load_yaml, require, write_yaml_atomic

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class CaptureInfo:
    world_T_camera: np.ndarray  # (4, 4) mm
    robot_joints_deg: tuple[float, ...] | None = None
    calibration: dict[str, Any] = field(default_factory=dict)
    captured_at: str | None = None
    original_pointcloud: str | None = None


def read_capture_info(path: str | Path) -> CaptureInfo:
    """Read and validate a ``pose_capture_info.yaml``; InputError names the wrong key."""
    src = str(path)
    data = load_yaml(path, "capture info")
    M = as_matrix(require(data, "world_to_camera", src), "world_to_camera", src)
    M = check_transform(M, f"{src}: 'world_to_camera'")
    units = data.get("units", {"length": "mm"})
    if isinstance(units, dict) and units.get("length", "mm") != "mm":
        raise InputError(f"{src}: 'units.length' is {units.get('length')!r}; only mm is supported")
    joints = data.get("robot_joints_deg")
    if joints is not None:
        if not isinstance(joints, list) or not joints:
            raise InputError(f"{src}: 'robot_joints_deg' must be a list of numbers")
        joints = tuple(as_float(v, f"robot_joints_deg[{i}]", src) for i, v in enumerate(joints))
    calib = data.get("calibration") or {}
    if not isinstance(calib, dict):
        raise InputError(f"{src}: 'calibration' must be a mapping")
    cloud = data.get("original_pointcloud")
    return CaptureInfo(M, joints, calib, data.get("captured_at"), None if cloud is None else str(cloud))


def capture_info_dict(info: CaptureInfo) -> dict[str, Any]:
    out: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "units": {"length": "mm", "angle": "deg"},
        "world_to_camera": np.round(info.world_T_camera, 9).tolist(),
    }
    if info.robot_joints_deg is not None:
        out["robot_joints_deg"] = [float(v) for v in info.robot_joints_deg]
    if info.calibration:
        out["calibration"] = info.calibration
    if info.captured_at:
        out["captured_at"] = info.captured_at
    if info.original_pointcloud:
        out["original_pointcloud"] = info.original_pointcloud
    return out


def write_capture_info(path: str | Path, info: CaptureInfo) -> Path:
    header = ("timber-wcs pose_capture_info — world_to_camera (4x4, mm) maps camera-frame points into the\n"
              "robot world/base frame: p_world = world_to_camera @ p_cam")
    return write_yaml_atomic(path, capture_info_dict(info), header)
