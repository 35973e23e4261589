"""End to end on the simulated cell: calibrate (20 configured poses) -> capture -> compute, many pieces.

    python benchmarks/chained_loop.py [--pieces 20]

The BASE of each piece is compared with the simulator's truth in the robot base frame: this error
includes the camera calibration, robot repeatability (0.06 mm) and the WCS solve — the figure to set
against the study's 0.64 mm milled-joint error.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from timber_wcs.calibration.results import read_calibration
from timber_wcs.capture.camera import SimulatedCamera
from timber_wcs.capture.cell import SimulatedCell
from timber_wcs.capture.robot import SimulatedRobot
from timber_wcs.transforms import invert, rotation_angle_deg
from timber_wcs.wcs.settings import SolverSettings
from timber_wcs.workflow import calibrate_live, load_cell, measure_piece

CELL = Path(__file__).resolve().parents[1] / "config" / "cell.yaml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pieces", type=int, default=20)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="wcs-loop-"))
    cfg = load_cell(CELL)
    cell = SimulatedCell.create(int(cfg["simulator_seed"]))
    robot = SimulatedRobot(11)
    camera = SimulatedCamera(cell, robot, 11)
    cell.show = "board"
    out, path = calibrate_live(robot, camera, cfg["calibration_joints_deg"], tmp / "cal")
    E = invert(cell.flange_T_camera) @ out.X
    cal = read_calibration(path)
    settings = SolverSettings(beam_axis_hint_world=(1.0, 0.0, 0.0))
    rng = np.random.default_rng(2024)
    err_mm, err_deg, dw, dh, refused = [], [], [], [], 0
    for k in range(a.pieces):
        section = tuple(float(v) for v in rng.uniform(86, 94, 2))
        truth = cell.place_piece(np.random.default_rng(500 + k), cfg["capture_joints_deg"], section)
        res = measure_piece(robot, camera, cal, cfg, tmp / "runs", None, settings)
        if not res.ok:
            refused += 1
            print(f"piece {k}: refused: {res.reason}")
            continue
        M = np.asarray(res.output["quality"]["world_T_wcs"])
        err_mm.append(float(np.linalg.norm(M[:3, 3] - truth.world_T_wcs[:3, 3])))
        err_deg.append(rotation_angle_deg(M[:3, :3], truth.world_T_wcs[:3, :3]))
        dw.append(res.output["Width"] - truth.section.width_mm)
        dh.append(res.output["Height"] - truth.section.height_mm)
        print(f"piece {k}: origin {err_mm[-1]:.3f} mm  rotation {err_deg[-1]:.4f}°  W {dw[-1]:+.2f}  H {dh[-1]:+.2f}",
              flush=True)
    e, d = np.array(err_mm), np.array(err_deg)
    print(f"\n{a.pieces} pieces, refused {refused}; the calibration was off the true camera mount by "
          f"{np.linalg.norm(E[:3, 3]):.3f} mm, {rotation_angle_deg(np.eye(3), E[:3, :3]):.4f}°")
    print(f"BASE origin error mm: median {np.median(e):.3f}  p95 {np.percentile(e, 95):.3f}  max {e.max():.3f}")
    print(f"BASE rotation error °: median {np.median(d):.4f}  p95 {np.percentile(d, 95):.4f}  max {d.max():.4f}")
    print(f"|Width| error mm median {np.median(np.abs(dw)):.3f}, |Height| error mm median {np.median(np.abs(dh)):.3f}")


if __name__ == "__main__":
    main()
