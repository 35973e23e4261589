"""Cross-section from the end face: the far and bottom edges of the end face, fitted as lines.

The camera never sees the far side or the bottom face, so those two edges are where the end face stops.
For an organized camera-frame cloud each boundary is located to sub-pixel level: between the last pixel
on the end face and the first pixel off it, both pixel rays are intersected with the fitted end plane
and the edge is taken at the midpoint (the true edge is uniformly distributed between them). Per short
bin along the edge the outermost 10 % of these samples are kept (depth-edge pixels are often lost or
mixed, which only ever moves the apparent edge inwards), then a robust line is fitted; rounded corners
are excluded by trimming each edge's ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FitError
from .geometry import Line2, Plane, Section, face_line_in_end_plane, section_size

_BIN_MM = 3.0


@dataclass(frozen=True)
class SectionFit:
    section: Section
    far_line: Line2
    bottom_line: Line2
    sigma_width_mm: float
    sigma_height_mm: float
    far_rms_mm: float
    bottom_rms_mm: float
    samples: int
    subpixel: bool


def _ray_plane(dirs: np.ndarray, plane: Plane) -> np.ndarray:
    """Points where camera rays (from the camera origin) meet a plane given in the camera frame."""
    denom = dirs @ plane.normal
    with np.errstate(divide="ignore", invalid="ignore"):
        t = plane.offset / denom
    return dirs * t[:, None]


def boundary_samples_organized(end_mask: np.ndarray, xyz_cam: np.ndarray, end_cam: Plane,
                               ) -> tuple[np.ndarray, np.ndarray]:
    """Outline of the end face on the end plane, camera frame: (inside, outside) points, each (N, 3).

    For every pixel on the face whose next pixel along a row or column is off it, ``inside`` is where
    its ray meets the fitted end plane and ``outside`` where the next pixel's ray (extrapolated from the
    two before it) does: the edge lies between them. Ray-plane points carry no depth noise.
    """
    rows, cols = end_mask.shape
    ins, outs = [], []
    for di, dj in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        lo_r, hi_r = abs(di), rows - abs(di)
        lo_c, hi_c = abs(dj), cols - abs(dj)
        here, back, ahead = (end_mask[lo_r + k * di:hi_r + k * di, lo_c + k * dj:hi_c + k * dj] for k in (0, -1, 1))
        ii, jj = np.nonzero(here & back & ~ahead)
        if len(ii) == 0:
            continue
        ii, jj = ii + lo_r, jj + lo_c
        p_in = xyz_cam[ii, jj].astype(np.float64)
        p_prev = xyz_cam[ii - di, jj - dj].astype(np.float64)
        d_in = p_in / np.linalg.norm(p_in, axis=1, keepdims=True)
        d_prev = p_prev / np.linalg.norm(p_prev, axis=1, keepdims=True)
        a = _ray_plane(d_in, end_cam)
        b = _ray_plane(2 * d_in - d_prev, end_cam)  # neighbouring rays differ by an almost constant step
        ok = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
        ins.append(a[ok])
        outs.append(b[ok])
    if not ins:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.vstack(ins), np.vstack(outs)


def _repeated_median(u: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """Siegel's repeated-median line v = a + b u (50 % breakdown); returns (b, a).

    Same estimator as ``scipy.stats.siegelslopes``; written out because importing scipy.stats costs
    ~0.6 s per ``wcs compute`` process, and the edges have only a few dozen bins.
    """
    du = u[None, :] - u[:, None]
    dv = v[None, :] - v[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        slopes = np.where(du != 0, dv / du, np.nan)
    b = float(np.median(np.nanmedian(slopes, axis=1)))
    a = float(np.median(v - b * u))
    return b, a


def _robust_line(u: np.ndarray, v: np.ndarray, iterations: int = 8) -> tuple[float, float, float, np.ndarray]:
    """v = a + b u by iteratively re-weighted least squares (Tukey biweight); returns a, b, rms, weights."""
    b, a = _repeated_median(u, v)  # a start that chips and lost edge pixels cannot drag
    r = v - (a + b * u)
    s = max(1.4826 * np.median(np.abs(r)), 0.02)
    w = np.where(np.abs(r) < 4.685 * s, (1 - (r / (4.685 * s)) ** 2) ** 2, 0.0)
    for _ in range(iterations):
        A = np.column_stack([np.ones_like(u), u]) * np.sqrt(w)[:, None]
        sol, *_ = np.linalg.lstsq(A, v * np.sqrt(w), rcond=None)
        a, b = sol
        r = v - (a + b * u)
        s = max(1.4826 * np.median(np.abs(r[w > 0])), 0.02)
        c = 4.685 * s
        w = np.where(np.abs(r) < c, (1 - (r / c) ** 2) ** 2, 0.0)
    r = v - (a + b * u)
    rms = float(np.sqrt(np.average(r**2, weights=np.maximum(w, 1e-12))))
    return float(a), float(b), rms, w


def _edge_bins(along: np.ndarray, outward: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Second-outermost outline sample per bin of ``_BIN_MM`` along the edge (between lo and hi)."""
    keep = (along > lo) & (along < hi)
    along, outward = along[keep], outward[keep]
    if len(along) == 0:
        return np.zeros(0), np.zeros(0)
    idx = np.floor((along - lo) / _BIN_MM).astype(int)
    order = np.argsort(idx, kind="stable")
    idx, along, outward = idx[order], along[order], outward[order]
    cuts = np.flatnonzero(np.diff(idx)) + 1
    us, vs = [], []
    for a_grp, o_grp in zip(np.split(along, cuts), np.split(outward, cuts), strict=False):
        n = len(o_grp)
        if n >= 4:
            us.append(a_grp.mean())
            vs.append(np.partition(o_grp, n - 2)[n - 2])
    return np.asarray(us), np.asarray(vs)


def _edge_line(along: np.ndarray, outward: np.ndarray, lo: float, hi: float) -> tuple[float, float, float, int]:
    """Edge ``outward = a + b * along`` from outline samples; returns a, b, rms, bins used.

    A robust line through each bin's outer samples gives the edge's direction (chips and lost pixels at
    the depth edge only ever lie inside, and are rejected). The true last pixel of each row or column
    lies between 0 and one pixel step inside the edge, a lost one a step further in: so the line is then
    moved out to the 2nd percentile of the samples' distances inside it — the edge itself, to within
    about 2 % of a pixel.
    """
    u, v = _edge_bins(along, outward, lo, hi)
    if len(u) < 5:
        return np.nan, np.nan, np.nan, len(u)
    a, b, rms, w = _robust_line(u, v)
    keep = (along > lo) & (along < hi)
    inside = (a + b * along[keep]) - outward[keep]
    good_bins = np.floor((u[w > 0] - lo) / _BIN_MM).astype(int)
    in_good = np.isin(np.floor((along[keep] - lo) / _BIN_MM).astype(int), good_bins)
    near = inside[in_good & (inside > -1.0) & (inside < 2.0)]
    if len(near) >= 20:
        a -= float(np.percentile(near, 2.0))
    return a, b, rms, len(u)


def fit_section(
    samples_wcs: np.ndarray,
    planes_wcs: dict[str, Plane],
    y_sign: float,
    trim: float,
    subpixel: bool,
) -> SectionFit:
    """Width and Height from end-face edge samples (N, 3) in WCS coordinates (mm).

    ``y_sign`` is +1 when the material lies at +y (camera sees the side whose outward normal is -y).
    """
    y, z = samples_wcs[:, 1] * y_sign, samples_wcs[:, 2]
    if len(y) < 20:
        raise FitError(f"end face outline: {len(y)} edge points (need >= 20) — is the end face in view?")
    # rough extents, then the two edges away from the rounded corners
    w0 = np.percentile(y, 99.5)
    h0 = -np.percentile(z, 0.5)
    if w0 < 5 or h0 < 5:
        raise FitError(f"end face outline too small ({w0:.1f} x {h0:.1f} mm)")
    far_half, low_half = y > 0.5 * w0, z < -0.5 * h0
    a1, b1, rms1, n1 = _edge_line(z[far_half], y[far_half], -h0 * (1 - trim), -h0 * trim)  # y = a1 + b1 z
    a2, b2, rms2, n2 = _edge_line(y[low_half], -z[low_half], w0 * trim, w0 * (1 - trim))  # -z = a2 + b2 y
    if n1 < 5 or n2 < 5:
        missing = "far side" if n1 < 5 else "bottom"
        raise FitError(f"end face {missing} edge not found ({min(n1, n2)} bins) — is it hidden?")

    def lines(a1, b1, a2, b2):
        # back to signed WCS: y = y_sign * (a1 + b1 z)  ->  y - y_sign b1 z = y_sign a1
        far = Line2(*_unit(1.0, -y_sign * b1, y_sign * a1, outward=(y_sign, 0.0)))
        bot = Line2(*_unit(-b2 * y_sign, -1.0, a2, outward=(0.0, -1.0)))
        return far, bot

    end = planes_wcs["end"]
    side_line = face_line_in_end_plane(planes_wcs["side"], end)
    top_line = face_line_in_end_plane(planes_wcs["top"], end)
    far, bot = lines(a1, b1, a2, b2)
    sec = section_size(side_line, far, top_line, bot)
    # 1-sigma from the scatter of the edge fits (rms over the bins, ~ n bins per edge)
    sig_w = float(rms1 / np.sqrt(max(n1, 1)) * 2.0)
    sig_h = float(rms2 / np.sqrt(max(n2, 1)) * 2.0)
    return SectionFit(sec, far, bot, sig_w, sig_h, float(rms1), float(rms2), len(y), subpixel)


def _unit(a: float, b: float, c: float, outward: tuple[float, float]) -> tuple[float, float, float]:
    s = np.hypot(a, b)
    a, b, c = a / s, b / s, c / s
    if a * outward[0] + b * outward[1] < 0:
        a, b, c = -a, -b, -c
    return a, b, c


def study_section(end_points_wcs: np.ndarray, top_share: float = 0.05, decimals: int = 1) -> tuple[float, float]:
    """The study's Width/Height: mode of the extreme y (largest) and z (smallest) coordinates.

    Quitral-Zapata et al. (2025) §2.5 step 7 take ``scipy.stats.mode`` of the end-face inliers' WCS
    coordinates "with the highest Y-values" / "lowest Z-values"; the subset size and rounding are not
    published, so we use the top 5 % and 0.1 mm. Kept for comparison in benchmarks.
    """
    from scipy.stats import mode

    y = np.abs(end_points_wcs[:, 1])
    z = end_points_wcs[:, 2]
    ys = np.sort(y)[-max(1, int(top_share * len(y))):]
    zs = np.sort(z)[:max(1, int(top_share * len(z)))]
    return float(mode(np.round(ys, decimals)).mode), float(-mode(np.round(zs, decimals)).mode)
