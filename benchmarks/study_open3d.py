"""Baseline: the study's compute_wcs_pointcloud.py construction with plain Open3D (for timing).

Quitral-Zapata et al. (2025) §2.5: closest point as crop reference, NaN filter, transform to world, crop
200 mm along world X, three sequential ``segment_plane`` fits on points near the median X / Y / Z with
inlier exclusion, three-plane intersection, axes from cross products, section by the mode of extreme
coordinates. Run as a script it prints its result and step times as JSON:

    python benchmarks/study_open3d.py SCAN.ply pose_capture_info.yaml
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import yaml


def study_wcs(ply_path: str, capture_info_path: str, crop_mm: float = 200.0, band_mm: float = 15.0) -> dict:
    t0 = time.perf_counter()
    import open3d as o3d
    from scipy.stats import mode

    with open(capture_info_path) as f:
        M = np.asarray(yaml.safe_load(f)["world_to_camera"], float)
    pcd = o3d.io.read_point_cloud(ply_path, remove_nan_points=False, remove_infinite_points=False)
    t_read = time.perf_counter()
    pts = np.asarray(pcd.points)
    cols = np.asarray(pcd.colors)
    valid = np.isfinite(pts).all(axis=1)
    pts, cols = pts[valid], cols[valid]
    closest = pts[np.argmin(pts[:, 2])]
    origin_w = M[:3, :3] @ closest + M[:3, 3]
    world = pts @ M[:3, :3].T + M[:3, 3]
    keep = world[:, 0] <= origin_w[0] + crop_mm
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(world[keep]))
    cloud.colors = o3d.utility.Vector3dVector(cols[keep])
    t_crop = time.perf_counter()
    remaining = np.asarray(cloud.points)
    models = []
    yz_inliers = None
    for axis in (0, 1, 2):  # YZ' (median X), XZ' (median Y), XY' (median Z)
        med = np.median(remaining[:, axis])
        sel = np.abs(remaining[:, axis] - med) < band_mm
        sub = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(remaining[sel]))
        model, inl = sub.segment_plane(distance_threshold=1.0, ransac_n=3, num_iterations=1000)
        models.append(np.asarray(model))
        idx = np.flatnonzero(sel)[inl]
        if axis == 0:
            yz_inliers = remaining[idx]
        remaining = np.delete(remaining, idx, axis=0)
    t_fit = time.perf_counter()
    N = np.array([m[:3] for m in models])
    D = -np.array([m[3] for m in models])
    origin = np.linalg.solve(N, D)
    n_yz, n_xz, n_xy = (n / np.linalg.norm(n) for n in N)
    x = np.cross(n_xz, n_xy)
    x /= np.linalg.norm(x)
    y = np.cross(n_xy, n_yz)
    y -= (y @ x) * x
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    R = np.column_stack([x, y, z])
    q = (yz_inliers - origin) @ R
    ys, zs = np.sort(q[:, 1])[-max(1, len(q) // 20):], np.sort(q[:, 2])[:max(1, len(q) // 20)]
    width = float(mode(np.round(ys, 1)).mode)
    height = float(-mode(np.round(zs, 1)).mode)
    t_sec = time.perf_counter()
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, origin
    return {"world_T_wcs": T.tolist(), "width": width, "height": height,
            "timings_s": {"read": t_read - t0, "crop": t_crop - t_read, "fit": t_fit - t_crop,
                          "section": t_sec - t_fit}}


if __name__ == "__main__":
    print(json.dumps(study_wcs(sys.argv[1], sys.argv[2])))
