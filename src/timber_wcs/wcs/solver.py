"""The WCS solver: one organized scan + ``world_T_camera`` -> KUKA BASE, section and quality.

Steps (Quitral-Zapata et al. 2025, §2.5, made robust):
 1. validate the transform and the units; drop NaN; find the beam's faces on a coarse grid
    (region growing + corner test, ``faces``), which also gives the beam's own axis;
 2. crop the exposed end along that axis (``crop_length_mm``), at full resolution;
 3. three sequential RANSAC planes with inlier exclusion — side and top, then the end face, which the long
    faces bound — each refined by least squares away from the rounded edges; a second pass re-selects
    points with the refined planes;
 4. origin = intersection of the three planes, axes from their normals (``geometry.frame_from_planes``);
 5. section from the end face's outline (``section``), or from the support plane when the end face is flush
    with the table edge; quality: RMS, squareness, bootstrap 1-sigma;
 6. refuse (FitError) instead of returning a result that failed a check.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from time import perf_counter
from typing import Any

import cv2
import numpy as np

from ..errors import FitError, InputError
from ..io.clouds import Cloud
from ..kuka import matrix_to_xyzabc
from ..transforms import check_transform, invert, transform_points
from .faces import identify_faces
from .geometry import Plane, angle_between_deg, face_line_in_end_plane, frame_from_planes, section_size
from .planes import PlaneFit, bootstrap_planes, cell_moments, ransac_plane, refine_plane
from .section import SectionFit, boundary_samples_organized, fit_section
from .segment import block_mean, coarse_segments, organized_stride
from .settings import SolverSettings

FACE_ORDER = ("end", "side", "top")  # the study's YZ', XZ', XY' planes
FACE_CODES = {"end": 0, "side": 1, "top": 2}
_ROLL_OFF_MM = 0.0  # depth behind the end plane still counted as the end face's rounded rim


@dataclass(frozen=True)
class WcsResult:
    """Everything ``compute_wcs`` found. World frame = the robot base frame of ``world_T_camera``."""

    world_T_wcs: np.ndarray  # (4, 4) mm
    xyzabc: list[float]  # KUKA X Y Z (mm) A B C (deg)
    section: SectionFit
    planes_world: dict[str, Plane]
    fits: dict[str, PlaneFit]
    quality: dict[str, Any]
    cropped_world: np.ndarray  # (N, 3) float32 mm, world frame
    cropped_rgb: np.ndarray | None  # (N, 3) uint8
    cropped_face: np.ndarray  # (N,) int8: -1 other, 0 end, 1 side, 2 top
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def width_mm(self) -> float:
        return self.section.section.width_mm

    @property
    def height_mm(self) -> float:
        return self.section.section.height_mm


def check_units(cloud: Cloud, world_T_camera: np.ndarray) -> None:
    """InputError when the cloud or the transform look like metres (or nonsense) instead of mm."""
    pts = cloud.xyz.reshape(-1, 3)
    sample = pts[:: max(1, len(pts) // 20000)]
    sample = sample[np.isfinite(sample).all(axis=1)]
    if len(sample) == 0:
        raise FitError("the scan has no valid points (all NaN) — check the capture and the lighting")
    rng_mm = float(np.median(np.linalg.norm(sample, axis=1)))
    if rng_mm < 20.0:
        raise InputError(f"cloud coordinates look like metres (median distance from the camera {rng_mm:.3g}); "
                         "timber-wcs needs millimetres — convert the file or pass --cloud-unit m")
    if rng_mm > 20000.0:
        raise InputError(f"cloud points are {rng_mm:.0f} mm from the camera on median — wrong units?")
    t = float(np.linalg.norm(world_T_camera[:3, 3]))
    if t < 5.0:
        raise InputError(f"world_to_camera translation is {t:.3g} — looks like metres; it must be in mm")


def _extent_until_gap(v: np.ndarray, bin_mm: float = 2.0, gap_bins: int = 2, density: float = 0.05) -> float:
    """How far (mm) values run on from where they start before a gap of ``gap_bins`` sparse bins.

    A bin is sparse below ``density`` x the median bin count: the one-pixel strip where a clamp or a
    table edge touches a face does not bridge the gap beyond the face's edge.
    """
    v = v[np.isfinite(v)]
    v = v[v > -bin_mm]
    if len(v) == 0:
        return 0.0
    counts = np.bincount(np.floor((v + bin_mm) / bin_mm).astype(int))
    full = counts >= density * np.median(counts[counts > 0])
    first = int(np.flatnonzero(full)[0])
    sparse = np.flatnonzero(np.convolve(~full[first:], np.ones(gap_bins, int), "valid") == gap_bins)
    stop = (first + sparse[0]) * bin_mm - bin_mm if len(sparse) else np.inf
    inside = v[v < stop]
    return float(np.percentile(inside, 99.9)) if len(inside) else 0.0


def _near_and_inside(q: np.ndarray, planes: dict[str, Plane], s: SolverSettings) -> dict[str, np.ndarray]:
    """Masks of points near each face and well inside the other two (away from rounded edges)."""
    dist = {k: planes[k].distance(q) for k in FACE_ORDER}
    out = {}
    for k in FACE_ORDER:
        m = np.abs(dist[k]) < s.fit_band_mm
        for other in FACE_ORDER:
            if other != k:
                m &= dist[other] < -s.edge_margin_mm
        out[k] = m
    return out


def _fit_faces(q: np.ndarray, planes: dict[str, Plane], s: SolverSettings, rng: np.random.Generator,
               use_ransac: bool, y_sign: float, runs: tuple[float, float] | None = None,
               ) -> tuple[dict[str, PlaneFit], tuple[float, float]]:
    """Fit side, top, then end face (each excluding earlier inliers); returns fits and (width, height) runs.

    The top face's run across y and the side face's run down z bound the end face, so a coplanar
    neighbour (a table edge flush with the end, a second beam) is not taken for this beam; the end face
    is fitted last for that reason.
    """
    cand = _near_and_inside(q, planes, s)
    pad = s.edge_margin_mm - 1.0
    if runs is not None:
        cand["top"] &= q[:, 1] * y_sign < runs[0] + pad
        cand["side"] &= -q[:, 2] < runs[1] + pad
    taken = np.zeros(len(q), bool)
    fits: dict[str, PlaneFit] = {}
    for k in ("side", "top", "end"):
        if k == "end":
            runs = (_extent_until_gap(q[fits["top"].inliers, 1] * y_sign),
                    _extent_until_gap(-q[fits["side"].inliers, 2]))
            cand["end"] &= (q[:, 1] * y_sign < runs[0] + pad) & (-q[:, 2] < runs[1] + pad)
        idx = np.flatnonzero(cand[k] & ~taken)  # inliers of earlier planes are excluded
        if len(idx) < s.min_face_points:
            raise FitError(f"{k} face: {len(idx)} points near the plane (need >= {s.min_face_points}) — "
                           "move the camera closer, check the crop length or what hides the face")
        pts = q[idx].astype(np.float64)
        if use_ransac:
            plane, _ = ransac_plane(pts, s.ransac_threshold_mm, s.ransac_iterations, rng)
        else:
            plane = planes[k]
        fit = refine_plane(pts, plane, s.ransac_threshold_mm)
        if fit.plane.normal @ planes[k].normal < 0:
            fit = PlaneFit(fit.plane.flipped(), fit.inliers, fit.rms_mm, fit.sigma_mm)
        n_in = int(fit.inliers.sum())
        if n_in < s.min_face_points:
            raise FitError(f"{k} face: {n_in} inliers (need >= {s.min_face_points}) — the face is too small "
                           "in view or too rough")
        mask = np.zeros(len(q), bool)
        mask[idx[fit.inliers]] = True
        taken |= mask
        fits[k] = PlaneFit(fit.plane, mask, fit.rms_mm, fit.sigma_mm)
    return {k: fits[k] for k in FACE_ORDER}, runs


def compute_wcs(cloud: Cloud, world_T_camera: np.ndarray, settings: SolverSettings | None = None) -> WcsResult:
    """Measure the WCS of the beam end in ``cloud`` (camera frame, mm); raise FitError when not sure."""
    s = settings or SolverSettings()
    rng = np.random.default_rng(s.seed)
    timings: dict[str, float] = {}
    t0 = perf_counter()
    world_T_camera = check_transform(world_T_camera, "world_to_camera")
    check_units(cloud, world_T_camera)
    xyz = cloud.xyz
    organized = cloud.organized
    viewpoint = world_T_camera[:3, 3]

    # 1. faces on a coarse grid (world frame)
    if organized:
        stride = organized_stride(xyz, s.coarse_pitch_mm)
        coarse = transform_points(world_T_camera, block_mean(xyz, stride))
    else:
        coarse = transform_points(world_T_camera, xyz.astype(np.float64))
    segments = coarse_segments(coarse, viewpoint, s.coarse_pitch_mm, s.normal_tolerance_deg, s.min_segment_points)
    if not segments:
        raise FitError("no planar surface found in the scan — no beam in view?")
    triple = identify_faces(segments, s, coarse.reshape(-1, 3), viewpoint)
    world_T_wcs0 = frame_from_planes(triple.end.plane, triple.side.plane, triple.top.plane)

    # 2. crop along the beam's own axis, full resolution, in the preliminary WCS
    flat = xyz.reshape(-1, 3)
    wcs0_T_world = invert(world_T_wcs0)
    wcs0_T_camera = wcs0_T_world @ world_T_camera
    # the material lies behind the camera-side face: at +y when that face's outward normal is -y
    y_sign = -1.0 if triple.side.plane.normal @ world_T_wcs0[:3, 1] > 0 else 1.0
    m = 10.0
    lo = np.array([-m, -m if y_sign > 0 else -s.max_section_mm, -s.max_section_mm])
    hi = np.array([s.crop_length_mm, s.max_section_mm if y_sign > 0 else m, m])

    def in_box(q: np.ndarray) -> np.ndarray:
        return np.all((q > lo) & (q < hi), axis=-1)

    if organized:
        # only the image window where coarse cells fall in the crop box is looked at in full resolution
        cells = in_box(transform_points(wcs0_T_world, coarse))
        rr, cc = np.nonzero(cells)
        if len(rr) == 0:
            raise FitError("nothing of the beam inside the crop box — check crop_length_mm and max_section_mm")
        r0, r1 = max(rr.min() - 1, 0) * stride, min((rr.max() + 2) * stride, xyz.shape[0])
        c0, c1 = max(cc.min() - 1, 0) * stride, min((cc.max() + 2) * stride, xyz.shape[1])
        win = np.zeros(xyz.shape[:2], bool)
        win[r0:r1, c0:c1] = True
        candidates = np.flatnonzero(win.reshape(-1))
    else:
        candidates = np.arange(len(flat))
    sub = flat[candidates]
    ok = np.isfinite(sub).all(axis=1)
    n_valid = int(np.isfinite(flat[:, 2]).sum())
    valid = candidates[ok]
    q = transform_points(wcs0_T_camera, sub[ok])
    box = in_box(q)
    crop_idx = valid[box]
    qc = q[box].astype(np.float64)
    timings["crop"] = perf_counter() - t0

    # 3. planes at full resolution: RANSAC + least squares, then a second pass with the refined planes
    t1 = perf_counter()
    planes0 = {k: getattr(triple, k).plane.transformed(wcs0_T_world) for k in FACE_ORDER}
    fits, runs = _fit_faces(qc, planes0, s, rng, True, y_sign)
    fits, (width_run, height_run) = _fit_faces(qc, {k: f.plane for k, f in fits.items()}, s, rng, False,
                                               y_sign, runs)
    planes_wcs0 = {k: f.plane for k, f in fits.items()}
    wcs0_T_wcs = frame_from_planes(planes_wcs0["end"], planes_wcs0["side"], planes_wcs0["top"])
    world_T_wcs = world_T_wcs0 @ wcs0_T_wcs
    planes_world = {k: p.transformed(world_T_wcs0) for k, p in planes_wcs0.items()}
    angles = {
        "end_side_deg": angle_between_deg(planes_world["end"].normal, planes_world["side"].normal),
        "end_top_deg": angle_between_deg(planes_world["end"].normal, planes_world["top"].normal),
        "side_top_deg": angle_between_deg(planes_world["side"].normal, planes_world["top"].normal),
    }
    sigma = _bootstrap_frame(qc, fits, wcs0_T_wcs, s.bootstrap_samples, rng)
    timings["fit"] = perf_counter() - t1

    # 4. section from the end face's outline
    t2 = perf_counter()
    wcs_T_wcs0 = invert(wcs0_T_wcs)
    planes_wcs = {k: p.transformed(wcs_T_wcs0) for k, p in planes_wcs0.items()}
    wcs_T_world = wcs_T_wcs0 @ wcs0_T_world
    if organized:
        rows, cols = xyz.shape[:2]
        # the end face's outline: its inliers plus what lies just behind it (an eased or slightly rounded
        # end edge rolls away from the plane before the side faces begin)
        q_wcs = transform_points(wcs_T_wcs0, qc)
        d_end = planes_wcs["end"].distance(q_wcs)
        thr = 3.0 * max(fits["end"].sigma_mm, 0.02)
        ext = (d_end < thr) & (d_end > -thr - _ROLL_OFF_MM)
        ext &= (planes_wcs["top"].distance(q_wcs) < thr) & (planes_wcs["side"].distance(q_wcs) < thr)
        # near the end plane (twice the inlier band), before the bounds: used below to spot a flush neighbour
        on_end_plane = (np.abs(d_end) < 2.0 * thr) & (planes_wcs["top"].distance(q_wcs) < thr)
        on_end_plane &= planes_wcs["side"].distance(q_wcs) < thr
        ext &= (q_wcs[:, 1] * y_sign < width_run + s.edge_margin_mm) & (-q_wcs[:, 2] < height_run + s.edge_margin_mm)
        # a surface the end face stands on or against (table top, stop) is not part of its outline
        end_n = planes_world["end"].normal
        for g in segments:
            if g is triple.end or abs(g.plane.normal @ end_n) > 0.9:
                continue
            near = np.abs(g.plane.transformed(wcs_T_world).distance(q_wcs)) < 1.0
            near &= d_end > 0  # in front of the end plane: the end face's own pixels mostly stay
            if near.any() and g is not triple.top and g is not triple.side:
                ext &= ~near
                on_end_plane &= ~near
        mask = np.zeros(rows * cols, bool)
        mask[crop_idx[ext]] = True
        mask = mask.reshape(rows, cols)
        seeds = np.zeros(rows * cols, bool)
        seeds[crop_idx[fits["end"].inliers]] = True
        n, lab = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
        if n > 2:
            hits = np.bincount(lab.ravel()[seeds], minlength=n)
            hits[0] = 0
            mask = lab == int(np.argmax(hits))
        camera_T_wcs = invert(world_T_camera) @ world_T_wcs
        end_cam = planes_wcs["end"].transformed(camera_T_wcs)
        inside_cam, _ = boundary_samples_organized(mask, xyz, end_cam)
        samples = transform_points(invert(camera_T_wcs), inside_cam)
    else:
        samples = transform_points(invert(wcs0_T_wcs), qc[fits["end"].inliers])
    sec = fit_section(samples, planes_wcs, y_sign, s.section_corner_trim, organized)
    bottom_from = "end face outline"
    if organized:
        hidden = _hidden_edges(q_wcs[on_end_plane], sec, y_sign)
        if hidden == ["bottom"]:
            # the end face runs on into a flush surface below (the beam end aligned with the table edge): a
            # beam that rests on a support plane has its bottom edge on that plane — use it when the side face
            # reaches down to it
            support = _support_plane(segments, planes_world["top"], height_run, wcs_T_world,
                                     s.edge_margin_mm)
            if support is None:
                raise FitError("the end face's bottom edge is not visible: a surface flush with the end face "
                               "continues past it, and the beam does not rest on a visible support — move the beam "
                               "so its end overhangs")
            bottom = face_line_in_end_plane(support, planes_wcs["end"])
            side_line = face_line_in_end_plane(planes_wcs["side"], planes_wcs["end"])
            top_line = face_line_in_end_plane(planes_wcs["top"], planes_wcs["end"])
            sec = SectionFit(section_size(side_line, sec.far_line, top_line, bottom), sec.far_line, bottom,
                             sec.sigma_width_mm, 0.05, sec.far_rms_mm, float("nan"), sec.samples, sec.subpixel)
            bottom_from = "support plane the beam rests on (end face bottom edge flush with it)"
        elif hidden:
            raise FitError(f"the end face's {hidden[0]} edge is not visible: a surface flush with the end face "
                           "continues past it — move the beam so its end overhangs")
    timings["section"] = perf_counter() - t2

    face = np.full(len(qc), -1, np.int8)
    for k in FACE_ORDER:
        face[fits[k].inliers] = FACE_CODES[k]
    quality = {
        "planes": {k: {"rms_mm": f.rms_mm, "inliers": int(f.inliers.sum())} for k, f in fits.items()},
        "squareness": angles,
        "sigma": sigma | {"width_mm": sec.sigma_width_mm, "height_mm": sec.sigma_height_mm},
        "points": {"valid": int(n_valid), "cropped": int(len(qc))},
        "section_fit": {"far_edge_rms_mm": sec.far_rms_mm, "bottom_edge_rms_mm": sec.bottom_rms_mm,
                        "edge_samples": sec.samples, "subpixel_edges": sec.subpixel,
                        "y_range_mm": list(sec.section.y_range_mm), "z_range_mm": list(sec.section.z_range_mm)},
        "corner_candidates": triple.candidates,
        "long_face_runs_mm": {"top_across": width_run, "side_down": height_run},
        "height_from": bottom_from,
    }
    result = WcsResult(
        world_T_wcs, matrix_to_xyzabc(world_T_wcs), sec, planes_world, fits, quality,
        transform_points(world_T_wcs0, qc).astype(np.float32),
        None if cloud.rgb is None else cloud.rgb.reshape(-1, 3)[crop_idx], face, timings,
    )
    check_result(result, s)
    return result


def _hidden_edges(end_plane_pts: np.ndarray, sec: SectionFit, y_sign: float) -> list[str]:
    """Edges ("far side", "bottom") past which the end plane carries on (a table edge or stop flush with the
    end face): the edge found there would be where the search stopped, not the beam's."""
    W, H = sec.section.width_mm, sec.section.height_mm
    y, z = end_plane_pts[:, 1] * y_sign, end_plane_pts[:, 2]
    beyond_far = (y > W + 1.0) & (y < W + 10.0) & (z < -0.2 * H) & (z > -0.8 * H)
    beyond_bottom = (-z > H + 1.0) & (-z < H + 10.0) & (y > 0.2 * W) & (y < 0.8 * W)
    # a clean silhouette leaves (almost) nothing there
    return [name for name, mask, length in (("far side", beyond_far, H), ("bottom", beyond_bottom, W))
            if mask.sum() > 3.0 * length]


def _support_plane(segments, top_world: Plane, side_run_mm: float, wcs_T_world: np.ndarray,
                   arris_allowance_mm: float) -> Plane | None:
    """A plane parallel to the top face (within 1°), facing up, that the side face reaches down to."""
    best = None
    corner = invert(wcs_T_world)[:3, 3]
    for g in segments:
        cos = g.plane.normal @ top_world.normal
        if cos < np.cos(np.radians(1.0)) or g.size < 1000:
            continue
        depth = g.plane.distance(corner) / cos  # how far below the beam's corner, along the top normal, mm
        # the side face's run ends at the support (its last pixels may touch the support: up to ~1.5 mm past)
        if side_run_mm - 1.5 <= depth <= side_run_mm + arris_allowance_mm and (best is None or depth < best[0]):
            best = (depth, g.plane)
    if best is None:
        return None
    p = best[1].transformed(wcs_T_world)
    return Plane(-p.normal, -p.offset)  # outward from the section: downwards


def _bootstrap_frame(q: np.ndarray, fits: dict[str, PlaneFit], wcs0_T_wcs: np.ndarray, samples: int,
                     rng: np.random.Generator, cell_mm: float = 10.0) -> dict[str, float]:
    """1-sigma of origin (mm, along WCS x y z) and axes (deg) by a block (cell) Poisson bootstrap."""
    normals, offsets = {}, {}
    for k in FACE_ORDER:
        mom, centre = cell_moments(q[fits[k].inliers], cell_mm)
        w = rng.poisson(1.0, size=(samples, len(mom))).astype(float)
        w[w.sum(axis=1) == 0, 0] = 1.0
        n, d = bootstrap_planes(mom, centre, w)
        sign = np.sign(n @ fits[k].plane.normal)[:, None]
        normals[k], offsets[k] = n * sign, d * sign[:, 0]
    N = np.stack([normals[k] for k in FACE_ORDER], axis=1)  # (B, 3, 3)
    D = np.stack([offsets[k] for k in FACE_ORDER], axis=1)
    origins = np.linalg.solve(N, D[..., None])[..., 0]
    z = normals["top"]
    x = np.cross(z, normals["side"])
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    x *= np.where(np.einsum("ij,ij->i", x, normals["end"]) > 0, -1.0, 1.0)[:, None]
    y = np.cross(z, x)
    R0 = wcs0_T_wcs[:3, :3]
    d_origin = (origins - wcs0_T_wcs[:3, 3]) @ R0  # in WCS axes

    def ang(v, ref):
        return np.degrees(np.arccos(np.clip(v @ ref, -1, 1)))

    sx, sy, sz = (float(np.sqrt(np.mean(ang(v, R0[:, i]) ** 2))) for i, v in enumerate((x, y, z)))
    so = np.std(d_origin, axis=0)
    return {"origin_mm": float(np.sqrt(np.sum(so**2))), "origin_xyz_mm": [float(v) for v in so],
            "x_axis_deg": sx, "y_axis_deg": sy, "z_axis_deg": sz}


def check_result(r: WcsResult, s: SolverSettings) -> None:
    """FitError when the result failed a check: out of square, rough fit, uncertain, implausible section."""
    for name, ang in r.quality["squareness"].items():
        dev = abs(ang - 90.0)
        if dev > s.max_squareness_deviation_deg:
            pair = name.removesuffix("_deg").replace("_", "/")
            raise FitError(f"faces {pair} are {ang:.2f}° apart (90 ± {s.max_squareness_deviation_deg:g}° "
                           "allowed) — a wrong face was taken, or the piece is not a squared beam")
    for k, f in r.fits.items():
        if f.rms_mm > s.max_plane_rms_mm:
            raise FitError(f"{k} face: plane RMS {f.rms_mm:.2f} mm (limit {s.max_plane_rms_mm:g} mm) — "
                           "surface too rough or not planar")
    sig = r.quality["sigma"]
    if sig["origin_mm"] > s.max_origin_sigma_mm:
        raise FitError(f"origin uncertainty {sig['origin_mm']:.3f} mm (limit {s.max_origin_sigma_mm:g} mm, 1-sigma)"
                       " — too few or too noisy points on a face")
    worst = max(sig["x_axis_deg"], sig["z_axis_deg"])
    if worst > s.max_axis_sigma_deg:
        raise FitError(f"axis uncertainty {worst:.3f}° (limit {s.max_axis_sigma_deg:g}°, 1-sigma) — "
                       "faces too small in view")
    runs = r.quality["long_face_runs_mm"]
    for name, v, run, face in (("Width", r.width_mm, runs["top_across"], "top"),
                               ("Height", r.height_mm, runs["side_down"], "side")):
        if not (s.min_section_mm <= v <= s.max_section_mm):
            raise FitError(f"{name} {v:.1f} mm is outside {s.min_section_mm:g}-{s.max_section_mm:g} mm")
        # the flat part of a long face ends at most a rounded edge short of the section's far edge
        if not (run - 3.0 <= v <= run + s.edge_margin_mm - 1.5):
            raise FitError(f"{name} {v:.2f} mm from the end face disagrees with the {face} face, which spans "
                           f"{run:.2f} mm — the end face's outline is hidden or runs into a flush surface")
