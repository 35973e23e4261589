"""Plane fitting: least squares, RANSAC with least-squares refinement, and moment sums for bootstrapping.

Points are (N, 3) float arrays in mm; planes are ``geometry.Plane`` with unit normals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FitError
from .geometry import Plane


def fit_plane_lsq(points: np.ndarray, weights: np.ndarray | None = None) -> Plane:
    """Total least-squares plane (smallest principal axis) through (N, 3) points; N >= 3."""
    p = np.asarray(points, dtype=float)
    if len(p) < 3:
        raise FitError(f"plane fit needs at least 3 points, got {len(p)}")
    w = np.ones(len(p)) if weights is None else np.asarray(weights, dtype=float)
    sw = w.sum()
    c = (w[:, None] * p).sum(axis=0) / sw
    q = p - c
    cov = (w[:, None] * q).T @ q / sw
    _, vecs = np.linalg.eigh(cov)
    return Plane.from_point_normal(c, vecs[:, 0])


def orient_towards(plane: Plane, viewpoint: np.ndarray) -> Plane:
    """The plane with its normal pointing to the side ``viewpoint`` is on."""
    return plane if plane.distance(np.asarray(viewpoint, dtype=float)) >= 0 else plane.flipped()


@dataclass(frozen=True)
class PlaneFit:
    """A refined plane and how well it fits. rms_mm over the inliers; inliers is a boolean mask."""

    plane: Plane
    inliers: np.ndarray
    rms_mm: float
    sigma_mm: float  # robust (MAD) scale of the residuals


def ransac_plane(
    points: np.ndarray,
    threshold_mm: float,
    iterations: int,
    rng: np.random.Generator,
    *,
    max_eval_points: int = 20000,
) -> tuple[Plane, np.ndarray]:
    """RANSAC plane: best of ``iterations`` random 3-point hypotheses by inlier count.

    Hypotheses are scored on a random subset of at most ``max_eval_points`` points (the ranking of a
    dominant plane does not change), then the winner's inliers are taken over all points.
    """
    p = np.asarray(points, dtype=float)
    n = len(p)
    if n < 3:
        raise FitError(f"RANSAC needs at least 3 points, got {n}")
    sub = p if n <= max_eval_points else p[rng.choice(n, max_eval_points, replace=False)]
    idx = rng.integers(0, len(sub), size=(iterations, 3))
    a, b, c = sub[idx[:, 0]], sub[idx[:, 1]], sub[idx[:, 2]]
    normals = np.cross(b - a, c - a)
    norm = np.linalg.norm(normals, axis=1)
    good = norm > 1e-9
    if not good.any():
        raise FitError("RANSAC: all sampled point triples are collinear")
    normals = normals[good] / norm[good, None]
    offsets = np.einsum("ij,ij->i", normals, a[good])
    best, best_count = 0, -1
    for start in range(0, len(normals), 64):  # chunks keep the (chunk, points) matrix small
        d = np.abs(sub @ normals[start:start + 64].T - offsets[start:start + 64])
        counts = (d < threshold_mm).sum(axis=0)
        k = int(np.argmax(counts))
        if counts[k] > best_count:
            best, best_count = start + k, int(counts[k])
    plane = Plane(normals[best], float(offsets[best]))
    return plane, np.abs(plane.distance(p)) < threshold_mm


def refine_plane(points: np.ndarray, plane: Plane, threshold_mm: float, iterations: int = 4) -> PlaneFit:
    """Least-squares refinement on inliers, re-selecting inliers at min(threshold, 3 robust sigma)."""
    p = np.asarray(points, dtype=float)
    thr = threshold_mm
    inl = np.abs(plane.distance(p)) < thr
    for _ in range(iterations):
        if inl.sum() < 3:
            raise FitError("plane refinement lost its inliers")
        new = fit_plane_lsq(p[inl])
        if new.normal @ plane.normal < 0:
            new = new.flipped()
        plane = new
        r = plane.distance(p)
        sigma = 1.4826 * float(np.median(np.abs(r[inl])))
        thr = min(threshold_mm, max(3.0 * sigma, 1e-3))
        inl = np.abs(r) < thr
    r = plane.distance(p[inl])
    sigma = 1.4826 * float(np.median(np.abs(r))) if len(r) else float("nan")
    return PlaneFit(plane, inl, float(np.sqrt(np.mean(r**2))) if len(r) else float("nan"), sigma)


def cell_moments(points: np.ndarray, cell_mm: float) -> np.ndarray:
    """Per spatial cell: [count, sum x, sum y, sum z, sum xx, xy, xz, yy, yz, zz] (ncells, 10).

    Cells are cubes of ``cell_mm``; resampling whole cells keeps spatially correlated errors (waviness,
    saw marks) in the bootstrap instead of pretending every point is independent.
    """
    p = np.asarray(points, dtype=float)
    cells = np.floor((p - p.min(axis=0)) / cell_mm).astype(np.int64)
    dims = cells.max(axis=0) + 1
    key = (cells[:, 0] * dims[1] + cells[:, 1]) * dims[2] + cells[:, 2]  # one integer per cell
    _, inv = np.unique(key, return_inverse=True)
    k = inv.max() + 1
    c = p - p.mean(axis=0)  # centred for numerical accuracy
    cols = [np.ones(len(p)), c[:, 0], c[:, 1], c[:, 2], c[:, 0] * c[:, 0], c[:, 0] * c[:, 1],
            c[:, 0] * c[:, 2], c[:, 1] * c[:, 1], c[:, 1] * c[:, 2], c[:, 2] * c[:, 2]]
    out = np.zeros((k, 10))
    for j, col in enumerate(cols):
        out[:, j] = np.bincount(inv, weights=col, minlength=k)
    return out, p.mean(axis=0)


def bootstrap_planes(moments: np.ndarray, centre: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Planes refitted from re-weighted cell moments: weights (B, ncells) -> normals (B, 3), offsets (B,)."""
    m = weights @ moments  # (B, 10)
    n = m[:, 0:1]
    mean = m[:, 1:4] / n
    sxx, sxy, sxz, syy, syz, szz = (m[:, 4 + i] / n[:, 0] for i in range(6))
    cov = np.empty((len(m), 3, 3))
    cov[:, 0, 0], cov[:, 0, 1], cov[:, 0, 2] = sxx, sxy, sxz
    cov[:, 1, 1], cov[:, 1, 2], cov[:, 2, 2] = syy, syz, szz
    cov[:, 1, 0], cov[:, 2, 0], cov[:, 2, 1] = sxy, sxz, syz
    cov -= mean[:, :, None] * mean[:, None, :]
    _, vecs = np.linalg.eigh(cov)
    normals = vecs[:, :, 0]
    offsets = np.einsum("ij,ij->i", normals, mean + centre)
    return normals, offsets
