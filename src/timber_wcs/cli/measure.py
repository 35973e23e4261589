"""``wcs capture`` and ``wcs measure``."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..calibration.results import read_calibration
from ..capture.drivers import make_drivers
from ..errors import ExitCode
from ..wcs.settings import load_settings
from ..workflow import capture_piece, load_cell, measure_piece


def _calibration(args, camera):
    return read_calibration(args.calibration, require_ok=True, camera_id=camera.camera_id)


def run_capture(args: argparse.Namespace) -> ExitCode:
    cell = load_cell(args.cell)
    robot, camera, sim = make_drivers(cell, args.seed, replay=args.replay)
    cal = _calibration(args, camera)
    if sim is not None:
        sim.place_piece(np.random.default_rng(args.seed), cell["capture_joints_deg"])
    res = capture_piece(robot, camera, cal, cell["capture_joints_deg"], args.out,
                        cell.get("original_pointcloud_format", "npz"), str(args.calibration))
    for k, p in res.files.items():
        print(f"{k:>20}: {p}")
    return ExitCode.OK


def run_measure(args: argparse.Namespace) -> ExitCode:
    cell = load_cell(args.cell)
    robot, camera, sim = make_drivers(cell, args.seed, replay=args.replay)
    cal = _calibration(args, camera)
    settings = load_settings(args.config, args.overrides)
    if settings.beam_axis_hint_world is None and cell.get("beam_axis_hint_world") is not None:
        settings = settings.replace(beam_axis_hint_world=tuple(float(v) for v in cell["beam_axis_hint_world"]))
    if sim is not None:
        sim.place_piece(np.random.default_rng(args.seed), cell["capture_joints_deg"])
    res = measure_piece(robot, camera, cal, cell, args.runs, args.piece, settings, str(args.calibration))
    t = res.timings_s
    if not res.ok:
        print(f"wcs measure: piece {res.piece} FAILED: {res.reason} (folder {res.folder}, marked failed)",
              file=sys.stderr)
        return ExitCode.REFUSED
    o = res.output
    print(f"piece {res.piece}: BASE X {o['X']:.3f} Y {o['Y']:.3f} Z {o['Z']:.3f} mm  A {o['A']:.4f} B {o['B']:.4f} "
          f"C {o['C']:.4f} deg   section {o['Width']:.2f} x {o['Height']:.2f} mm   verdict OK")
    print("  time: " + "  ".join(f"{k} {v:.2f} s" for k, v in t.items()) + f"   -> {res.folder}")
    return ExitCode.OK
