"""Hand-eye accuracy on simulated 20-pose datasets with realistic noise, beside each OpenCV method on the
same detections.

    python benchmarks/calibration_accuracy.py [--datasets 20] [--mode eye-in-hand]
"""

from __future__ import annotations

import argparse

import numpy as np

from timber_wcs.calibration.dataset import PoseRecord
from timber_wcs.calibration.detect import detect_board
from timber_wcs.calibration.handeye import OPENCV_METHODS, opencv_hand_eye
from timber_wcs.calibration.run import DEFAULTS, calibrate
from timber_wcs.sim.board import simulate_calibration
from timber_wcs.transforms import invert, rotation_angle_deg


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--datasets", type=int, default=20)
    ap.add_argument("--poses", type=int, default=20)
    ap.add_argument("--mode", default="eye-in-hand")
    a = ap.parse_args()
    errs: dict[str, list[tuple[float, float]]] = {"timber-wcs": []} | {m: [] for m in OPENCV_METHODS}
    for k in range(a.datasets):
        sim = simulate_calibration(100 + k, mode=a.mode, poses=a.poses)
        recs, A, B = [], [], []
        for i, cap in enumerate(sim.captures):
            d = detect_board(cap.rgb, cap.xyz, sim.board)
            recs.append(PoseRecord(i, cap.base_T_flange, d.camera_T_board))
            A.append(cap.base_T_flange if a.mode == "eye-in-hand" else invert(cap.base_T_flange))
            B.append(d.camera_T_board)
        out = calibrate(recs, a.mode, DEFAULTS, log=lambda m: None)
        for name, X in [("timber-wcs", out.X), *opencv_hand_eye(A, B).items()]:
            E = invert(sim.truth) @ X
            errs[name].append((float(np.linalg.norm(E[:3, 3])), rotation_angle_deg(np.eye(3), E[:3, :3])))
        print(f"dataset {k}: timber-wcs {errs['timber-wcs'][-1][0]:.3f} mm {errs['timber-wcs'][-1][1]:.4f}°",
              flush=True)
    print(f"\n{a.datasets} simulated datasets x {a.poses} poses ({a.mode}; depth noise, robot repeatability "
          "0.06 mm, camera scale error) — camera transform error")
    print(f"{'method':<12}{'median mm':>11}{'p90 mm':>9}{'median °':>10}{'p90 °':>9}  datasets")
    for name, v in errs.items():
        if not v:
            continue
        mm, deg = np.array(v).T
        print(f"{name:<12}{np.median(mm):11.3f}{np.percentile(mm, 90):9.3f}{np.median(deg):10.4f}"
              f"{np.percentile(deg, 90):9.4f}  {len(v)}")


if __name__ == "__main__":
    main()
