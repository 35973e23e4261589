"""A clamped beam end in a cell, rendered as a Zivid 2 M70 organized scan by ray casting (Open3D).

Sensor effects: depth noise growing with distance and incidence, projector shadows (111.2 mm baseline),
flying pixels at depth edges, random dropouts and low-SNR holes. Ground truth comes from the exact face
planes through the same construction the solver uses (``wcs.geometry``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..io.clouds import Cloud
from ..kuka import abc_to_rotation
from ..transforms import axis_angle_matrix, invert, look_at, make_transform, transform_points
from ..wcs.geometry import Plane, Section, face_line_in_end_plane, frame_from_planes, section_size
from .timber import BeamSpec, beam_mesh, random_beam, surface_offset


@dataclass(frozen=True)
class CameraModel:
    """Pinhole camera, pixels. Defaults: Zivid 2 M70 (1944x1200, f ≈ 1785 px, ≈ 0.39 mm/px at 700 mm)."""

    width: int = 1944
    height: int = 1200
    fx: float = 1785.0
    fy: float = 1785.0
    cx: float = 971.5
    cy: float = 599.5
    projector_offset_mm: float = 111.2  # along camera +x

    def decimated(self, step: int) -> CameraModel:
        """Same field of view with ``step`` x fewer pixels per axis (fast tests)."""
        return CameraModel(self.width // step, self.height // step, self.fx / step, self.fy / step,
                           (self.cx + 0.5) / step - 0.5, (self.cy + 0.5) / step - 0.5, self.projector_offset_mm)

    def ray_directions(self) -> np.ndarray:
        """(height, width, 3) unit ray directions in the camera frame (x right, y down, z forward)."""
        u = (np.arange(self.width) - self.cx) / self.fx
        v = (np.arange(self.height) - self.cy) / self.fy
        d = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((1, 1))), axis=-1)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)


@dataclass(frozen=True)
class SensorModel:
    """Noise and artefacts; lengths in mm."""

    noise_mm_at_700: float = 0.08  # 1-sigma along the ray at 700 mm, grows with distance squared
    flying_pixel_prob: float = 0.3  # share of depth-edge pixels that come back as mixed depths
    edge_nan_prob: float = 0.3  # share of depth-edge pixels that come back empty
    dropout_prob: float = 0.005  # random empty pixels
    holes: int = 3  # low-SNR blobs (dark knots, pencil marks)
    max_incidence_deg: float = 85.0


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in the body frame, mm; ``top_plane`` (if set) replaces its top face's height."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    kind: str = "clamp"
    top_plane: Plane | None = None  # e.g. a table the beam rests on: coplanar with the beam's bottom face


@dataclass(frozen=True)
class Truth:
    """What the solver should find. ``world_T_wcs`` mm; width/height mm (see ``wcs.geometry``)."""

    world_T_wcs: np.ndarray
    section: Section
    side_seen: str


@dataclass(frozen=True)
class SceneSpec:
    beam: BeamSpec
    world_T_body: np.ndarray
    body_T_camera: np.ndarray
    camera: CameraModel = field(default_factory=CameraModel)
    sensor: SensorModel = field(default_factory=SensorModel)
    side_seen: str = "side0"
    boxes: tuple[Box, ...] = ()
    floor_z_world_mm: float | None = None

    @property
    def world_T_camera(self) -> np.ndarray:
        return self.world_T_body @ self.body_T_camera


@dataclass(frozen=True)
class SimulatedScan:
    cloud: Cloud  # camera frame, organized
    world_T_camera: np.ndarray
    truth: Truth
    spec: SceneSpec
    face_labels: np.ndarray  # (rows, cols) int8: -1 none, 0 end, 1 top, 2 side seen, 3 other beam, 4 clutter


def true_wcs(beam: BeamSpec, world_T_body: np.ndarray, side_seen: str) -> Truth:
    """Ground-truth WCS and section from the beam's exact planes."""
    end, top, side = (beam.planes[k] for k in ("end", "top", side_seen))
    world_T_wcs = world_T_body @ frame_from_planes(end, side, top)
    wcs_T_body = invert(frame_from_planes(end, side, top))
    far_name = "side1" if side_seen == "side0" else "side0"
    pw = {k: beam.planes[k].transformed(wcs_T_body) for k in ("end", "top", "bottom", side_seen, far_name)}
    lines = {k: face_line_in_end_plane(pw[k], pw["end"]) for k in ("top", "bottom", side_seen, far_name)}
    section = section_size(lines[side_seen], lines[far_name], lines["top"], lines["bottom"])
    return Truth(world_T_wcs, section, side_seen)


def random_scene(
    rng: np.random.Generator,
    nominal_mm: tuple[float, float] = (90.0, 90.0),
    *,
    camera: CameraModel | None = None,
    clutter: bool = True,
    side_seen: str | None = None,
    beam: BeamSpec | None = None,
    distance_mm: tuple[float, float] = (600.0, 800.0),
    max_yaw_deg: float = 10.0,
    max_tilt_deg: float = 3.0,
) -> SceneSpec:
    """A random cell: beam pose (yaw <= 10°, pitch/roll <= 3°), viewpoint, table, clamps, sensor noise."""
    beam = beam or random_beam(rng, nominal_mm)
    W = beam.planes["side1"].offset  # ≈ width (side1 passes through y = W)
    H = beam.planes["bottom"].offset
    side_seen = side_seen or ("side0" if rng.random() < 0.75 else "side1")
    s = -1.0 if side_seen == "side0" else 1.0
    world_T_body = make_transform(
        abc_to_rotation(rng.uniform(-max_yaw_deg, max_yaw_deg), rng.uniform(-max_tilt_deg, max_tilt_deg),
                        rng.uniform(-max_tilt_deg, max_tilt_deg)),
        [2000 + rng.uniform(-300, 300), rng.uniform(-300, 300), 800 + rng.uniform(-100, 100)],
    )
    az, el = np.radians(rng.uniform(25, 50)), np.radians(rng.uniform(25, 50))
    view = np.array([-np.cos(el) * np.cos(az), s * np.cos(el) * np.sin(az), np.sin(el)])
    target = np.array([rng.uniform(0, 40), W * rng.uniform(0.3, 0.7), -H * rng.uniform(0.3, 0.7)])
    eye = target + rng.uniform(*distance_mm) * view
    body_T_camera = look_at(eye, target, up=(0, 0, 1))
    roll = axis_angle_matrix([0, 0, 1], rng.uniform(-20, 20))
    body_T_camera[:3, :3] = body_T_camera[:3, :3] @ roll
    boxes: list[Box] = []
    floor = None
    if clutter:
        x0 = rng.uniform(-60, 40)  # table edge: before the end (beam on the table) or behind it (overhang)
        gap = rng.uniform(0.0, 0.1)  # the beam rests on the table (contact at its high points)
        bottom = beam.planes["bottom"]  # the beam lies on its bottom face: the table top is that plane
        table_top = Plane(-bottom.normal, -bottom.offset - gap)
        boxes.append(Box((x0, -500, -H - gap - 40), (1500, W + 500, -H - gap), "table", table_top))
        y_far = W + 25 if side_seen == "side0" else -25.0
        if rng.random() < 0.7:  # clamp across the top, inside the 200 mm crop
            cx = rng.uniform(60, 170)
            boxes.append(Box((cx, -25, 0.0), (cx + 35, W + 25, rng.uniform(15, 30))))
            bar_lo, bar_hi = (y_far, y_far + 20) if side_seen == "side0" else (y_far - 20, y_far)
            boxes.append(Box((cx + 10, bar_lo, -H - 60), (cx + 25, bar_hi, 20)))
        if rng.random() < 0.4:  # jaw pressing on the camera-facing side
            cx = rng.uniform(60, 170)
            y0, y1 = (-30.0, 0.0) if side_seen == "side0" else (W, W + 30)
            boxes.append(Box((cx, y0, -H + 15), (cx + 40, y1, -15)))
        floor = float((world_T_body @ [0, 0, -H - 800, 1])[2])
    camera = camera or CameraModel()
    sensor = SensorModel(
        noise_mm_at_700=rng.uniform(0.04, 0.12),
        flying_pixel_prob=rng.uniform(0.1, 0.5),
        edge_nan_prob=rng.uniform(0.1, 0.4),
        dropout_prob=rng.uniform(0.001, 0.02),
        holes=int(rng.integers(0, 6)),
    )
    return SceneSpec(beam, world_T_body, body_T_camera, camera, sensor, side_seen, tuple(boxes), floor)


def _box_mesh(box: Box) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.array(box.lo), np.array(box.hi)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    if box.top_plane is not None:  # move the top corners onto the plane
        n, d = box.top_plane.normal, box.top_plane.offset
        for c in corners[1::2]:
            c[2] = (d - n[0] * c[0] - n[1] * c[1]) / n[2]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return corners, np.array(tris, dtype=np.int32)


def render_scan(spec: SceneSpec, rng: np.random.Generator) -> SimulatedScan:
    """Ray-cast the scene into an organized camera-frame cloud with sensor artefacts, plus ground truth."""
    import open3d as o3d  # only the simulator needs Open3D

    beam = spec.beam
    scene = o3d.t.geometry.RaycastingScene()
    v, t = beam_mesh(beam)
    beam_id = scene.add_triangles(o3d.core.Tensor(v.astype(np.float32)), o3d.core.Tensor(t.astype(np.uint32)))
    kinds = {beam_id: "beam"}
    for box in spec.boxes:
        bv, bt = _box_mesh(box)
        gid = scene.add_triangles(o3d.core.Tensor(bv.astype(np.float32)), o3d.core.Tensor(bt.astype(np.uint32)))
        kinds[gid] = box.kind
    if spec.floor_z_world_mm is not None:
        body_T_world = invert(spec.world_T_body)
        c = transform_points(body_T_world, np.array([[-3000, -3000, spec.floor_z_world_mm],
                                                     [5000, -3000, spec.floor_z_world_mm],
                                                     [5000, 3000, spec.floor_z_world_mm],
                                                     [-3000, 3000, spec.floor_z_world_mm]]))
        gid = scene.add_triangles(o3d.core.Tensor(c.astype(np.float32)),
                                  o3d.core.Tensor(np.array([[0, 1, 2], [0, 2, 3]], np.uint32)))
        kinds[gid] = "floor"

    cam = spec.camera
    d_cam = cam.ray_directions()  # (h, w, 3)
    R = spec.body_T_camera[:3, :3]
    origin = spec.body_T_camera[:3, 3]
    d_body = d_cam @ R.T
    rays = np.concatenate([np.broadcast_to(origin, d_body.shape), d_body], axis=-1).astype(np.float32)
    ans = scene.cast_rays(o3d.core.Tensor(rays))
    t_hit = ans["t_hit"].numpy().astype(np.float64)
    gids = ans["geometry_ids"].numpy().astype(np.int64)
    normals = ans["primitive_normals"].numpy().astype(np.float64)
    hit = np.isfinite(t_hit)
    is_beam = hit & (gids == beam_id)

    # chips: a ray entering a bite travels on to where the bite ends inside the material
    pts = origin + t_hit[..., None] * d_body
    for chip in beam.chips:
        q = (pts - chip.centre) / chip.semi_axes
        inside = is_beam & (np.einsum("...i,...i", q, q) < 1.0)
        if not inside.any():
            continue
        o_s = (origin - chip.centre) / chip.semi_axes
        d_s = d_body[inside] / chip.semi_axes
        a = np.einsum("ij,ij->i", d_s, d_s)
        b = 2 * d_s @ o_s
        c = o_s @ o_s - 1.0
        t_exit = (-b + np.sqrt(np.maximum(b * b - 4 * a * c, 0))) / (2 * a)
        p_exit = origin + t_exit[:, None] * d_body[inside]
        occ = scene.compute_occupancy(o3d.core.Tensor(p_exit.astype(np.float32))).numpy() > 0
        ti = t_hit[inside]
        ni = normals[inside]
        ti[occ] = t_exit[occ]
        g = (p_exit[occ] - chip.centre) / chip.semi_axes**2
        ni[occ] = -g / np.linalg.norm(g, axis=1, keepdims=True)
        if (~occ).any():  # the ray leaves the bite in the open: recast behind it
            rr = np.concatenate([p_exit[~occ] + 1e-3 * d_body[inside][~occ], d_body[inside][~occ]], axis=1)
            a2 = scene.cast_rays(o3d.core.Tensor(rr.astype(np.float32)))
            ti[~occ] = t_exit[~occ] + a2["t_hit"].numpy()
            ni[~occ] = a2["primitive_normals"].numpy()
            g2 = gids[inside]
            g2[~occ] = a2["geometry_ids"].numpy().astype(np.int64)
            gids[inside] = g2
        t_hit[inside] = ti
        normals[inside] = ni
    hit = np.isfinite(t_hit)
    is_beam = hit & (gids == beam_id)
    pts = origin + np.where(hit, t_hit, 0.0)[..., None] * d_body

    # which face each beam hit belongs to (nearest plane), and the texture height there
    labels = np.full(t_hit.shape, -1, np.int8)
    labels[hit] = 4
    face_names = ["end", "top", spec.side_seen, "side1" if spec.side_seen == "side0" else "side0", "bottom"]
    bp = pts[is_beam]
    dist = np.stack([np.abs(beam.planes[f].distance(bp)) for f in face_names], axis=1)
    nearest = np.argmin(dist, axis=1)
    lab = np.minimum(nearest, 3).astype(np.int8)
    lab[dist[np.arange(len(bp)), nearest] > 0.05] = 3  # rounded edges and chips are not clean face points
    labels[is_beam] = lab
    dn = np.einsum("...i,...i", d_body, normals)
    h = np.zeros(len(bp))
    for i, f in enumerate(face_names):
        m = nearest == i
        h[m] = surface_offset(beam, f, bp[m])
    t_beam = t_hit[is_beam] + h / np.minimum(dn[is_beam], -0.1)
    t_hit[is_beam] = t_beam

    # projector: a point the projector cannot light (shadow, back-facing) has no depth
    proj = origin + spec.camera.projector_offset_mm * R[:, 0]
    pts = origin + np.where(hit, t_hit, 0.0)[..., None] * d_body
    to_pt = pts[hit] - proj
    dist_p = np.linalg.norm(to_pt, axis=1)
    dir_p = to_pt / dist_p[:, None]
    ans_p = scene.cast_rays(o3d.core.Tensor(np.concatenate([np.broadcast_to(proj, dir_p.shape), dir_p], 1)
                                            .astype(np.float32)))
    lit = (ans_p["t_hit"].numpy() > dist_p - 0.5) & (np.einsum("ij,ij->i", dir_p, normals[hit]) < -0.02)
    cos_inc = -dn
    ok = np.zeros(t_hit.shape, bool)
    ok[hit] = lit
    ok &= cos_inc > np.cos(np.radians(spec.sensor.max_incidence_deg))

    # depth noise along the ray: grows with distance squared and at grazing incidence
    sens = spec.sensor
    sigma = sens.noise_mm_at_700 * (t_hit / 700.0) ** 2 / np.sqrt(np.clip(cos_inc, 0.2, 1.0))
    t_noisy = t_hit + rng.normal(size=t_hit.shape) * np.where(np.isfinite(sigma), sigma, 0.0)

    # flying pixels / empty pixels at depth edges
    depth = np.where(ok, t_noisy, np.nan)
    edge = np.zeros(depth.shape, bool)
    nb_depth = np.full(depth.shape, np.nan)
    for axis, shift in ((0, 1), (0, -1), (1, 1), (1, -1)):
        nb = np.roll(depth, shift, axis=axis)
        behind = np.roll(depth, -shift, axis=axis)  # the pixel on the other side
        # a depth edge is a jump beyond the local slope (a face seen at a grazing angle is not an edge)
        with np.errstate(invalid="ignore"):
            jump = np.abs(nb - depth) > 3.0 + 2.0 * np.nan_to_num(np.abs(depth - behind), nan=0.0)
        jump |= np.isnan(nb) & ~np.isnan(depth)
        fresh = jump & ~edge
        nb_depth[fresh] = nb[fresh]
        edge |= jump
    edge &= ~np.isnan(depth)
    r = rng.random(depth.shape)
    fly = edge & (r < sens.flying_pixel_prob) & np.isfinite(nb_depth)
    lam = rng.uniform(0.15, 0.85, size=depth.shape)
    depth = np.where(fly, depth + lam * (nb_depth - depth), depth)
    depth[edge & ~fly & (r < sens.flying_pixel_prob + sens.edge_nan_prob)] = np.nan
    depth[rng.random(depth.shape) < sens.dropout_prob] = np.nan
    hh, ww = depth.shape
    yy, xx = np.mgrid[0:hh, 0:ww]
    for _ in range(sens.holes):
        cy_, cx_ = rng.uniform(0, hh), rng.uniform(0, ww)
        rad = rng.uniform(3, 25) * ww / 1944
        depth[(yy - cy_) ** 2 + (xx - cx_) ** 2 < rad**2] = np.nan

    xyz = (depth[..., None] * d_cam).astype(np.float32)
    rgb = _colours(spec, labels, pts, cos_inc, gids, kinds, rng)
    labels[np.isnan(depth)] = -1
    truth = true_wcs(beam, spec.world_T_body, spec.side_seen)
    return SimulatedScan(Cloud(xyz, rgb), spec.world_T_camera, truth, spec, labels)


def _colours(spec, labels, pts, cos_inc, gids, kinds, rng) -> np.ndarray:
    """Plausible colours (uint8): wood with grain, darker end grain with rings, grey table, blue clamps."""
    rgb = np.zeros(labels.shape + (3,), np.float32)
    base = {"table": (120, 118, 112), "clamp": (40, 70, 170), "floor": (80, 80, 84)}
    for gid, kind in kinds.items():
        if kind in base:
            rgb[gids == gid] = base[kind]
    beam = (labels >= 0) & (labels <= 3)
    p = pts[beam].astype(np.float32)
    grain = 0.9 + 0.1 * np.sin(p[:, 1] * 0.8 + 0.3 * np.sin(p[:, 0] * 0.05))
    col = np.array([214, 172, 120], np.float32) * grain[:, None]
    end = labels[beam] == 0
    rings = 0.8 + 0.2 * np.sin(np.hypot(p[end, 1] + 60, p[end, 2] + 140) * 1.3)
    col[end] = np.array([180, 132, 86], np.float32) * rings[:, None]
    rgb[beam] = col
    shade = np.clip(0.35 + 0.65 * np.nan_to_num(cos_inc), 0, 1).astype(np.float32)
    return np.clip(rgb * shade[..., None], 0, 255).astype(np.uint8)


def simulate_scan(rng: np.random.Generator | int | None = None, **scene_kwargs) -> SimulatedScan:
    """One random scan with ground truth (see ``random_scene`` for the options)."""
    rng = np.random.default_rng(rng)
    return render_scan(random_scene(rng, **scene_kwargs), rng)
