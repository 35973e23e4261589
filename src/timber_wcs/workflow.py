"""The per-piece loop (``wcs capture`` / ``wcs measure``) and the live calibration run, over any Robot and
Camera (``capture.robot``, ``capture.camera``). Every step's duration is logged, as in the study's Table 2."""

from __future__ import annotations

import csv
import datetime as _dt
import io
import os
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path
from time import perf_counter
from typing import Any

import numpy as np

from .calibration.dataset import write_pose
from .calibration.results import Calibration
from .errors import TimberWcsError
from .io.capture_info import CaptureInfo, write_capture_info
from .io.clouds import Cloud, write_cloud
from .io.yamlio import load_yaml, write_text_atomic, write_yaml_atomic
from .pipeline import compute_files
from .transforms import transform_points
from .wcs.settings import SolverSettings

INDEX_FIELDS = ["date", "piece", "status", "X", "Y", "Z", "A", "B", "C", "Width", "Height", "seconds", "reason",
                "folder"]


def load_cell(path: Path | None) -> dict[str, Any]:
    from .errors import ConfigError

    if path is None:
        path = Path("config/cell.yaml")
        if not path.exists():
            raise ConfigError("no cell configuration: pass --cell FILE (see config/cell.yaml)")
    cell = load_yaml(path, "cell config").get("cell")
    if not isinstance(cell, dict):
        raise ConfigError(f"{path}: needs a 'cell' mapping")
    for key in ("capture_joints_deg",):
        q = cell.get(key)
        if not (isinstance(q, list) and len(q) == 6 and all(isinstance(v, (int, float)) for v in q)):
            raise ConfigError(f"{path}: 'cell.{key}' must be a list of 6 joint angles (deg)")
    return cell


@dataclass
class CaptureResult:
    folder: Path
    base_T_flange: np.ndarray
    world_T_camera: np.ndarray
    files: dict[str, Path]
    timings_s: dict[str, float] = field(default_factory=dict)


def world_T_camera_from(calibration: Calibration, base_T_flange: np.ndarray) -> np.ndarray:
    if calibration.mode == "eye-in-hand":
        return base_T_flange @ calibration.transform
    return calibration.transform


def capture_piece(robot, camera, calibration: Calibration, joints_deg, folder: Path, fmt: str = "npz",
                  calibration_file: str | None = None) -> CaptureResult:
    """Move, capture, and save ``original_pointcloud``, ``transformed_cloud.ply``, ``pose_capture_info.yaml``."""
    t = {}
    t0 = perf_counter()
    robot.move_joints(joints_deg)
    t["move"] = perf_counter() - t0
    t1 = perf_counter()
    cloud = camera.capture()
    t["capture"] = perf_counter() - t1
    t2 = perf_counter()
    A = robot.base_T_flange()
    joints = robot.joints()
    world_T_camera = world_T_camera_from(calibration, A)
    folder.mkdir(parents=True, exist_ok=True)
    native = "zdf" if camera.native_format == "zdf" else fmt
    orig = camera.save_native(folder / f"original_pointcloud.{native}") if native == "zdf" else \
        write_cloud(folder / f"original_pointcloud.{native}", cloud)
    world = transform_points(world_T_camera, cloud.xyz.reshape(-1, 3))
    keep = np.isfinite(world).all(axis=1)
    rgb = None if cloud.rgb is None else cloud.rgb.reshape(-1, 3)[keep]
    transformed = write_cloud(folder / "transformed_cloud.ply", Cloud(world[keep].astype(np.float32), rgb))
    info = CaptureInfo(world_T_camera, tuple(float(v) for v in joints),
                       {"file": calibration_file, "mode": calibration.mode, "camera_id": calibration.camera_id,
                        "verdict": calibration.verdict},
                       _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"), orig.name)
    capinfo = write_capture_info(folder / "pose_capture_info.yaml", info)
    t["save"] = perf_counter() - t2
    return CaptureResult(folder, A, world_T_camera, {"original_pointcloud": orig, "transformed_cloud": transformed,
                                                     "capture_info": capinfo}, t)


def new_piece_folder(runs: Path, piece: str | None) -> tuple[Path, str]:
    """``runs/<date>/<piece>/`` that does not exist yet (an earlier piece is never overwritten)."""
    day = runs / _dt.date.today().isoformat()
    day.mkdir(parents=True, exist_ok=True)
    base = piece or f"piece-{sum(1 for p in day.iterdir() if p.is_dir() and not p.name.startswith('.')) + 1:03d}"
    name, k = base, 2
    while (day / name).exists():
        name, k = f"{base}-{k}", k + 1
    return day / name, name


def append_index(runs: Path, row: dict[str, Any]) -> Path:
    """Append one line to ``runs/index.csv`` (the day's batch view), rewritten atomically."""
    p = runs / "index.csv"
    old = p.read_text(encoding="utf-8") if p.exists() else ""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=INDEX_FIELDS, extrasaction="ignore")
    if not old:
        w.writeheader()
    w.writerow(row)
    return write_text_atomic(p, old + buf.getvalue())


@dataclass
class MeasureResult:
    folder: Path
    piece: str
    ok: bool
    reason: str | None
    output: dict | None
    timings_s: dict[str, float]


def measure_piece(robot, camera, calibration: Calibration, cell: dict[str, Any], runs: Path, piece: str | None,
                  settings: SolverSettings, calibration_file: str | None = None) -> MeasureResult:
    """Capture + compute into a new ``runs/<date>/<piece>/``; a failed piece keeps its folder, marked failed."""
    final, name = new_piece_folder(runs, piece)
    work = final.parent / f".{name}.partial"  # built aside, renamed when complete: no half-written folder
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    t0 = perf_counter()
    timings: dict[str, float] = {}
    out, reason = None, None
    try:
        cap = capture_piece(robot, camera, calibration, cell["capture_joints_deg"], work,
                            cell.get("original_pointcloud_format", "npz"), calibration_file)
        timings |= cap.timings_s
        t1 = perf_counter()
        run = compute_files(cap.files["original_pointcloud"], cap.files["capture_info"], work, settings)
        timings["compute"] = perf_counter() - t1
        out = run.output
    except TimberWcsError as exc:
        reason = str(exc)
        for f in ("output_parameters.yaml",):
            (work / f).unlink(missing_ok=True)
    timings["total"] = perf_counter() - t0
    status = "ok" if out is not None else "failed"
    write_yaml_atomic(work / "measure_log.yaml", {
        "piece": name, "status": status, "reason": reason, "timings_s": {k: round(v, 3) for k, v in timings.items()},
        "steps": "move = robot to the capture pose; capture = camera; save = clouds + pose_capture_info; "
                 "compute = WCS + section (the study's Table 2 'WCS measurement' and 'cross-section' columns)"},
        "timber-wcs measure log (seconds)")
    if reason:
        write_text_atomic(work / "FAILED.txt", reason + "\n")
    os.replace(work, final)
    row = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "piece": name, "status": status,
           "seconds": round(timings["total"], 2), "reason": reason or "", "folder": str(final)}
    if out is not None:
        row |= {k: out[k] for k in ("X", "Y", "Z", "A", "B", "C", "Width", "Height")}
    append_index(runs, row)
    return MeasureResult(final, name, out is not None, reason, out, timings)


def record_calibration(robot, camera, joint_poses, folder: Path, progress=sys.stderr) -> Path:
    """Live calibration run: visit each pose, capture, record the stop — everything saved before solving."""
    folder.mkdir(parents=True, exist_ok=True)
    n = len(joint_poses)
    for i, q in enumerate(joint_poses):
        robot.move_joints(q)
        cloud = camera.capture()
        write_pose(folder, i, robot.base_T_flange(), capture=cloud)
        bar = "#" * (i + 1) + "." * (n - i - 1)
        print(f"\r  pose {i + 1:>2}/{n} [{bar}]", end="", file=progress, flush=True)
    print(file=progress)
    write_text_atomic(folder / "camera_id.txt", f"{camera.camera_id}\n")
    return folder


def calibrate_live(robot, camera, joint_poses, folder: Path, settings: dict[str, Any] | None = None,
                   mode: str = "eye-in-hand", progress=sys.stderr):
    """Record a calibration dataset at ``joint_poses``, solve it, write ``folder/calibration_results.yaml``.

    Returns (outcome, results path). The dataset is on disk before anything is solved.
    """
    from .calibration.dataset import read_dataset
    from .calibration.results import results_dict, write_results
    from .calibration.run import DEFAULTS, calibrate

    record_calibration(robot, camera, joint_poses, folder / "dataset", progress)
    out = calibrate(read_dataset(folder / "dataset"), mode, settings or DEFAULTS, log=lambda m: None)
    path = write_results(folder / "calibration_results.yaml", results_dict(
        mode, out.X, out.Z, out.method, out.per_pose, out.summary, out.verdict, out.reasons, out.board.to_dict(),
        camera.camera_id, {"dataset": str(folder / "dataset")}))
    return out, path
