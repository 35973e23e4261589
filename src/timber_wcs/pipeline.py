"""File-level steps the CLI (and a notebook) call: read inputs, compute, write outputs atomically."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from time import perf_counter

import numpy as np

from .export.output_parameters import output_parameters, write_output_parameters
from .io.capture_info import read_capture_info
from .io.clouds import Cloud, read_cloud, write_cloud
from .transforms import invert
from .viz.render import render_wcs_png
from .wcs.settings import SolverSettings
from .wcs.solver import WcsResult, compute_wcs

RESULT_FILES = ("output_parameters.yaml", "cropped_cloud.ply", "wcs.png")


@dataclass(frozen=True)
class ComputeRun:
    result: WcsResult
    output: dict
    files: dict[str, Path]
    cloud_shape: tuple[int, ...]


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def clear_results(out_dir: Path) -> None:
    """Remove earlier results first, so a refused or crashed run never leaves a stale BASE behind."""
    for name in RESULT_FILES:
        (out_dir / name).unlink(missing_ok=True)


def compute_files(cloud_path: str | Path, capture_info_path: str | Path, out_dir: str | Path,
                  settings: SolverSettings, cloud_unit: str = "mm", png: bool = True) -> ComputeRun:
    """``wcs compute``: one scan + its capture info -> ``output_parameters.yaml`` (+ cloud, picture)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    clear_results(out)
    t0 = perf_counter()
    info = read_capture_info(capture_info_path)
    cloud = read_cloud(cloud_path, unit=cloud_unit)
    t_read = perf_counter() - t0
    result = compute_wcs(cloud, info.world_T_camera, settings)
    timings = {"read": t_read, **result.timings_s}
    result = WcsResult(**{**result.__dict__, "timings_s": timings})
    provenance = {
        "cloud": {"path": str(cloud_path), "sha256": _sha256(Path(cloud_path)), "unit": cloud_unit,
                  "shape": list(cloud.shape)},
        "capture_info": {"path": str(capture_info_path), "sha256": _sha256(Path(capture_info_path))},
        "calibration": info.calibration or None,
    }
    data = output_parameters(result, provenance, settings)
    files: dict[str, Path] = {}
    t1 = perf_counter()
    files["cropped_cloud"] = write_cloud(out / "cropped_cloud.ply", Cloud(result.cropped_world, result.cropped_rgb))
    if png:
        files["png"] = write_png(out / "wcs.png", result, info.world_T_camera)
    # the result goes last: it only exists when everything before it worked
    files["output_parameters"] = write_output_parameters(out / "output_parameters.yaml", data)
    timings["write"] = perf_counter() - t1
    return ComputeRun(result, data, files, cloud.shape)


def write_png(path: Path, result: WcsResult, world_T_camera: np.ndarray) -> Path:
    X, Y, Z, A, B, C = result.xyzabc
    end = result.planes_world["end"].transformed(invert(result.world_T_wcs))
    n, d = end.normal, end.offset

    def end_x(y: float, z: float) -> float:
        return (d - n[1] * y - n[2] * z) / n[0]

    lines = [f"BASE  X {X:.2f}  Y {Y:.2f}  Z {Z:.2f} mm   A {A:.3f}  B {B:.3f}  C {C:.3f} deg",
             f"Section  Width {result.width_mm:.2f} mm   Height {result.height_mm:.2f} mm"]
    return render_wcs_png(path, result.cropped_world.astype(np.float64), result.cropped_face, result.world_T_wcs,
                          world_T_camera, result.section.section.corners_yz, end_x, lines)
