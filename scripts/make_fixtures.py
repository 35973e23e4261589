"""Regenerate the recorded scans in tests/fixtures/scans/ (simulated, cropped to the beam end).

    python scripts/make_fixtures.py

Each fixture is a full-resolution Zivid 2 M70 simulation cropped to an image window around the beam end
(the window keeps the organized layout and the camera-frame rays, so sub-pixel edges still work), with
its pose_capture_info.yaml and truth.yaml. ``hidden_end`` has its end face blanked: it must be refused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from timber_wcs.cli.simulate import truth_dict
from timber_wcs.io.capture_info import CaptureInfo, write_capture_info
from timber_wcs.io.clouds import Cloud, write_cloud
from timber_wcs.io.yamlio import write_yaml_atomic
from timber_wcs.sim import simulate_scan

OUT = Path(__file__).resolve().parents[1] / "tests" / "fixtures" / "scans"
FIXTURES = {"beam_a": 1000, "beam_b_other_side": 1011, "beam_c": 1013, "hidden_end": 1004}


def window(labels: np.ndarray, margin: int = 60) -> tuple[slice, slice]:
    """Image window around the beam pixels within reach of the end face."""
    rows, cols = np.nonzero((labels >= 0) & (labels <= 3))
    end_r, end_c = np.nonzero(labels == 0)
    # keep beam pixels within ~1.3x the end face's image size of the end face
    span = max(np.ptp(end_r), np.ptp(end_c)) * 1.6
    near = (np.abs(rows - end_r.mean()) < span) & (np.abs(cols - end_c.mean()) < span)
    rows, cols = rows[near], cols[near]
    r0, r1 = max(rows.min() - margin, 0), min(rows.max() + margin, labels.shape[0])
    c0, c1 = max(cols.min() - margin, 0), min(cols.max() + margin, labels.shape[1])
    return slice(r0, r1), slice(c0, c1)


def main() -> None:
    for name, seed in FIXTURES.items():
        scan = simulate_scan(seed)
        rs, cs = window(scan.face_labels)
        xyz = scan.cloud.xyz[rs, cs].copy()
        if name == "hidden_end":
            xyz[scan.face_labels[rs, cs] == 0] = np.nan
        folder = OUT / name
        folder.mkdir(parents=True, exist_ok=True)
        write_cloud(folder / "scan.npz", Cloud(xyz, scan.cloud.rgb[rs, cs].copy()), compress=True)
        write_capture_info(folder / "pose_capture_info.yaml", CaptureInfo(
            scan.world_T_camera, calibration={"source": "simulator (exact camera pose)"},
            original_pointcloud="scan.npz"))
        truth = truth_dict(scan) | {"seed": seed, "image_window": [rs.start, rs.stop, cs.start, cs.stop],
                                    "expect": "refused" if name == "hidden_end" else "ok"}
        write_yaml_atomic(folder / "truth.yaml", truth, "timber-wcs simulator ground truth")
        print(name, xyz.shape, f"{(folder / 'scan.npz').stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
