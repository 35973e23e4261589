"""Planes, the WCS construction from three planes, and the section definition (mm).

WCS datum convention (the one place it is written in code):
  origin = intersection of the end-face, top-face and camera-side-face planes (not a measured vertex);
  z = outward normal of the top face;
  x = along the top/side edge, pointing into the material (away from the end face);
  y = z × x.
Width is the section's extent along y and Height its extent along z, both measured in the end plane
through the centre of the section quadrilateral (see ``section_size``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FitError
from ..transforms import make_transform


@dataclass(frozen=True)
class Plane:
    """Plane ``normal · p = offset``; normal is a unit (3,) vector, offset in mm."""

    normal: np.ndarray
    offset: float

    @staticmethod
    def from_point_normal(point: np.ndarray, normal: np.ndarray) -> Plane:
        n = np.asarray(normal, dtype=float)
        n = n / np.linalg.norm(n)
        return Plane(n, float(n @ np.asarray(point, dtype=float)))

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance (mm) of (..., 3) points; positive on the side the normal points to."""
        return points @ self.normal - self.offset

    def flipped(self) -> Plane:
        return Plane(-self.normal, -self.offset)

    def transformed(self, a_T_b: np.ndarray) -> Plane:
        """This plane (given in frame b) expressed in frame a."""
        n = a_T_b[:3, :3] @ self.normal
        return Plane(n, float(self.offset + n @ a_T_b[:3, 3]))


def intersect_three(p1: Plane, p2: Plane, p3: Plane, min_sine: float = 0.05) -> np.ndarray:
    """The (3,) point common to three planes; FitError if they are nearly parallel."""
    N = np.vstack([p1.normal, p2.normal, p3.normal])
    det = float(np.linalg.det(N))
    if abs(det) < min_sine:
        raise FitError(f"the three face planes do not meet in a corner (normal determinant {det:.3f})")
    return np.linalg.solve(N, np.array([p1.offset, p2.offset, p3.offset]))


def frame_from_planes(end: Plane, side: Plane, top: Plane) -> np.ndarray:
    """``ref_T_wcs`` (4x4) from three outward-oriented face planes given in a reference frame."""
    origin = intersect_three(end, side, top)
    z = top.normal / np.linalg.norm(top.normal)
    x = np.cross(z, side.normal)
    nx = np.linalg.norm(x)
    if nx < 0.05:
        raise FitError("top and side faces are nearly parallel: no edge to align the x axis with")
    x /= nx
    if x @ end.normal > 0:  # the end face's outward normal points out of the material, x into it
        x = -x
    y = np.cross(z, x)
    return make_transform(np.column_stack([x, y, z]), origin)


def angle_between_deg(n1: np.ndarray, n2: np.ndarray) -> float:
    """Angle between two unit normals, degrees (90 for square faces)."""
    return float(np.degrees(np.arccos(np.clip(n1 @ n2, -1.0, 1.0))))


# --- section ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Line2:
    """Line ``a*y + b*z = c`` in the WCS (y, z) plane, (a, b) unit, pointing out of the section."""

    a: float
    b: float
    c: float


def face_line_in_end_plane(face_wcs: Plane, end_wcs: Plane) -> Line2:
    """The edge where a long face meets the end plane, projected onto the WCS y-z plane.

    Both planes are given in WCS coordinates; x is eliminated through the end plane.
    """
    e, f = end_wcs.normal, face_wcs.normal
    if abs(e[0]) < 0.5:
        raise FitError("end face is not across the beam axis (its normal is > 60° from x)")
    a = f[1] - f[0] * e[1] / e[0]
    b = f[2] - f[0] * e[2] / e[0]
    c = face_wcs.offset - f[0] * end_wcs.offset / e[0]
    s = np.hypot(a, b)
    return Line2(a / s, b / s, c / s)


def _meet(l1: Line2, l2: Line2) -> np.ndarray:
    A = np.array([[l1.a, l1.b], [l2.a, l2.b]])
    return np.linalg.solve(A, np.array([l1.c, l2.c]))


@dataclass(frozen=True)
class Section:
    """Measured or true cross-section in WCS (y, z) coordinates, mm.

    corners_yz : (4, 2) — top/side, side/bottom, bottom/far, far/top corners (sharp, from the lines).
    """

    width_mm: float
    height_mm: float
    corners_yz: np.ndarray
    centre_yz: np.ndarray

    @property
    def y_range_mm(self) -> tuple[float, float]:
        ys = self.corners_yz[:, 0]
        return float(ys.min()), float(ys.max())

    @property
    def z_range_mm(self) -> tuple[float, float]:
        zs = self.corners_yz[:, 1]
        return float(zs.min()), float(zs.max())


def section_size(side: Line2, far: Line2, top: Line2, bottom: Line2) -> Section:
    """Width (along y) and Height (along z) through the centre of the quadrilateral of four edge lines."""
    corners = np.array([_meet(top, side), _meet(side, bottom), _meet(bottom, far), _meet(far, top)])
    centre = corners.mean(axis=0)

    def y_at(line: Line2, z: float) -> float:
        if abs(line.a) < 0.5:
            raise FitError("a side edge of the section is not upright in the WCS")
        return (line.c - line.b * z) / line.a

    def z_at(line: Line2, y: float) -> float:
        if abs(line.b) < 0.5:
            raise FitError("a top/bottom edge of the section is not level in the WCS")
        return (line.c - line.a * y) / line.b

    width = abs(y_at(far, centre[1]) - y_at(side, centre[1]))
    height = abs(z_at(top, centre[0]) - z_at(bottom, centre[0]))
    return Section(float(width), float(height), corners, centre)
