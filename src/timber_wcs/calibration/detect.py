"""Find the calibration board in one organized capture: corners in the colour image (sub-pixel), their 3D
positions from the cloud by a local plane fit (not the single noisy pixel), the board pose by a rigid fit.

Camera frame: x right, y down, z forward, mm. Board frame: OpenCV's (x along columns, y along rows,
z = x × y into the board), origin at the first inner corner.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CalibrationError
from .boards import BoardSpec
from .rigid import kabsch


@dataclass(frozen=True)
class BoardDetection:
    camera_T_board: np.ndarray  # (4, 4) mm
    corners_found: int
    corners_total: int
    fit_rms_mm: float
    corners_px: np.ndarray  # (n, 2)
    corners_camera: np.ndarray  # (n, 3) mm
    model_ids: np.ndarray  # (n,) index into board.corner_model()
    pnp_difference_mm: float | None = None  # |t_rigid - t_pnp| when intrinsics were given


def _gray(rgb: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)


def find_corners_2d(rgb: np.ndarray, board: BoardSpec) -> tuple[np.ndarray, np.ndarray]:
    """(n, 2) sub-pixel corners and their ids in ``board.corner_model()``; empty when not found."""
    import cv2

    gray = _gray(rgb)
    if board.kind == "checkerboard":
        ok, corners = cv2.findChessboardCornersSB(gray, board.inner, flags=cv2.CALIB_CB_EXHAUSTIVE
                                                  | cv2.CALIB_CB_ACCURACY)
        if not ok:
            return np.zeros((0, 2)), np.zeros(0, int)
        c = corners.reshape(-1, 2).astype(np.float64)
        c = _orient_checkerboard(gray, c, board)
        return c, np.arange(len(c))
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, board.dictionary))
    cb = cv2.aruco.CharucoBoard((board.cols, board.rows), board.square_mm, board.marker_mm, dictionary)
    detector = cv2.aruco.CharucoDetector(cb)
    corners, ids, _, _ = detector.detectBoard(gray)
    if ids is None or len(ids) < 4:
        return np.zeros((0, 2)), np.zeros(0, int)
    return corners.reshape(-1, 2).astype(np.float64), ids.reshape(-1).astype(int)


def _orient_checkerboard(gray: np.ndarray, c: np.ndarray, board: BoardSpec) -> np.ndarray:
    """Resolve the 180° ambiguity: the square diagonally before corner 0 is dark in our board model, its
    neighbour along x (before corner 0 in y, after it in x) light; reversed corner order otherwise."""
    cols, _ = board.inner
    step_x, step_y = c[1] - c[0], c[cols] - c[0]
    outside = c[0] - 0.5 * (step_x + step_y)
    inside = c[0] + 0.5 * (step_x - step_y)
    h, w = gray.shape

    def at(p):
        x, y = int(round(np.clip(p[0], 0, w - 1))), int(round(np.clip(p[1], 0, h - 1)))
        return float(gray[y, x])

    return c if at(outside) < at(inside) else c[::-1].copy()


def _ray_at(xyz: np.ndarray, u: float, v: float, window: int) -> tuple[np.ndarray | None, np.ndarray]:
    """Unit ray through sub-pixel (u, v) and the valid window points around it (camera frame)."""
    h, w = xyz.shape[:2]
    u0, v0 = int(round(u)), int(round(v))
    r0, r1, c0, c1 = max(v0 - window, 0), min(v0 + window + 1, h), max(u0 - window, 0), min(u0 + window + 1, w)
    pts = xyz[r0:r1, c0:c1].reshape(-1, 3).astype(np.float64)
    vv, uu = np.mgrid[r0:r1, c0:c1]
    ok = np.isfinite(pts).all(axis=1)
    if ok.sum() < 12:
        return None, pts[ok]
    p, uu, vv = pts[ok], uu.ravel()[ok], vv.ravel()[ok]
    d = p / np.linalg.norm(p, axis=1, keepdims=True)
    # rays vary smoothly with the pixel: an affine fit over the window gives the sub-pixel ray
    A = np.column_stack([np.ones(len(uu)), uu, vv])
    coef, *_ = np.linalg.lstsq(A, d, rcond=None)
    ray = np.array([1.0, u, v]) @ coef
    return ray / np.linalg.norm(ray), p


def corners_3d(xyz: np.ndarray, corners_px: np.ndarray, window: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) camera-frame corner positions (NaN where the cloud has too little data) and a validity mask."""
    out = np.full((len(corners_px), 3), np.nan)
    for i, (u, v) in enumerate(corners_px):
        ray, p = _ray_at(xyz, u, v, window)
        if ray is None:
            continue
        # local plane (total least squares) through the window, then the corner ray meets it
        c = p.mean(axis=0)
        n = np.linalg.eigh((p - c).T @ (p - c))[1][:, 0]
        r = (p - c) @ n
        keep = np.abs(r) < max(3.0 * 1.4826 * np.median(np.abs(r)), 0.05)  # drop mixed/outlier pixels
        if keep.sum() >= 9:
            c = p[keep].mean(axis=0)
            n = np.linalg.eigh((p[keep] - c).T @ (p[keep] - c))[1][:, 0]
        denom = ray @ n
        if abs(denom) < 0.05:
            continue
        out[i] = ray * (c @ n) / denom
    return out, np.isfinite(out).all(axis=1)


def detect_board(rgb: np.ndarray, xyz: np.ndarray, board: BoardSpec, intrinsics: np.ndarray | None = None,
                 min_corners: int = 6) -> BoardDetection:
    """Board pose ``camera_T_board`` from one organized capture; CalibrationError when the board is not found."""
    if xyz.ndim != 3 or rgb is None or rgb.shape[:2] != xyz.shape[:2]:
        raise CalibrationError("board detection needs an organized cloud with a colour image of the same size")
    px, ids = find_corners_2d(rgb, board)
    total = len(board.corner_model())
    if len(px) < min_corners:
        raise CalibrationError(f"board not found ({len(px)} of {total} corners)")
    pts, ok = corners_3d(xyz, px)
    if ok.sum() < min_corners:
        raise CalibrationError(f"board found but only {ok.sum()} corners have depth")
    model = board.corner_model()[ids[ok]]
    T, rms = kabsch(model, pts[ok])
    # one robust pass: drop corners > 3 RMS off (a corner on a hole or an edge pixel), refit
    res = np.linalg.norm(model @ T[:3, :3].T + T[:3, 3] - pts[ok], axis=1)
    good = res < max(3 * rms, 0.2)
    if good.sum() >= min_corners and not good.all():
        T, rms = kabsch(model[good], pts[ok][good])
    pnp = None
    if intrinsics is not None:
        import cv2

        okp, rvec, tvec = cv2.solvePnP(board.corner_model()[ids].astype(np.float64), px.astype(np.float64),
                                       np.asarray(intrinsics, float), None, flags=cv2.SOLVEPNP_ITERATIVE)
        if okp:
            pnp = float(np.linalg.norm(tvec.ravel() - T[:3, 3]))
    return BoardDetection(T, int(ok.sum()), total, rms, px[ok], pts[ok], ids[ok], pnp)
