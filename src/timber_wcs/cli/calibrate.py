"""``wcs calibrate`` and ``wcs verify-calibration``."""

from __future__ import annotations

import argparse
import datetime as _dt
import sys
from pathlib import Path

import numpy as np

from ..calibration.dataset import read_dataset
from ..calibration.results import read_calibration, results_dict, write_results
from ..calibration.run import calibrate, load_calibration_settings
from ..errors import CalibrationError, ExitCode
from ..transforms import invert, rotation_angle_deg
from .main import print_json


def record_simulated(folder: Path, cell_path: Path | None, seed: int) -> np.ndarray:
    """Live run on the simulated cell: the configured joint poses, every stop recorded before solving."""
    from ..capture.drivers import make_drivers
    from ..workflow import load_cell, record_calibration

    cell = load_cell(cell_path)
    robot, camera, sim = make_drivers(cell | {"robot": "simulated", "camera": "simulated"}, seed)
    sim.show = "board"
    poses = cell.get("calibration_joints_deg") or []
    print(f"simulated KR 210 R3100-2 + camera: {len(poses)} poses, recording to {folder}", file=sys.stderr)
    record_calibration(robot, camera, poses, folder)
    return sim.flange_T_camera


def run_calibrate(args: argparse.Namespace) -> ExitCode:
    settings = load_calibration_settings(args.config)
    mode = args.mode or settings["mode"]
    truth = None
    if args.simulate:
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        folder = args.dataset or Path("runs") / "calibration" / stamp
        truth = record_simulated(folder, args.cell, args.seed)
        mode = "eye-in-hand"
        args.camera_id = args.camera_id or (folder / "camera_id.txt").read_text().strip()
    elif args.dataset is None:
        raise CalibrationError("give --dataset DIR (a recorded dataset) or --simulate")
    else:
        folder = args.dataset
        idf = Path(folder) / "camera_id.txt"
        if args.camera_id is None and idf.exists():
            args.camera_id = idf.read_text().strip()
    out = calibrate(read_dataset(folder), mode, settings)
    data = results_dict(mode, out.X, out.Z, out.method, out.per_pose, out.summary, out.verdict, out.reasons,
                        out.board.to_dict(), args.camera_id, {"dataset": str(folder)})
    write_results(args.out, data)
    if truth is not None:
        E = invert(truth) @ out.X
        data["simulator_error"] = {"mm": float(np.linalg.norm(E[:3, 3])),
                                   "deg": rotation_angle_deg(np.eye(3), E[:3, :3])}
    if args.json:
        print_json(data)
    else:
        s = out.summary
        key = "flange_T_camera" if mode == "eye-in-hand" else "base_T_camera"
        print(f"timber-wcs calibrate ({mode}) — {s['board_found']}/{s['poses']} poses with the board, "
              f"{s['used']} used")
        print(f"  {'pose':>4} {'corners':>8} {'residual mm':>12} {'residual °':>11}")
        for p in out.per_pose:
            if "skipped" in p:
                print(f"  {p['pose']:>4}  skipped: {p['skipped']}")
            else:
                flag = "" if p["used"] else "  (outlier, not used)"
                print(f"  {p['pose']:>4} {p.get('corners', '-'):>8} {p['residual_mm']:>12.3f} "
                      f"{p['residual_deg']:>11.4f}{flag}")
        print(f"  residual mm: mean {s['residual_mm']['mean']:.3f}  max {s['residual_mm']['max']:.3f};  "
              f"deg: mean {s['residual_deg']['mean']:.4f}  max {s['residual_deg']['max']:.4f}")
        print(f"  {key} translation {np.round(out.X[:3, 3], 3).tolist()} mm ({out.method})")
        if truth is not None:
            print(f"  simulator truth: off by {data['simulator_error']['mm']:.3f} mm, "
                  f"{data['simulator_error']['deg']:.4f}°")
        print(f"  verdict: {out.verdict.upper()}" + (f" — {'; '.join(out.reasons)}" if out.reasons else ""))
        print(f"  wrote {args.out}")
    return ExitCode.OK if out.verdict != "fail" else ExitCode.REFUSED


def run_verify(args: argparse.Namespace) -> ExitCode:
    """Board position in the base from new stops: its spread is an independent check of the calibration."""
    from ..calibration.boards import board_from_dict
    from ..calibration.detect import detect_board
    from ..calibration.run import load_calibration_settings

    cal = read_calibration(args.calibration, require_ok=False)
    settings = load_calibration_settings(args.config)
    board = board_from_dict(cal.data.get("board") or settings["board"])
    positions = []
    for r in read_dataset(args.dataset):
        B = r.camera_T_board
        if B is None:
            from ..io.clouds import read_cloud

            c = read_cloud(r.capture)
            B = detect_board(c.rgb, c.xyz, board).camera_T_board
        A = r.base_T_flange
        T = A @ cal.transform @ B if cal.mode == "eye-in-hand" else cal.transform @ B
        positions.append(T[:3, 3])
    P = np.array(positions)
    d = np.linalg.norm(P - P.mean(axis=0), axis=1)
    res = {"stops": len(P), "mean_distance_to_mean_mm": float(d.mean()), "max_distance_mm": float(d.max())}
    if args.json:
        print_json(res)
    else:
        what = "board in the base" if cal.mode == "eye-in-hand" else "board in the camera-fixed base (per stop)"
        print(f"timber-wcs verify-calibration — {what}, {len(P)} stops: spread mean {d.mean():.3f} mm, "
              f"max {d.max():.3f} mm")
    return ExitCode.OK
