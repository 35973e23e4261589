"""Convert the Tabb & Ahmad Yousef (2017) hand-eye dataset 1 into timber-wcs's dataset format.

    python scripts/convert_tabb.py ../shared/data/handeye_tabb2017 tests/fixtures/handeye_tabb2017

robot_cali.txt holds inv(base_T_flange) per stop (the dataset's README: "our definition is the inverse of
some other works"); cali.txt holds the detected board pose in the camera (camera_T_board, mm).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from timber_wcs.calibration.dataset import write_pose
from timber_wcs.io.yamlio import write_text_atomic


def read_robot(path: Path) -> list[np.ndarray]:
    vals = path.read_text().split()
    n = int(vals[0])
    nums = np.array([float(v) for v in vals[1:1 + 16 * n]]).reshape(n, 4, 4)
    return [np.linalg.inv(m) for m in nums]  # file holds flange_T_base


def read_cali(path: Path) -> list[np.ndarray]:
    lines = path.read_text().splitlines()
    n = int(lines[0].split()[0])
    out = []
    for line in lines[1:1 + n]:
        v = [float(x) for x in line.split()[1:]]
        R = np.array(v[9:18]).reshape(3, 3)
        t = np.array(v[18:21])
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, t
        out.append(T)
    return out


def main(src: str, dst: str) -> None:
    src_p, dst_p = Path(src), Path(dst)
    A = read_robot(src_p / "robot_world_hand_eye_calibration" / "robot_cali.txt")
    B = read_cali(src_p / "hand_eye_calibration" / "cali.txt")
    assert len(A) == len(B) == 88
    for i, (a, b) in enumerate(zip(A, B, strict=True)):
        U, _, Vt = np.linalg.svd(b[:3, :3])  # the file's rotations carry 6 digits: re-orthonormalise
        b[:3, :3] = U @ Vt
        U, _, Vt = np.linalg.svd(a[:3, :3])
        a[:3, :3] = U @ Vt
        write_pose(dst_p, i, a, b)
    write_text_atomic(dst_p / "README.md", (
        "# Real hand-eye data: Tabb & Ahmad Yousef (2017), dataset 1\n\n"
        "88 stops of a real robot with a 640x480 camera and an 8x6 chessboard (28.5 mm squares), converted by\n"
        "`scripts/convert_tabb.py` from `../shared/data/handeye_tabb2017/` (OpenCV's hand-eye regression data).\n"
        "Source: Tabb, A. (2017), *Data from: Solving the Robot-World Hand-Eye(s) Calibration Problem with\n"
        "Iterative Methods*, Ag Data Commons (USDA). `base_T_flange` = inverse of robot_cali.txt's matrices;\n"
        "`camera_T_board` from cali.txt (mm). Authors' eye-in-hand solution: flange_T_camera = inv(Z) of\n"
        "rwhe_AA_RPI/transformations.txt (4.23° rotation, 31.2 mm offset).\n"))


if __name__ == "__main__":
    main(*sys.argv[1:3])
