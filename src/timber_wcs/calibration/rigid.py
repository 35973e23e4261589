"""Rigid fit of corresponding 3D points (Kabsch / SVD), mm."""

from __future__ import annotations

import numpy as np

from ..errors import CalibrationError
from ..transforms import make_transform


def kabsch(model: np.ndarray, measured: np.ndarray) -> tuple[np.ndarray, float]:
    """``a_T_b`` mapping (N, 3) points ``model`` (frame b) onto ``measured`` (frame a), and the RMS in mm."""
    P, Q = np.asarray(model, float), np.asarray(measured, float)
    if len(P) < 3 or P.shape != Q.shape:
        raise CalibrationError(f"rigid fit needs >= 3 matching points, got {len(P)} and {len(Q)}")
    cp, cq = P.mean(axis=0), Q.mean(axis=0)
    H = (P - cp).T @ (Q - cq)
    U, S, Vt = np.linalg.svd(H)
    if S[1] < 1e-9 * max(S[0], 1e-12):
        raise CalibrationError("rigid fit: the points are collinear")
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    T = make_transform(R, cq - R @ cp)
    rms = float(np.sqrt(np.mean(np.sum((P @ R.T + T[:3, 3] - Q) ** 2, axis=1))))
    return T, rms
