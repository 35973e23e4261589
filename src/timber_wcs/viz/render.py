"""Headless pictures (OpenCV drawing, no display): the cropped cloud coloured by face, the WCS axes and
the measured section, seen from the camera's direction."""

from __future__ import annotations

from pathlib import Path

import numpy as np

FACE_BGR = {0: (60, 60, 230), 1: (60, 190, 60), 2: (230, 120, 40), -1: (170, 170, 170)}  # end, side, top


def render_wcs_png(
    path: str | Path,
    points_world: np.ndarray,
    face: np.ndarray,
    world_T_wcs: np.ndarray,
    world_T_camera: np.ndarray,
    section_corners_yz: np.ndarray,
    end_plane_x: callable,
    lines: list[str],
    size: tuple[int, int] = (1000, 750),
) -> Path:
    """Write a PNG: points (N, 3) world mm coloured by ``face`` (0 end, 1 side, 2 top, -1 other).

    ``end_plane_x(y, z)`` gives the WCS x of the end plane, to draw the section outline on it.
    """
    import cv2

    W, H = size
    cam_T_world = np.linalg.inv(world_T_camera)
    pts = points_world[:: max(1, len(points_world) // 150000)]
    fc = face[:: max(1, len(points_world) // 150000)]
    pc = pts @ cam_T_world[:3, :3].T + cam_T_world[:3, 3]
    ok = pc[:, 2] > 1
    pc, fc = pc[ok], fc[ok]
    uv = pc[:, :2] / pc[:, 2:3]
    lo, hi = np.percentile(uv, 0.5, axis=0), np.percentile(uv, 99.5, axis=0)
    scale = 0.8 * min(W / max(hi[0] - lo[0], 1e-6), (H - 90) / max(hi[1] - lo[1], 1e-6))
    centre = (lo + hi) / 2

    def project(p_world: np.ndarray) -> np.ndarray:
        c = p_world @ cam_T_world[:3, :3].T + cam_T_world[:3, 3]
        u = c[..., :2] / c[..., 2:3]
        return np.column_stack([(u[..., 0] - centre[0]) * scale + W / 2,
                                (u[..., 1] - centre[1]) * scale + (H + 90) / 2])

    img = np.full((H, W, 3), 255, np.uint8)
    order = np.argsort(-pc[:, 2])  # far first, near points drawn on top
    px = project(pts[ok][order]).astype(int)
    fco = fc[order]
    inside = (px[:, 0] >= 0) & (px[:, 0] < W) & (px[:, 1] >= 0) & (px[:, 1] < H)
    colours = np.array([FACE_BGR[int(k)] for k in (-1, 0, 1, 2)], np.uint8)
    img[px[inside, 1], px[inside, 0]] = colours[fco[inside] + 1]
    img = cv2.erode(img, np.ones((2, 2), np.uint8))  # thicken points (white background)
    o = world_T_wcs[:3, 3]
    R = world_T_wcs[:3, :3]
    # the section outline in the end plane
    corners = []
    for y, z in section_corners_yz:
        corners.append(o + R @ np.array([end_plane_x(y, z), y, z]))
    cp = project(np.array(corners)).astype(int)
    cv2.polylines(img, [cp.reshape(-1, 1, 2)], True, (0, 200, 230), 2, cv2.LINE_AA)
    axis_len = 60.0
    for i, (col, name) in enumerate((((0, 0, 255), "x"), ((0, 160, 0), "y"), ((255, 0, 0), "z"))):
        a, b = project(np.array([o, o + axis_len * R[:, i]])).astype(int)
        cv2.arrowedLine(img, tuple(a), tuple(b), col, 3, cv2.LINE_AA, tipLength=0.15)
        cv2.putText(img, name, tuple(b + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.7, col, 2, cv2.LINE_AA)
    for i, text in enumerate(lines):
        cv2.putText(img, text, (12, 26 + 24 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (20, 20, 20), 1, cv2.LINE_AA)
    legend = [("end face", 0), ("side face", 1), ("top face", 2), ("not used", -1)]
    for i, (name, k) in enumerate(legend):
        x0 = W - 150
        y0 = 24 + 22 * i
        cv2.rectangle(img, (x0, y0 - 12), (x0 + 14, y0 + 2), FACE_BGR[k], -1)
        cv2.putText(img, name, (x0 + 20, y0), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (20, 20, 20), 1, cv2.LINE_AA)
    ok_, buf = cv2.imencode(".png", img)
    from ..io.yamlio import write_text_atomic

    return write_text_atomic(path, buf.tobytes())
