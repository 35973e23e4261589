"""``wcs simulate``: a synthetic scan, its pose_capture_info.yaml and truth.yaml."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..errors import ConfigError, ExitCode
from ..io.capture_info import CaptureInfo, write_capture_info
from ..io.clouds import write_cloud
from ..io.yamlio import write_yaml_atomic
from ..kuka import matrix_to_xyzabc
from ..sim import SimulatedScan
from ..sim.scene import CameraModel, random_scene, render_scan
from ..sim.timber import random_beam


def parse_section(text: str) -> tuple[float, float]:
    try:
        w, h = (float(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(f"--section must look like 90x90 (mm), got {text!r}") from None
    if not (20 <= w <= 400 and 20 <= h <= 400):
        raise ConfigError(f"--section {text}: each side must be 20-400 mm")
    return w, h


def truth_dict(scan: SimulatedScan) -> dict:
    t = scan.truth
    return {
        "schema_version": 1,
        "units": {"length": "mm", "angle": "deg"},
        "world_T_wcs": np.round(t.world_T_wcs, 9).tolist(),
        "xyzabc": [round(v, 6) for v in matrix_to_xyzabc(t.world_T_wcs)],
        "Width": round(t.section.width_mm, 4),
        "Height": round(t.section.height_mm, 4),
        "side_seen": t.side_seen,
        "beam": {"arris_radius_mm": scan.spec.beam.arris_radius_mm,
                 "end_edge_radius_mm": scan.spec.beam.end_edge_radius_mm,
                 "chips": len(scan.spec.beam.chips), "surface": scan.spec.beam.surface},
    }


def simulate_to_files(out: Path, seed: int, section: tuple[float, float], exact: bool = False,
                      fmt: str = "npz", decimate: int = 1, clutter: bool = True) -> dict[str, Path]:
    rng = np.random.default_rng(seed)
    beam = random_beam(rng, section, size_tolerance_mm=0.0 if exact else 2.0)
    camera = CameraModel().decimated(decimate) if decimate > 1 else CameraModel()
    scan = render_scan(random_scene(rng, section, camera=camera, clutter=clutter, beam=beam), rng)
    out.mkdir(parents=True, exist_ok=True)
    cloud = write_cloud(out / f"scan.{fmt}", scan.cloud)
    info = write_capture_info(out / "pose_capture_info.yaml", CaptureInfo(
        scan.world_T_camera, calibration={"source": "simulator (exact camera pose)"},
        original_pointcloud=cloud.name))
    truth = write_yaml_atomic(out / "truth.yaml", truth_dict(scan), "timber-wcs simulator ground truth")
    return {"cloud": cloud, "capture_info": info, "truth": truth}


def run_simulate(args: argparse.Namespace) -> ExitCode:
    files = simulate_to_files(args.out, args.seed, parse_section(args.section), args.exact_section, args.format,
                              args.decimate, not args.no_clutter)
    for k, p in files.items():
        print(f"{k:>12}: {p}")
    return ExitCode.OK
