"""Forward (and numerical inverse) kinematics of the KUKA KR 210 R3100-2, mm and degrees.

Joint origins from KUKA's own ROS 2 description, kroshu/kuka_robot_descriptions,
``kuka_quantec_support/urdf/kr210_r3100_2_macro.xacro`` (Apache-2.0): each joint turns about its local z
after the fixed origin (rpy, xyz) below; the flange (ROS-I "tool0", z out of the flange, as KUKA's
flange frame) is 240 mm beyond joint 6. Joint values are KUKA's
axis angles A1..A6 as the pendant shows them. Checked in the tests against the robot's known home pose
(A1..A6 = 0, -90, 90, 0, 0, 0: flange at X 1990, Y 0, Z 2110 mm with A 0, B 90, C 0) and its 3100 mm reach.
"""

from __future__ import annotations

import math

import numpy as np

from ..transforms import make_transform

# (roll, pitch, yaw) rad and (x, y, z) mm of each joint's origin in its parent link
_JOINTS = (
    ((-math.pi, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((math.pi / 2, 0.0, 0.0), (330.0, 0.0, -645.0)),
    ((0.0, 0.0, -math.pi / 2), (1350.0, 0.0, 0.0)),
    ((math.pi / 2, 0.0, 0.0), (115.0, 0.0, 0.0)),
    ((-math.pi / 2, 0.0, 0.0), (0.0, 0.0, -1420.0)),
    ((math.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.0)),
)
_FLANGE = ((0.0, math.pi, 0.0), (0.0, 0.0, -240.0))  # ROS-I "tool0" = KUKA flange (z out of the flange)
JOINT_LIMITS_DEG = ((-185, 185), (-140, -5), (-120, 168), (-350, 350), (-122.5, 122.5), (-350, 350))


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


_ORIGINS = [make_transform(_rpy(*rpy), xyz) for rpy, xyz in _JOINTS]
_FLANGE_T = make_transform(_rpy(*_FLANGE[0]), _FLANGE[1])


def forward_kinematics(joints_deg: list[float] | np.ndarray) -> np.ndarray:
    """``base_T_flange`` (4x4, mm) for axis angles A1..A6 in degrees."""
    q = np.radians(np.asarray(joints_deg, dtype=float))
    if q.shape != (6,):
        raise ValueError(f"need 6 joint angles, got shape {q.shape}")
    T = np.eye(4)
    for origin, angle in zip(_ORIGINS, q, strict=True):
        c, s = math.cos(angle), math.sin(angle)
        T = T @ origin @ np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    return T @ _FLANGE_T


def within_limits(joints_deg) -> bool:
    return all(lo <= q <= hi for q, (lo, hi) in zip(joints_deg, JOINT_LIMITS_DEG, strict=True))


def inverse_kinematics(base_T_flange: np.ndarray, seed_deg) -> np.ndarray | None:
    """Joint angles (deg) reaching ``base_T_flange`` from a nearby seed (numerical), None if not reached."""
    from scipy.optimize import least_squares

    def err(q):
        T = forward_kinematics(q)
        dR = T[:3, :3].T @ base_T_flange[:3, :3]
        rot = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) * 500.0
        return np.concatenate([T[:3, 3] - base_T_flange[:3, 3], rot])

    lo, hi = np.array(JOINT_LIMITS_DEG, float).T
    sol = least_squares(err, np.clip(np.asarray(seed_deg, float), lo + 1e-6, hi - 1e-6), bounds=(lo, hi),
                        xtol=1e-12, ftol=1e-12)
    T = forward_kinematics(sol.x)
    if np.linalg.norm(T[:3, 3] - base_T_flange[:3, 3]) > 1e-3 or np.abs(T[:3, :3] - base_T_flange[:3, :3]).max() > 1e-6:
        return None
    return sol.x
