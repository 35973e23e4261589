"""Which coarse segments are the end, camera-side and top faces of the beam.

A face is chosen because it is that face of this beam — the three planes meet in a convex corner, each
face's points lie inside the other two faces' half-spaces (they bound the material) and reach both of
its edges with them (they are adjacent) — not because it is the largest plane near some median.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from ..errors import FitError
from .geometry import intersect_three
from .segment import Segment
from .settings import SolverSettings

_OUTSIDE_TOL_MM = 3.0
_ROLE_RATIO = 1.15


@dataclass(frozen=True)
class FaceTriple:
    end: Segment
    side: Segment
    top: Segment
    corner: np.ndarray  # (3,) world mm, intersection of the three coarse planes
    candidates: int  # how many valid corners were found (1 = unambiguous scene)


def _extent(points: np.ndarray, direction: np.ndarray) -> float:
    s = points @ direction
    return float(np.percentile(s, 98) - np.percentile(s, 2)) if len(s) else 0.0


def _corner_check(end: Segment, side: Segment, top: Segment, s: SolverSettings) -> tuple[np.ndarray, int] | str:
    """(corner, support) when the three segments form a beam corner, else the reason why not."""
    try:
        corner = intersect_three(end.plane, side.plane, top.plane, min_sine=0.5)
    except FitError:
        return "no corner"
    reach = s.crop_length_mm + s.max_section_mm
    support = 0
    faces = {"end": end, "side": side, "top": top}
    for name, f in faces.items():
        others = [g for k, g in faces.items() if k != name]
        p = f.points[np.linalg.norm(f.points - corner, axis=1) < reach]
        d = np.stack([g.plane.distance(p) for g in others])
        # keep the part inside the corner: a coplanar neighbour (a table edge flush with the end) is cut off
        inside = (d < _OUTSIDE_TOL_MM).all(axis=0)
        if inside.sum() < s.min_segment_points:
            return f"{name} face lies outside the corner"
        gaps = np.percentile(-d[:, inside], 0.5, axis=1)
        if np.any(gaps > s.max_edge_gap_mm):
            return f"{name} face does not reach its edges"
        support += int(inside.sum())
    return corner, support


def identify_faces(segments: list[Segment], s: SolverSettings, points: np.ndarray | None = None,
                   viewpoint: np.ndarray | None = None) -> FaceTriple:
    """Pick end/side/top among coarse segments; FitError naming the missing face when none fits.

    When only two adjacent faces came out of the segmentation (a face seen at a grazing angle comes back
    fragmented), the third face is searched for directly along the direction the two imply
    (``_complete_corner``, needs the coarse ``points`` (N, 3) and the camera ``viewpoint``).
    """
    try:
        return _identify(segments, s)
    except FitError as first:
        if points is None or viewpoint is None:
            raise
        extra = _complete_corner(segments, points, viewpoint, s)
        if not extra:
            raise first from None
        try:
            return _identify(segments + extra, s)
        except FitError:
            raise first from None


def _complete_corner(segments: list[Segment], points: np.ndarray, viewpoint: np.ndarray,
                     s: SolverSettings) -> list[Segment]:
    """Third-face candidates for every adjacent (top, upright) pair: the densest sheet of points along
    the direction perpendicular to both, inside both faces' half-spaces."""
    from .planes import fit_plane_lsq, orient_towards

    up = np.asarray(s.up_hint_world, float)
    up /= np.linalg.norm(up)
    sin_ortho = np.sin(np.radians(s.detect_orthogonality_deg))
    tops = [g for g in segments if g.plane.normal @ up > np.cos(np.radians(s.max_top_tilt_deg))]
    pts = points[np.isfinite(points).all(axis=1)]
    out: list[Segment] = []
    for top in tops:
        for a in segments:
            if a is top or abs(a.plane.normal @ top.plane.normal) > sin_ortho:
                continue
            gap_a = np.percentile(-top.plane.distance(a.points), 0.5)
            gap_t = np.percentile(-a.plane.distance(top.points), 0.5)
            if max(gap_a, gap_t) > s.max_edge_gap_mm:
                continue  # not adjacent
            n3 = np.cross(top.plane.normal, a.plane.normal)
            n3 /= np.linalg.norm(n3)
            centre = a.points.mean(axis=0)
            if n3 @ (viewpoint - centre) < 0:
                n3 = -n3
            near = (top.plane.distance(pts) < _OUTSIDE_TOL_MM) & (a.plane.distance(pts) < _OUTSIDE_TOL_MM)
            near &= np.linalg.norm(pts - centre, axis=1) < s.crop_length_mm + s.max_section_mm
            near &= (top.plane.distance(pts) > -s.max_section_mm) & (a.plane.distance(pts) > -s.max_section_mm)
            cand = pts[near]
            if len(cand) < s.min_segment_points:
                continue
            o = cand @ n3
            hist, edges = np.histogram(o, bins=np.arange(o.min(), o.max() + 1.0, 1.0))
            if len(hist) == 0:
                continue
            k = int(np.argmax(hist))
            sheet = cand[np.abs(o - 0.5 * (edges[k] + edges[k + 1])) < 1.5]
            if len(sheet) < s.min_segment_points:
                continue
            plane = orient_towards(fit_plane_lsq(sheet), viewpoint)
            if abs(plane.normal @ n3) < np.cos(np.radians(s.detect_orthogonality_deg)):
                continue
            r = plane.distance(sheet)
            out.append(Segment(plane, sheet[np.abs(r) < 1.0], float(np.sqrt(np.mean(r**2)))))
    return out


def _identify(segments: list[Segment], s: SolverSettings) -> FaceTriple:
    up = np.asarray(s.up_hint_world, float)
    up /= np.linalg.norm(up)
    cos_top = np.cos(np.radians(s.max_top_tilt_deg))
    sin_ortho = np.sin(np.radians(s.detect_orthogonality_deg))
    tops = [g for g in segments if g.plane.normal @ up > cos_top]
    if not tops:
        raise FitError(
            f"top face missing: no plane of >= {s.min_segment_points} coarse points faces up within "
            f"{s.max_top_tilt_deg:g}° of {list(up)} — is the beam in view?"
        )
    hint = None if s.beam_axis_hint_world is None else np.asarray(s.beam_axis_hint_world, float)
    found: list[tuple[int, bool, FaceTriple]] = []
    reasons: list[str] = []
    for top in tops:
        upright = [g for g in segments if g is not top and abs(g.plane.normal @ top.plane.normal) < sin_ortho]
        for a, b in combinations(upright, 2):
            if abs(a.plane.normal @ b.plane.normal) > sin_ortho:
                continue
            roles, ambiguous = _roles(a, b, top, segments, hint)
            for end, side in roles:
                res = _corner_check(end, side, top, s)
                if isinstance(res, str):
                    reasons.append(res)
                    continue
                corner, support = res
                found.append((support, ambiguous, FaceTriple(end, side, top, corner, 0)))
    if not found:
        if not any(abs(g.plane.normal @ t.plane.normal) < sin_ortho for t in tops for g in segments
                   if g is not t):
            raise FitError("end and side faces missing: no upright plane next to the top face — "
                           "check that the camera sees the end of the beam")
        why = max(set(reasons), key=reasons.count) if reasons else "only two faces in view"
        raise FitError(f"no beam corner found: {why} — a face is missing or hidden (check the view and clamps)")
    found.sort(key=lambda item: -item[0])
    support, ambiguous, best = found[0]
    if ambiguous:
        raise FitError(
            "cannot tell the end face from the side face (the visible length of the beam is about its "
            "width) — set beam_axis_hint_world or show more of the beam"
        )
    return FaceTriple(best.end, best.side, best.top, best.corner, len(found))


def _inside(seg: Segment, others: list[Segment]) -> np.ndarray:
    """The segment's points inside the half-spaces of the other faces (tolerance _OUTSIDE_TOL_MM)."""
    d = np.stack([g.plane.distance(seg.points) for g in others])
    return seg.points[(d < _OUTSIDE_TOL_MM).all(axis=0)]


def _roles(a: Segment, b: Segment, top: Segment, segments: list[Segment],
           hint: np.ndarray | None) -> tuple[list[tuple[Segment, Segment]], bool]:
    """[(end, side)] role assignments worth checking for two upright faces, and whether it is a guess."""
    if hint is not None:
        h = hint / np.linalg.norm(hint)
        end, side = (a, b) if -a.plane.normal @ h > -b.plane.normal @ h else (b, a)
        return [(end, side)], False
    # The side face runs along the beam: the top face (with its coplanar pieces beyond clamps) and the
    # side face itself are long along the top/side edge, while the top face and the end face are only a
    # section wide along the top/end edge. Points are trimmed to the corner first, so that a coplanar
    # neighbour (a table edge flush with the end face) does not make the end face look long.
    coplanar = [g for g in segments
                if g.plane.normal @ top.plane.normal > 0.999 and abs(g.plane.offset - top.plane.offset) < 2.0]
    top_pts = np.vstack([_inside(g, [a, b]) for g in coplanar])
    e_a = np.cross(top.plane.normal, a.plane.normal)
    e_b = np.cross(top.plane.normal, b.plane.normal)
    len_a = max(_extent(top_pts, e_a), _extent(_inside(a, [b, top]), e_a))
    len_b = max(_extent(top_pts, e_b), _extent(_inside(b, [a, top]), e_b))
    if len_a > _ROLE_RATIO * len_b:
        return [(b, a)], False
    if len_b > _ROLE_RATIO * len_a:
        return [(a, b)], False
    return [(a, b), (b, a)], True
