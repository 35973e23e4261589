"""Hand-eye solvers: OpenCV's closed forms as starting points, then a least-squares refinement of the
camera transform together with the board pose, on 3D corner residuals (mm).

Both modes are one problem ``A_i @ X @ B_i = Z``:
  eye-in-hand: A_i = base_T_flange_i, X = flange_T_camera, B_i = camera_T_board_i, Z = base_T_board;
  eye-to-hand: A_i = flange_T_base_i,  X = base_T_camera,   B_i = camera_T_board_i, Z = flange_T_board.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..errors import CalibrationError
from ..transforms import invert, make_transform, rotation_angle_deg

OPENCV_METHODS = ("TSAI", "PARK", "HORAUD", "ANDREFF", "DANIILIDIS")


@dataclass(frozen=True)
class HandEyeResult:
    X: np.ndarray  # flange_T_camera or base_T_camera, mm
    Z: np.ndarray  # base_T_board or flange_T_board, mm
    method: str
    residual_mm: np.ndarray  # per pose: RMS 3D corner residual
    residual_deg: np.ndarray  # per pose: rotation residual of A X B vs Z
    used: np.ndarray  # bool per pose: kept after outlier rejection
    initial: dict[str, np.ndarray] = field(default_factory=dict)  # OpenCV estimates by method


def _split(Ts: list[np.ndarray]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    return [np.ascontiguousarray(T[:3, :3], dtype=np.float64) for T in Ts], \
           [np.ascontiguousarray(T[:3, 3].reshape(3, 1), dtype=np.float64) for T in Ts]


def opencv_hand_eye(A: list[np.ndarray], B: list[np.ndarray]) -> dict[str, np.ndarray]:
    """X by each of OpenCV's five ``calibrateHandEye`` methods (method passed by keyword, float64)."""
    import cv2

    if not hasattr(cv2, "calibrateHandEye"):
        raise CalibrationError("this OpenCV has no calibrateHandEye (opencv-python 5.0.x) — use 4.x or >= 5.1")
    Ra, ta = _split(A)
    Rb, tb = _split(B)
    out = {}
    for name in OPENCV_METHODS:
        R, t = cv2.calibrateHandEye(Ra, ta, Rb, tb, method=getattr(cv2, f"CALIB_HAND_EYE_{name}"))
        # some methods return NaN or a non-rotation on hard data (OpenCV issue 17986): skip those
        if R is not None and np.all(np.isfinite(R)) and np.all(np.isfinite(t)) and _is_rotation(R):
            out[name] = make_transform(R, t.ravel())
    return out


def _is_rotation(R: np.ndarray) -> bool:
    return bool(np.abs(R.T @ R - np.eye(3)).max() < 1e-6 and np.linalg.det(R) > 0)


def opencv_robot_world(A: list[np.ndarray], B: list[np.ndarray]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(X, Z) by OpenCV's ``calibrateRobotWorldHandEye`` (Shah, Li)."""
    import cv2

    # OpenCV's names: world2cam = camera_T_board (B_i), base2gripper = A_i^-1; it returns
    # base2world = Z^-1 and gripper2cam = X^-1 (A X = Z B in its own letters)
    Rw, tw = _split(B)
    Rg, tg = _split([invert(a) for a in A])
    out = {}
    for name in ("SHAH", "LI"):
        try:
            R_b2w, t_b2w, R_g2c, t_g2c = cv2.calibrateRobotWorldHandEye(
                Rw, tw, Rg, tg, method=getattr(cv2, f"CALIB_ROBOT_WORLD_HAND_EYE_{name}"))
        except cv2.error:
            continue
        # returns base->world (= board_T_base) and gripper->camera (= camera_T_flange)
        if not (_is_rotation(R_g2c) and _is_rotation(R_b2w)):
            continue
        X = invert(make_transform(R_g2c, t_g2c.ravel()))
        Z = invert(make_transform(R_b2w, t_b2w.ravel()))
        out[name] = (X, Z)
    return out


def _z_from_x(A: list[np.ndarray], B: list[np.ndarray], X: np.ndarray) -> np.ndarray:
    """Average of A_i X B_i (chordal mean rotation, mean translation)."""
    Zs = [a @ X @ b for a, b in zip(A, B, strict=True)]
    R = Rotation.from_matrix([z[:3, :3] for z in Zs]).mean().as_matrix()
    return make_transform(R, np.mean([z[:3, 3] for z in Zs], axis=0))


def _params(T: np.ndarray) -> np.ndarray:
    return np.concatenate([Rotation.from_matrix(T[:3, :3]).as_rotvec(), T[:3, 3]])


def _transform(p: np.ndarray) -> np.ndarray:
    return make_transform(Rotation.from_rotvec(p[:3]).as_matrix(), p[3:])


def residuals_per_pose(A, B, X, Z, model) -> tuple[np.ndarray, np.ndarray]:
    """RMS corner residual (mm) and rotation residual (deg) of each pose."""
    mm, deg = [], []
    zp = model @ Z[:3, :3].T + Z[:3, 3]
    for a, b in zip(A, B, strict=True):
        T = a @ X @ b
        p = model @ T[:3, :3].T + T[:3, 3]
        mm.append(float(np.sqrt(np.mean(np.sum((p - zp) ** 2, axis=1)))))
        deg.append(rotation_angle_deg(T[:3, :3], Z[:3, :3]))
    return np.array(mm), np.array(deg)


def refine(A, B, X0, Z0, model, corners=None, fix_rotation: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Least squares over (X, Z): corners of the board seen in each pose should land on the board in Z.

    ``corners`` (optional) lists per pose the measured (n_i, 3) camera-frame corners and their model ids;
    without it the board model transformed by B_i stands in for them.
    """
    obs = []
    for i, b in enumerate(B):
        if corners is not None and corners[i] is not None:
            pts, ids = corners[i]
            obs.append((pts, model[ids]))
        else:
            obs.append((model @ b[:3, :3].T + b[:3, 3], model))

    def local(T0: np.ndarray, p: np.ndarray) -> np.ndarray:
        # small correction applied to the start: no rotation-vector singularity near 180°
        return T0 @ _transform(p)

    def expand(p):
        return np.concatenate([np.zeros(3), p[:3], p[3:6], p[6:]]) if fix_rotation else p

    def fun(p):
        p = expand(p)
        X, Z = local(X0, p[:6]), local(Z0, p[6:])
        out = []
        for a, (pts_cam, mdl) in zip(A, obs, strict=True):
            T = a @ X
            pred = pts_cam @ T[:3, :3].T + T[:3, 3]
            target = mdl @ Z[:3, :3].T + Z[:3, 3]
            out.append((pred - target).ravel())
        return np.concatenate(out)

    sol = least_squares(fun, np.zeros(9 if fix_rotation else 12), loss="soft_l1", f_scale=1.0, x_scale="jac",
                        max_nfev=500, xtol=1e-12, ftol=1e-12)
    p = expand(sol.x)
    return local(X0, p[:6]), local(Z0, p[6:])


def solve_hand_eye(A: list[np.ndarray], B: list[np.ndarray], model: np.ndarray, corners=None,
                   outlier_mad: float = 4.0, outlier_floor_mm: float = 0.5) -> HandEyeResult:
    """Initial estimates from OpenCV (best by corner residual), refinement, outlier rejection, refinement.

    Outlier rule: a pose whose corner residual exceeds median + ``outlier_mad`` x 1.4826 MAD and also
    ``outlier_floor_mm`` is dropped (at most a third of the poses), then the solution is refined again.
    """
    if len(A) < 3:
        raise CalibrationError(f"hand-eye calibration needs at least 3 poses with the board found, got {len(A)}")
    starts = {k: (v, _z_from_x(A, B, v)) for k, v in opencv_hand_eye(A, B).items()}
    starts |= {f"RW_{k}": v for k, v in opencv_robot_world(A, B).items()}
    if not starts:
        raise CalibrationError("no OpenCV method produced a finite estimate — the poses are degenerate")

    def score(XZ):
        return float(np.median(residuals_per_pose(A, B, XZ[0], XZ[1], model)[0]))

    # rotation: the candidate whose A X B agree best in rotation (relative-motion methods are not
    # disturbed by translation noise); a joint refinement of X and Z competes with them
    Xf, Zf = refine(A, B, *starts[min(starts, key=lambda k: score(starts[k]))], model, corners)
    candidates = {k: v[0] for k, v in starts.items()}  # closed forms only: a joint fit overfits rotation

    # each candidate rotation gets its best translation (least squares on the 3D corners); the one that
    # then explains the corners best wins — closed forms differ in which noise they are robust to
    refined = {k: refine(A, B, X0, _z_from_x(A, B, X0), model, corners, fix_rotation=True)
               for k, X0 in candidates.items()}
    scores = {k: score(v) for k, v in refined.items()}
    top = min(scores.values())

    def rot_score(k):
        return float(np.median(residuals_per_pose(A, B, *refined[k], model)[1]))

    # near-ties on the corners (within 5 %) are decided by how well the rotations agree
    best = min((k for k, v in scores.items() if v <= 1.05 * top), key=rot_score)
    X, Z = refined[best]
    mm, _ = residuals_per_pose(A, B, X, Z, model)
    used = np.ones(len(A), bool)
    med, mad = np.median(mm), 1.4826 * np.median(np.abs(mm - np.median(mm)))
    bad = (mm > med + outlier_mad * mad) & (mm > outlier_floor_mm)
    if bad.any() and bad.sum() <= len(A) // 3 and (~bad).sum() >= 3:
        used = ~bad
        keep = np.flatnonzero(used)
        Ak, Bk = [A[i] for i in keep], [B[i] for i in keep]
        Ck = None if corners is None else [corners[i] for i in keep]
        again = [refine(Ak, Bk, X0, _z_from_x(Ak, Bk, X0), model, Ck, fix_rotation=True)
                 for X0 in [X, *opencv_hand_eye(Ak, Bk).values()]]
        X, Z = min(again, key=lambda XZ: float(np.median(residuals_per_pose(Ak, Bk, XZ[0], XZ[1], model)[0])))
    mm, deg = residuals_per_pose(A, B, X, Z, model)
    return HandEyeResult(X, Z, f"rotation {best}, translation refined on 3D corners", mm, deg, used,
                         {k: v[0] for k, v in starts.items()})
