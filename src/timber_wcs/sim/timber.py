"""A sawn timber beam: imperfect section, rounded/chipped edges, out-of-square faces and end cut, texture.

Body frame (mm): x along the beam from the end face into the material, y across (side 0 at y ≈ 0,
side 1 at y ≈ W), z up (top face at z ≈ 0, bottom at z ≈ -H). Faces are exact planes; the mesh rounds
their edges; chips and surface texture are applied to the ray hits (``scene``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..transforms import axis_angle_matrix
from ..wcs.geometry import Plane

FACES = ("top", "side1", "bottom", "side0")  # order around the section (corners between neighbours)


@dataclass(frozen=True)
class Chip:
    """Ellipsoidal bite out of the material, body frame: centre (3,) mm, semi-axes (3,) mm along x y z."""

    centre: np.ndarray
    semi_axes: np.ndarray


@dataclass(frozen=True)
class BeamSpec:
    """Ground-truth beam geometry, body frame, mm and degrees."""

    planes: dict[str, Plane]  # top, side0, side1, bottom, end — outward normals
    arris_radius_mm: dict[str, float]  # corner radius between FACES[i] and FACES[i+1], key "top/side1"
    end_edge_radius_mm: float
    length_mm: float
    chips: tuple[Chip, ...] = ()
    surface: str = "planed"  # "planed" or "rough-sawn"
    texture: dict[str, np.ndarray] = field(default_factory=dict)  # per face: (k, 4) [amp_mm, ku, kv, phase]
    nominal_mm: tuple[float, float] = (90.0, 90.0)


def _tilted(normal: np.ndarray, axis: np.ndarray, deg: float) -> np.ndarray:
    return axis_angle_matrix(axis, deg) @ normal


def random_beam(
    rng: np.random.Generator,
    nominal_mm: tuple[float, float] = (90.0, 90.0),
    *,
    size_tolerance_mm: float = 2.0,
    max_out_of_square_deg: float = 0.5,
    max_end_cut_deg: float = 1.0,
    max_arris_mm: float = 3.0,
    chips: bool = True,
    surface: str | None = None,
    length_mm: float = 1000.0,
) -> BeamSpec:
    """A random real-looking beam: a nominal 90x90 is really 88-92 x 88-92, edges rounded up to 3 mm, ..."""
    W = nominal_mm[0] + rng.uniform(-size_tolerance_mm, size_tolerance_mm)
    H = nominal_mm[1] + rng.uniform(-size_tolerance_mm, size_tolerance_mm)
    ex, ey, ez = np.eye(3)

    def oos() -> float:
        return rng.uniform(-max_out_of_square_deg, max_out_of_square_deg)

    def taper() -> float:
        return rng.uniform(-0.03, 0.03)

    n_top = _tilted(_tilted(ez, ex, oos()), ey, taper())
    n_s0 = _tilted(_tilted(-ey, ex, oos()), ez, taper())
    n_s1 = _tilted(_tilted(ey, ex, oos()), ez, taper())
    n_bot = _tilted(_tilted(-ez, ex, oos()), ey, taper())
    n_end = _tilted(_tilted(-ex, ey, rng.uniform(-max_end_cut_deg, max_end_cut_deg)), ez,
                    rng.uniform(-max_end_cut_deg, max_end_cut_deg))
    planes = {
        "top": Plane.from_point_normal([0, 0, 0], n_top),
        "side0": Plane.from_point_normal([0, 0, 0], n_s0),
        "side1": Plane.from_point_normal([0, W, -H / 2], n_s1),
        "bottom": Plane.from_point_normal([0, W / 2, -H], n_bot),
        "end": Plane.from_point_normal([0, 0, 0], n_end),
    }
    radii = {f"{FACES[i]}/{FACES[(i + 1) % 4]}": float(rng.uniform(0.3, max_arris_mm)) for i in range(4)}
    end_r = float(rng.uniform(0.0, 0.4))  # a saw cut leaves nearly sharp end edges
    chip_list: list[Chip] = []
    if chips:
        for _ in range(rng.integers(0, 3)):
            # chips sit on an end edge or a long edge near the end
            kind = rng.integers(0, 4)
            size = rng.uniform(0.5, 3.0)  # depth of the bite, mm
            if kind == 0:  # end/top edge
                c = [0.0, rng.uniform(10, W - 10), 0.0]
            elif kind == 1:  # end/side1 edge
                c = [0.0, W, -rng.uniform(10, H - 10)]
            elif kind == 2:  # end/bottom edge
                c = [0.0, rng.uniform(10, W - 10), -H]
            else:  # far arris near the end
                c = [rng.uniform(20, 150), W, 0.0]
            length = min(size * rng.uniform(1.5, 3.0), 5.0)  # half its length along the edge, mm
            semi = np.array([size, length, size]) if kind in (0, 2) else (
                np.array([size, size, length]) if kind == 1 else np.array([length, size, size]))
            chip_list.append(Chip(np.array(c, float), semi))
    surface = surface or ("planed" if rng.random() < 0.5 else "rough-sawn")
    texture: dict[str, np.ndarray] = {}
    for face in ("top", "side0", "side1", "bottom", "end"):
        waves = []
        # gentle waviness: 0.005-0.03 mm, 20-80 mm wavelength
        for _ in range(3):
            waves.append([rng.uniform(0.005, 0.03), *rng.normal(size=2) * 2 * np.pi / rng.uniform(20, 80),
                          rng.uniform(0, 2 * np.pi)])
        if surface == "rough-sawn" or face == "end":
            # saw marks: ridges 3-8 mm apart, 0.05-0.25 mm amplitude (end cut: finer)
            amp = rng.uniform(0.05, 0.25) if face != "end" else rng.uniform(0.02, 0.08)
            k = 2 * np.pi / rng.uniform(3, 8)
            ang = rng.uniform(-0.3, 0.3)
            waves.append([amp, k * np.cos(ang), k * np.sin(ang), rng.uniform(0, 2 * np.pi)])
        texture[face] = np.array(waves)
    return BeamSpec(planes, radii, end_r, length_mm, tuple(chip_list), surface, texture, tuple(nominal_mm))


# --- mesh ---------------------------------------------------------------------------------------------


def _section_polygon(spec: BeamSpec, x: float, inset: float, n_arc: int) -> np.ndarray:
    """(4*n_arc, 2) [y, z] outline at station x, shrunk by ``inset`` mm, corners filleted."""
    lines = []
    for f in FACES:
        pl = spec.planes[f]
        n2 = pl.normal[1:]
        s = np.linalg.norm(n2)
        lines.append((n2 / s, (pl.offset - pl.normal[0] * x) / s - inset))
    pts = []
    for i in range(4):
        (n1, d1), (n2, d2) = lines[i], lines[(i + 1) % 4]
        r = max(spec.arris_radius_mm[f"{FACES[i]}/{FACES[(i + 1) % 4]}"] - inset, 0.0)
        centre = np.linalg.solve(np.vstack([n1, n2]), [d1 - r, d2 - r])
        a1, a2 = np.arctan2(n1[1], n1[0]), np.arctan2(n2[1], n2[0])
        da = (a2 - a1 + np.pi) % (2 * np.pi) - np.pi
        t = a1 + da * np.linspace(0, 1, n_arc)
        pts.append(centre + r * np.column_stack([np.cos(t), np.sin(t)]))
    return np.vstack(pts)


def beam_mesh(spec: BeamSpec, n_arc: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh (vertices (V, 3) mm body frame, triangles (T, 3) int) of the beam with rounded edges."""
    end = spec.planes["end"]
    rings = []
    r_e = spec.end_edge_radius_mm
    thetas = np.linspace(0, np.pi / 2, 7) if r_e > 0 else np.array([np.pi / 2])
    for th in thetas:
        inset, t = r_e * (1 - np.sin(th)), r_e * (1 - np.cos(th))
        yz = _section_polygon(spec, 0.0, inset, n_arc)
        x = (end.offset - yz @ end.normal[1:]) / end.normal[0] + t
        rings.append(np.column_stack([x, yz]))
    x_last = rings[-1][:, 0]
    for xs in (2, 5, 10, 20, 40, 80, 150, 250, 400, 600, 800, spec.length_mm):
        if xs <= x_last.max() + 0.5 or xs > spec.length_mm:
            continue
        yz = _section_polygon(spec, float(xs), 0.0, n_arc)
        rings.append(np.column_stack([np.full(len(yz), float(xs)), yz]))
    m = len(rings[0])
    verts = np.vstack(rings)
    tris = []
    idx = np.arange(m)
    for k in range(len(rings) - 1):
        a, b = k * m + idx, k * m + (idx + 1) % m
        c, d = a + m, b + m
        tris.append(np.column_stack([a, c, b]))
        tris.append(np.column_stack([b, c, d]))
    # caps: fan from the centroid (both cap outlines are convex)
    first_c = len(verts)
    last_c = first_c + 1
    verts = np.vstack([verts, rings[0].mean(axis=0), rings[-1].mean(axis=0)])
    tris.append(np.column_stack([np.full(m, first_c), idx, (idx + 1) % m]))
    base = (len(rings) - 1) * m
    tris.append(np.column_stack([np.full(m, last_c), base + (idx + 1) % m, base + idx]))
    return verts, np.vstack(tris).astype(np.int32)


def surface_offset(spec: BeamSpec, face: str, points_body: np.ndarray) -> np.ndarray:
    """Texture height (mm, outward positive) of a face at (N, 3) body-frame points."""
    waves = spec.texture.get(face)
    if waves is None or len(waves) == 0:
        return np.zeros(len(points_body))
    # in-plane coordinates: x along the beam for long faces, (y, z) for the end face
    if face == "end":
        u, v = points_body[:, 1], points_body[:, 2]
    elif face in ("top", "bottom"):
        u, v = points_body[:, 0], points_body[:, 1]
    else:
        u, v = points_body[:, 0], points_body[:, 2]
    h = np.zeros(len(points_body))
    for amp, ku, kv, ph in waves:
        h += amp * np.sin(ku * u + kv * v + ph)
    return h
