"""Rigid transforms as 4x4 homogeneous matrices, millimetres.

Naming: ``a_T_b`` maps coordinates in frame b into frame a, ``p_a = a_T_b @ p_b``, so chains cancel
inner letters: ``world_T_wcs = world_T_camera @ camera_T_wcs``.
"""

from __future__ import annotations

import numpy as np

from .errors import InputError

#: Largest |R^T R - I| entry accepted as a rotation (YAML files with 6-8 decimals reach ~1e-7).
ROTATION_TOLERANCE = 1e-5


def check_transform(T: object, name: str = "transform", *, tol: float = ROTATION_TOLERANCE) -> np.ndarray:
    """Validate a 4x4 rigid transform and return it as float64, its rotation re-orthonormalised.

    Raises InputError naming ``name`` when the shape is wrong, a value is not finite, the last row is not
    [0 0 0 1], or the 3x3 block is not a proper rotation (reflection, scale, shear).
    """
    try:
        M = np.asarray(T, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: not a 4x4 matrix of numbers ({exc})") from None
    if M.shape != (4, 4):
        raise InputError(f"{name}: expected a 4x4 matrix, got shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise InputError(f"{name}: contains NaN or infinite values")
    if not np.allclose(M[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9):
        raise InputError(f"{name}: last row must be [0, 0, 0, 1], got {M[3].tolist()}")
    R = M[:3, :3]
    err = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if err > tol:
        raise InputError(
            f"{name}: rotation block is not orthonormal (max |R^T R - I| = {err:.2e}, limit {tol:.0e}) "
            "— the matrix is scaled, sheared or corrupt"
        )
    if np.linalg.det(R) < 0:
        raise InputError(f"{name}: rotation block has determinant < 0 (a reflection, not a rotation)")
    out = M.copy()
    out[:3, :3] = orthonormalize(R)
    return out


def orthonormalize(R: np.ndarray) -> np.ndarray:
    """Nearest rotation matrix to R (SVD), determinant +1."""
    U, _, Vt = np.linalg.svd(np.asarray(R, dtype=float))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def make_transform(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """4x4 transform from a (3, 3) rotation and a (3,) translation in mm."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(t, dtype=float).reshape(3)
    return T


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid 4x4 transform: ``b_T_a = invert(a_T_b)``."""
    R = T[:3, :3]
    return make_transform(R.T, -R.T @ T[:3, 3])


def transform_points(a_T_b: np.ndarray, points_b: np.ndarray) -> np.ndarray:
    """Map (..., 3) points from frame b into frame a. NaN stays NaN."""
    p = np.asarray(points_b)
    R = a_T_b[:3, :3].astype(p.dtype if p.dtype in (np.float32, np.float64) else float)
    t = a_T_b[:3, 3].astype(R.dtype)
    return p @ R.T + t


def rotation_angle_deg(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Angle of the rotation R_a^T R_b, degrees (0 when equal)."""
    c = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def axis_angle_matrix(axis: np.ndarray, angle_deg: float) -> np.ndarray:
    """Rotation about a unit axis by angle (degrees, right hand)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    th = np.radians(angle_deg)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * (K @ K)


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = (0.0, 0.0, 1.0)) -> np.ndarray:
    """``world_T_camera`` for an OpenCV/Zivid camera (x right, y down, z forward) at ``eye`` looking at ``target``."""
    eye = np.asarray(eye, dtype=float)
    z = np.asarray(target, dtype=float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, dtype=float))
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return make_transform(np.column_stack([x, y, z]), eye)
