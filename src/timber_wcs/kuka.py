"""KUKA frames: 4x4 transform <-> X Y Z A B C (mm, degrees). The only place these angles are converted.

KUKA's convention is intrinsic Z-Y'-X'': ``R = Rz(A) @ Ry(B) @ Rx(C)``. B is kept in [-90, 90] and A, C in
(-180, 180]. At B = +-90 degrees (gimbal lock) only A - C (B = +90) or A + C (B = -90) is defined; like
RoboDK's ``Pose_2_KUKA`` we then set C = 0 and put the rotation in A. Near the lock the two angles are
split so that the matrix, not the angles, is reproduced to machine precision.
"""

from __future__ import annotations

import math

import numpy as np

from .transforms import make_transform

_LOCK_EXACT = 1e-12  # cos(B) below this: treat as exactly locked, C = 0
_LOCK_NEAR = 1e-3  # cos(B) below this: use the well-conditioned combination A -+ C


def rot_x(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def abc_to_rotation(a_deg: float, b_deg: float, c_deg: float) -> np.ndarray:
    """(3, 3) rotation ``Rz(A) @ Ry(B) @ Rx(C)`` from KUKA angles in degrees."""
    return rot_z(a_deg) @ rot_y(b_deg) @ rot_x(c_deg)


def xyzabc_to_matrix(xyzabc: list[float] | np.ndarray) -> np.ndarray:
    """4x4 transform from KUKA ``[X, Y, Z, A, B, C]`` (mm, degrees)."""
    x, y, z, a, b, c = (float(v) for v in xyzabc)
    return make_transform(abc_to_rotation(a, b, c), [x, y, z])


def _wrap(deg: float) -> float:
    """Angle in (-180, 180]."""
    w = math.fmod(deg + 180.0, 360.0)
    if w <= 0.0:
        w += 360.0
    return w - 180.0


def rotation_to_abc(R: np.ndarray) -> tuple[float, float, float]:
    """KUKA angles (A, B, C) in degrees of a (3, 3) rotation, with B in [-90, 90]."""
    R = np.asarray(R, dtype=float)
    cb = math.hypot(R[0, 0], R[1, 0])
    b = math.atan2(-R[2, 0], cb)
    if cb < _LOCK_EXACT:
        c = 0.0
        a = math.atan2(-R[0, 1], R[1, 1])
    elif cb < _LOCK_NEAR:
        c = math.atan2(R[2, 1], R[2, 2])
        if R[2, 0] < 0:  # B near +90: A - C is well defined
            a = math.atan2(R[1, 2] - R[0, 1], R[1, 1] + R[0, 2]) + c
        else:  # B near -90: A + C is well defined
            a = math.atan2(-(R[1, 2] + R[0, 1]), R[1, 1] - R[0, 2]) - c
    else:
        a = math.atan2(R[1, 0], R[0, 0])
        c = math.atan2(R[2, 1], R[2, 2])
    return _wrap(math.degrees(a)), math.degrees(b), _wrap(math.degrees(c))


def matrix_to_xyzabc(T: np.ndarray) -> list[float]:
    """KUKA ``[X, Y, Z, A, B, C]`` (mm, degrees) of a 4x4 transform."""
    T = np.asarray(T, dtype=float)
    a, b, c = rotation_to_abc(T[:3, :3])
    return [float(T[0, 3]), float(T[1, 3]), float(T[2, 3]), a, b, c]
