"""``wcs demo``: the whole loop on the built-in simulator — calibrate the camera on the robot, then measure
three pieces of different real sections, and show measured against true BASE and section."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from time import perf_counter

import numpy as np

from ..calibration.results import read_calibration
from ..capture.drivers import make_drivers
from ..errors import ExitCode
from ..kuka import matrix_to_xyzabc
from ..transforms import invert, rotation_angle_deg
from ..wcs.settings import SolverSettings
from ..workflow import calibrate_live, load_cell, measure_piece
from .main import print_json

PIECES = (("piece-1", (88.4, 91.2), 21), ("piece-2", (90.0, 90.0), 22), ("piece-3", (91.6, 88.9), 23))
CELL = Path(__file__).resolve().parents[3] / "config" / "cell.yaml"


def run_demo(args: argparse.Namespace) -> ExitCode:
    out: Path = args.out
    shutil.rmtree(out, ignore_errors=True)
    cell = load_cell(CELL if CELL.exists() else None)
    robot, camera, sim = make_drivers(cell, 0)
    say = (lambda m: None) if args.json else (lambda m: print(m, file=sys.stderr))
    say("timber-wcs demo — simulated KUKA KR 210 R3100-2 with a Zivid 2 M70 on the flange\n")
    say(f"1. camera-to-robot calibration: {len(cell['calibration_joints_deg'])} poses over a checkerboard")
    t0 = perf_counter()
    sim.show = "board"
    cal_out, cal_file = calibrate_live(robot, camera, cell["calibration_joints_deg"], out / "calibration")
    E = invert(sim.flange_T_camera) @ cal_out.X
    cal_err = (float(np.linalg.norm(E[:3, 3])), rotation_angle_deg(np.eye(3), E[:3, :3]))
    say(f"   verdict {cal_out.verdict.upper()}, residuals {cal_out.summary['residual_mm']['mean']:.3f} mm / "
        f"{cal_out.summary['residual_deg']['mean']:.4f}° mean; off the true camera mount by {cal_err[0]:.3f} mm, "
        f"{cal_err[1]:.4f}°  ({perf_counter() - t0:.0f} s)\n")
    cal = read_calibration(cal_file, camera_id=camera.camera_id)
    settings = SolverSettings(beam_axis_hint_world=tuple(cell.get("beam_axis_hint_world") or (1.0, 0.0, 0.0)))
    say("2. three pieces clamped one after the other, each measured with `wcs measure`")
    rows = []
    for name, section, seed in PIECES:
        truth = sim.place_piece(np.random.default_rng(seed), cell["capture_joints_deg"], section)
        res = measure_piece(robot, camera, cal, cell, out / "runs", name, settings, str(cal_file))
        row = {"piece": name, "nominal": section, "true": matrix_to_xyzabc(truth.world_T_wcs),
               "true_section": [truth.section.width_mm, truth.section.height_mm], "ok": res.ok,
               "reason": res.reason, "seconds": res.timings_s["total"]}
        if res.ok:
            o = res.output
            M = np.asarray(o["quality"]["world_T_wcs"])
            row |= {"measured": [o[k] for k in ("X", "Y", "Z", "A", "B", "C")],
                    "section": [o["Width"], o["Height"]],
                    "origin_error_mm": float(np.linalg.norm(M[:3, 3] - truth.world_T_wcs[:3, 3])),
                    "axis_error_deg": max(rotation_angle_deg(M[:3, :3], truth.world_T_wcs[:3, :3]), 0.0)}
        rows.append(row)
        say(f"   {name}: {'OK' if res.ok else 'REFUSED: ' + str(res.reason)}  ({res.timings_s['total']:.1f} s)")
    if args.json:
        print_json({"calibration_error": {"mm": cal_err[0], "deg": cal_err[1]}, "pieces": rows})
        return ExitCode.OK
    print()
    print("Measured BASE (robot base frame) and section against the simulator's truth")
    print(f"{'piece':<8} {'':<9}{'X mm':>10}{'Y mm':>10}{'Z mm':>10}{'A°':>9}{'B°':>9}{'C°':>9}"
          f"{'Width':>9}{'Height':>9}")
    for row in rows:
        if not row["ok"]:
            print(f"{row['piece']:<8} REFUSED: {row['reason']}")
            continue
        for label, xyzabc, (w, h) in (("measured", row["measured"], row["section"]),
                                      ("true", row["true"], row["true_section"])):
            x, y, z, a, b, c = xyzabc
            print(f"{row['piece'] if label == 'measured' else '':<8} {label:<9}{x:10.2f}{y:10.2f}{z:10.2f}"
                  f"{a:9.3f}{b:9.3f}{c:9.3f}{w:9.2f}{h:9.2f}")
        print(f"{'':<8} {'error':<9}  origin {row['origin_error_mm']:.3f} mm, rotation {row['axis_error_deg']:.4f}°, "
              f"Width {row['section'][0] - row['true_section'][0]:+.2f} mm, "
              f"Height {row['section'][1] - row['true_section'][1]:+.2f} mm")
    print("\nThe study's vision workflow milled joints within 0.64 ± 0.21 mm (fixed BASE: 4.27 mm); the BASE "
          "errors above include the camera calibration.")
    print(f"Everything is in {out}/: calibration/ (dataset, calibration_results.yaml), runs/<date>/<piece>/ "
          "(output_parameters.yaml, wcs.png, clouds, measure_log.yaml), runs/index.csv")
    return ExitCode.OK
