"""Coarse planar segments of a scan: normals on a sampled grid, then region growing by normal and offset.

Like PCL's organized multi-plane segmentation: neighbours whose normals agree and that lie on each
other's tangent planes are joined; connected components are the candidate faces. Works on organized
clouds (grid neighbours) and unorganized ones (k nearest neighbours).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .geometry import Plane
from .planes import fit_plane_lsq, orient_towards


@dataclass(frozen=True)
class Segment:
    """A planar patch found on the coarse grid (world frame, mm); normal points towards the camera."""

    plane: Plane
    points: np.ndarray  # (n, 3)
    rms_mm: float

    @property
    def size(self) -> int:
        return len(self.points)


def organized_stride(xyz: np.ndarray, pitch_mm: float) -> int:
    """Grid stride giving about ``pitch_mm`` between samples on the nearest surfaces of an organized cloud.

    Uses the angle between neighbouring pixel rays (independent of surface slant) and the 10th percentile
    of the range (the beam is normally the closest thing in view). The cloud is in the camera frame.
    """
    a, b = xyz[::7, :-1:7].astype(np.float64), xyz[::7, 1::7].astype(np.float64)
    ra, rb = np.linalg.norm(a, axis=-1), np.linalg.norm(b, axis=-1)
    with np.errstate(invalid="ignore"):
        cosang = np.einsum("...i,...i", a, b) / (ra * rb)
    ok = np.isfinite(cosang)
    if not ok.any():
        return 1
    ang = np.arccos(np.clip(np.median(cosang[ok]), -1, 1))
    near = np.percentile(ra[ok], 10)
    return int(max(1, round(pitch_mm / max(ang * near, 1e-6))))


def block_mean(xyz: np.ndarray, stride: int, min_share: float = 0.25) -> np.ndarray:
    """(rows // stride, cols // stride, 3) means of the valid points in each stride x stride block.

    Unlike plain sub-sampling this keeps faces that come back fragmented (rough wood at a grazing angle,
    dropouts) and averages the noise down. Blocks with less than ``min_share`` valid points are NaN.
    """
    if stride == 1:
        return xyz.astype(np.float64)
    r, c = (xyz.shape[0] // stride) * stride, (xyz.shape[1] // stride) * stride
    blocks = xyz[:r, :c].reshape(r // stride, stride, c // stride, stride, 3)
    valid = np.isfinite(blocks[..., 2])
    count = valid.sum(axis=(1, 3))
    total = np.where(valid[..., None], blocks, 0.0).sum(axis=(1, 3), dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / count[..., None]
    mean[count < min_share * stride * stride] = np.nan
    return mean


def grid_normals(grid: np.ndarray, viewpoint: np.ndarray, span: int = 1) -> np.ndarray:
    """(rows, cols, 3) unit normals from central differences ``span`` cells apart, NaN where undefined.

    Normals point towards ``viewpoint`` (the camera): the outward normal of every face the camera sees.
    """
    n = np.full(grid.shape, np.nan, dtype=np.float64)
    g = grid.astype(np.float64)
    a = g[span:-span, 2 * span:] - g[span:-span, :-2 * span]
    b = g[2 * span:, span:-span] - g[:-2 * span, span:-span]
    c = np.cross(a, b)
    norm = np.linalg.norm(c, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = c / norm
    centre = g[span:-span, span:-span]
    flip = np.einsum("...i,...i", c, viewpoint - centre) < 0
    c[flip] *= -1
    n[span:-span, span:-span] = c
    return n


def normal_modes(normals: np.ndarray, tolerance_deg: float, min_count: int, max_modes: int = 16,
                 sample: int = 2000, seed: int = 0) -> np.ndarray:
    """Cluster (N, 3) unit normals around their dominant directions; label per normal, -1 = none.

    Greedy mode seeking on a sample: the direction with most normals within ``tolerance_deg`` becomes a
    mode (refined as their mean), its normals are taken out, and so on. Normals on rounded edges fall
    between modes, which is what separates adjacent faces.
    """
    n = len(normals)
    labels = np.full(n, -1, np.int32)
    if n == 0:
        return labels
    rng = np.random.default_rng(seed)
    sub = normals[rng.choice(n, min(sample, n), replace=False)]
    cos_t = np.cos(np.radians(tolerance_deg))
    free = np.ones(n, bool)
    free_sub = np.ones(len(sub), bool)
    for k in range(max_modes):
        S = sub[free_sub]
        if len(S) < 10:
            break
        counts = (cos_t < (S @ S.T)).sum(axis=1)
        seed_n = S[np.argmax(counts)]
        mode = seed_n
        for _ in range(3):
            near = free & (normals @ mode > cos_t)
            if not near.any():
                break
            mode = normals[near].mean(axis=0)
            mode /= np.linalg.norm(mode)
        near = free & (normals @ mode > cos_t)
        if near.sum() < min_count:
            break
        labels[near] = k
        free &= ~near
        free_sub &= ~(sub @ mode > cos_t)
    return labels


def segment_organized(grid: np.ndarray, normals: np.ndarray, tolerance_deg: float,
                      max_offset_mm: float = 2.0, min_points: int = 50) -> np.ndarray:
    """Component label per grid cell (-1 = no segment): 4-neighbours of one normal mode, on one plane."""
    rows, cols = grid.shape[:2]
    valid = np.isfinite(normals[..., 0]) & np.isfinite(grid[..., 0])
    mode = np.full((rows, cols), -1, np.int32)
    mode[valid] = normal_modes(normals[valid], tolerance_deg, min_points)
    valid &= mode >= 0
    ids = np.arange(rows * cols).reshape(rows, cols)
    src, dst = [], []
    for di, dj in ((0, 1), (1, 0)):
        a = (slice(0, rows - di), slice(0, cols - dj))
        b = (slice(di, rows), slice(dj, cols))
        na, nb = normals[a], normals[b]
        dp = grid[b] - grid[a]
        ok = valid[a] & valid[b] & (mode[a] == mode[b])
        with np.errstate(invalid="ignore"):
            off = np.abs(np.einsum("...i,...i", na, dp)) + np.abs(np.einsum("...i,...i", nb, dp))
            ok &= off < max_offset_mm
        src.append(ids[a][ok])
        dst.append(ids[b][ok])
    src, dst = np.concatenate(src), np.concatenate(dst)
    graph = coo_matrix((np.ones(len(src), bool), (src, dst)), shape=(rows * cols, rows * cols))
    _, labels = connected_components(graph, directed=False)
    labels = labels.reshape(rows, cols)
    labels[~valid] = -1
    return labels


def segments_from_labels(points: np.ndarray, labels: np.ndarray, viewpoint: np.ndarray,
                         min_points: int) -> list[Segment]:
    """Planar segments (largest first) from per-point labels; small components are dropped."""
    lab = labels.reshape(-1)
    pts = points.reshape(-1, 3)
    keep = lab >= 0
    lab, pts = lab[keep], pts[keep]
    counts = np.bincount(lab)
    big = np.nonzero(counts >= min_points)[0]
    order = np.argsort(lab, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)])
    out = []
    for k in big[np.argsort(-counts[big])]:
        p = pts[order[starts[k]:starts[k + 1]]].astype(np.float64)
        plane = orient_towards(fit_plane_lsq(p), viewpoint)
        r = plane.distance(p)
        out.append(Segment(plane, p, float(np.sqrt(np.mean(r**2)))))
    return out


def coarse_segments(world_xyz: np.ndarray, viewpoint: np.ndarray, pitch_mm: float, tolerance_deg: float,
                    min_points: int) -> list[Segment]:
    """Candidate faces of an organized (rows, cols, 3) or unorganized (N, 3) world cloud."""
    if world_xyz.ndim == 3:
        grid = world_xyz
        normals = grid_normals(grid, viewpoint)
        labels = segment_organized(grid, normals, tolerance_deg)
        return segments_from_labels(grid, labels, viewpoint, min_points)
    return _segments_unorganized(world_xyz, viewpoint, pitch_mm, tolerance_deg, min_points)


def _segments_unorganized(points: np.ndarray, viewpoint: np.ndarray, pitch_mm: float, tolerance_deg: float,
                          min_points: int, k: int = 10) -> list[Segment]:
    from scipy.spatial import cKDTree

    p = points[np.isfinite(points).all(axis=1)].astype(np.float64)
    # voxel sub-sampling to the coarse pitch: one point (the first) per voxel
    keys = np.floor(p / pitch_mm).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    p = p[np.sort(first)]
    tree = cKDTree(p)
    dist, nb = tree.query(p, k=k + 1)
    nbrs = p[nb[:, 1:]]
    q = nbrs - nbrs.mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", q, q)
    _, vecs = np.linalg.eigh(cov)
    normals = vecs[:, :, 0]
    flip = np.einsum("ij,ij->i", normals, viewpoint - p) < 0
    normals[flip] *= -1
    spacing = np.median(dist[:, 1])
    src = np.repeat(np.arange(len(p)), k)
    dst = nb[:, 1:].reshape(-1)
    ok = dist[:, 1:].reshape(-1) < 3 * spacing
    ok &= np.einsum("ij,ij->i", normals[src], normals[dst]) > np.cos(np.radians(tolerance_deg))
    dp = p[dst] - p[src]
    off = np.abs(np.einsum("ij,ij->i", normals[src], dp)) + np.abs(np.einsum("ij,ij->i", normals[dst], dp))
    ok &= off < max(2.0, 0.3 * spacing)
    graph = coo_matrix((np.ones(ok.sum(), bool), (src[ok], dst[ok])), shape=(len(p), len(p)))
    _, labels = connected_components(graph, directed=False)
    return segments_from_labels(p, labels, viewpoint, min_points)
