"""Simulated hand-eye calibration captures: a checkerboard seen by an organized camera from many robot poses.

Eye-in-hand: the board is fixed in the base, the camera on the flange (truth ``flange_T_camera``).
Eye-to-hand: the camera is fixed (truth ``base_T_camera``), the board on the flange.
Noise: camera depth noise, robot pose repeatability (the reported ``base_T_flange`` differs from the true
one by ~0.06 mm), a small scale error of the camera, image noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..calibration.boards import BoardSpec
from ..transforms import axis_angle_matrix, invert, look_at, make_transform
from .scene import CameraModel


@dataclass(frozen=True)
class BoardCapture:
    base_T_flange: np.ndarray  # reported by the robot (with repeatability noise)
    xyz: np.ndarray  # (rows, cols, 3) float32 mm, camera frame
    rgb: np.ndarray  # (rows, cols, 3) uint8


@dataclass(frozen=True)
class CalibrationSim:
    mode: str
    truth: np.ndarray  # flange_T_camera (eye-in-hand) or base_T_camera (eye-to-hand)
    board_pose: np.ndarray  # base_T_board (eye-in-hand) or flange_T_board (eye-to-hand)
    captures: list[BoardCapture]
    board: BoardSpec
    camera: CameraModel


def _random_rotation(rng: np.random.Generator, max_deg: float) -> np.ndarray:
    return axis_angle_matrix(rng.normal(size=3), rng.uniform(-max_deg, max_deg))


def render_board(board: BoardSpec, camera_T_board: np.ndarray, camera: CameraModel, rng: np.random.Generator,
                 noise_mm_at_700: float = 0.08, scale_error: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Organized cloud (camera frame, mm) and colour image of a checkerboard with a white border."""
    d = camera.ray_directions()
    board_T_camera = invert(camera_T_board)
    o = board_T_camera[:3, 3]
    db = d @ board_T_camera[:3, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -o[2] / db[..., 2]
    p = o + t[..., None] * db
    c, r = board.inner
    sq = board.square_mm
    if board.kind == "charuco":
        return _render_charuco(board, p, t, d, rng, noise_mm_at_700, scale_error)
    x, y = p[..., 0], p[..., 1]
    on = (t > 0) & (x > -2 * sq) & (x < (c + 1) * sq) & (y > -2 * sq) & (y < (r + 1) * sq)
    # colour: 2x2 supersampling of the square pattern (dark square at index (0, 0), before corner 0)
    shade = np.zeros(t.shape)
    for du in (-0.25, 0.25):
        for dv in (-0.25, 0.25):
            dd = d / d[..., 2:3] + np.array([du / camera.fx, dv / camera.fy, 0.0])  # quarter-pixel shift
            dbb = dd @ board_T_camera[:3, :3].T
            with np.errstate(divide="ignore", invalid="ignore"):
                tt = -o[2] / dbb[..., 2]
            pp = o + tt[..., None] * dbb
            i = np.floor(pp[..., 0] / sq) + 1
            j = np.floor(pp[..., 1] / sq) + 1
            inside = (i >= 0) & (i <= c) & (j >= 0) & (j <= r)
            dark = inside & ((i + j) % 2 == 0)
            shade += np.where(dark, 0.08, 0.92) / 4
    img = np.where(on, shade, 0.35) + rng.normal(0, 0.01, t.shape)
    rgb = np.repeat((np.clip(img, 0, 1) * 255).astype(np.uint8)[..., None], 3, axis=2)
    depth = np.where(on, t, np.nan)
    sigma = noise_mm_at_700 * (np.nan_to_num(depth) / 700.0) ** 2
    depth = depth + rng.normal(size=depth.shape) * sigma
    xyz = (depth[..., None] * d * (1.0 + scale_error)).astype(np.float32)
    return xyz, rgb


def _render_charuco(board, p, t, d, rng, noise_mm_at_700, scale_error):
    """ChArUco board textured from OpenCV's own board image (board frame: origin at the first inner corner)."""
    import cv2

    px_per_mm = 8.0
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, board.dictionary))
    cb = cv2.aruco.CharucoBoard((board.cols, board.rows), board.square_mm, board.marker_mm, dictionary)
    w, h = int(board.cols * board.square_mm * px_per_mm), int(board.rows * board.square_mm * px_per_mm)
    tex = cb.generateImage((w, h), marginSize=0).astype(np.float64) / 255.0
    # OpenCV's chessboard corner k sits at ((k % (cols-1)) + 1, (k // (cols-1)) + 1) squares from the image corner
    u = (p[..., 0] + board.square_mm) * px_per_mm
    v = (p[..., 1] + board.square_mm) * px_per_mm
    margin = board.square_mm * px_per_mm
    on = (t > 0) & (u > -margin) & (u < w + margin) & (v > -margin) & (v < h + margin)
    inside = on & (u >= 0) & (u < w - 1) & (v >= 0) & (v < h - 1)
    img = np.where(on, 0.92, 0.35)
    ui, vi = np.clip(u[inside], 0, w - 1).astype(int), np.clip(v[inside], 0, h - 1).astype(int)
    img[inside] = 0.08 + 0.84 * tex[vi, ui]
    img = img + rng.normal(0, 0.01, t.shape)
    rgb = np.repeat((np.clip(img, 0, 1) * 255).astype(np.uint8)[..., None], 3, axis=2)
    depth = np.where(on, t, np.nan)
    depth = depth + rng.normal(size=depth.shape) * noise_mm_at_700 * (np.nan_to_num(depth) / 700.0) ** 2
    return (depth[..., None] * d * (1.0 + scale_error)).astype(np.float32), rgb


def simulate_calibration(rng: np.random.Generator | int | None = None, mode: str = "eye-in-hand", poses: int = 20,
                         board: BoardSpec | None = None, camera: CameraModel | None = None,
                         repeatability_mm: float = 0.06, noise_mm_at_700: float = 0.08) -> CalibrationSim:
    """A calibration dataset with known truth (poses spread over a sphere cap, 500-800 mm from the board)."""
    rng = np.random.default_rng(rng)
    board = board or BoardSpec("checkerboard", 9, 6, 30.0)
    camera = camera or CameraModel().decimated(2)
    c, r = board.inner
    centre_b = np.array([(c - 1) * board.square_mm / 2, (r - 1) * board.square_mm / 2, 0.0])
    truth = make_transform(_random_rotation(rng, 30) @ axis_angle_matrix([1, 0, 0], 180),
                           rng.uniform(-120, 120, 3) + [0, 0, 150])
    if mode == "eye-in-hand":
        board_pose = make_transform(_random_rotation(rng, 10), [1500, 0, 200])  # base_T_board, board faces up
    else:
        board_pose = make_transform(_random_rotation(rng, 20), rng.uniform(-50, 50, 3) + [0, 0, 120])
        base_T_cam_fixed = look_at([1800, -900, 1400], [1500, 0, 600])
        truth = base_T_cam_fixed
    scale = rng.normal(0, 1e-4)
    captures = []
    for _ in range(poses):
        # camera (or board) pose: look at the board from a random direction within 35° of its normal
        tilt = np.radians(rng.uniform(5, 35))
        az = rng.uniform(0, 2 * np.pi)
        dist = rng.uniform(500, 800)
        view = np.array([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), -np.cos(tilt)])  # board z is into it
        eye_b = centre_b + dist * view
        board_T_cam = look_at(eye_b, centre_b + rng.uniform(-30, 30, 3) * [1, 1, 0], up=(0, -1, 0))
        board_T_cam[:3, :3] = board_T_cam[:3, :3] @ axis_angle_matrix([0, 0, 1], rng.uniform(-40, 40))
        camera_T_board = invert(board_T_cam)
        if mode == "eye-in-hand":
            base_T_flange = board_pose @ board_T_cam @ invert(truth)
        else:
            base_T_board = truth @ camera_T_board
            base_T_flange = base_T_board @ invert(board_pose)
        xyz, rgb = render_board(board, camera_T_board, camera, rng, noise_mm_at_700, scale)
        reported = base_T_flange.copy()
        reported[:3, 3] += rng.normal(0, repeatability_mm / np.sqrt(3), 3)
        reported[:3, :3] = reported[:3, :3] @ _random_rotation(rng, 0.003)
        captures.append(BoardCapture(reported, xyz, rgb))
    return CalibrationSim(mode, truth, board_pose, captures, board, camera)
