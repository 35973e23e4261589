"""The solver against simulator ground truth (full-resolution Zivid 2 M70 scans, every nuisance on)."""

import dataclasses

import numpy as np
import pytest

from timber_wcs.errors import FitError, InputError
from timber_wcs.io.clouds import Cloud
from timber_wcs.sim.scene import random_scene, render_scan
from timber_wcs.sim.timber import random_beam
from timber_wcs.transforms import make_transform
from timber_wcs.wcs.settings import SolverSettings
from timber_wcs.wcs.solver import compute_wcs

from ..conftest import sim_scan, wcs_errors

SEEDS = [1000, 1001, 1004, 1008, 1011, 1013]


@pytest.mark.parametrize("seed", SEEDS)
def test_recovers_true_wcs_and_section(seed):
    scan = sim_scan(seed)
    r = compute_wcs(scan.cloud, scan.world_T_camera)
    e = wcs_errors(r, scan.truth)
    assert e["origin_mm"] < 0.25
    assert max(e["x_deg"], e["z_deg"]) < 0.1
    assert abs(e["width_mm"]) < 0.5 and abs(e["height_mm"]) < 0.5
    q = r.quality
    assert all(q["planes"][k]["inliers"] >= 1000 for k in ("end", "side", "top"))
    assert all(abs(v - 90) < 3 for v in q["squareness"].values())
    # the reported 1-sigma must not be wildly optimistic
    assert e["origin_mm"] < 6 * q["sigma"]["origin_mm"] + 0.05


def test_camera_on_the_other_side_gives_material_at_negative_y():
    rng = np.random.default_rng(5)
    scan = render_scan(random_scene(rng, side_seen="side1"), rng)
    r = compute_wcs(scan.cloud, scan.world_T_camera)
    e = wcs_errors(r, scan.truth)
    assert e["origin_mm"] < 0.25 and e["x_deg"] < 0.1
    assert r.section.section.y_range_mm[1] <= 1.0  # section lies at y <= 0


def test_yawed_and_tilted_beam_without_clutter():
    rng = np.random.default_rng(21)
    spec = random_scene(rng, clutter=False, max_yaw_deg=10.0, max_tilt_deg=3.0)
    scan = render_scan(spec, rng)
    r = compute_wcs(scan.cloud, scan.world_T_camera)
    e = wcs_errors(r, scan.truth)
    assert e["origin_mm"] < 0.25 and e["x_deg"] < 0.1 and e["z_deg"] < 0.1


def test_same_input_same_result():
    scan = sim_scan(1000)
    a = compute_wcs(scan.cloud, scan.world_T_camera)
    b = compute_wcs(scan.cloud, scan.world_T_camera)
    assert np.array_equal(a.world_T_wcs, b.world_T_wcs) and a.width_mm == b.width_mm


def test_crop_follows_the_beam_axis():
    scan = sim_scan(1001)
    r = compute_wcs(scan.cloud, scan.world_T_camera, SolverSettings(crop_length_mm=120.0))
    q = (r.cropped_world - r.world_T_wcs[:3, 3]) @ r.world_T_wcs[:3, :3]
    assert q[:, 0].max() <= 121.0 and q[:, 0].min() > -11.0  # crop box of the first frame estimate


# --- refusals: FitError/InputError with a message naming the cause ------------------------------------


def test_refuses_metres():
    scan = sim_scan(1000)
    with pytest.raises(InputError, match="look like metres"):
        compute_wcs(scan.cloud.scaled(0.001), scan.world_T_camera)
    T = scan.world_T_camera.copy()
    T[:3, 3] /= 1000.0
    with pytest.raises(InputError, match="looks like metres"):
        compute_wcs(scan.cloud, T)


def test_refuses_non_rigid_transform():
    scan = sim_scan(1000)
    T = scan.world_T_camera.copy()
    T[:3, :3] *= 1.01
    with pytest.raises(InputError, match="not orthonormal"):
        compute_wcs(scan.cloud, T)


def test_refuses_empty_scan_and_no_beam():
    scan = sim_scan(1000)
    empty = Cloud(np.full_like(scan.cloud.xyz, np.nan))
    with pytest.raises(FitError, match="no valid points"):
        compute_wcs(empty, scan.world_T_camera)
    # a flat floor only: no beam in view
    h, w = 300, 400
    u, v = np.meshgrid(np.arange(w) - w / 2, np.arange(h) - h / 2)
    xyz = np.stack([u, v, np.full_like(u, 800.0)], axis=-1).astype(np.float32)
    T = make_transform(np.diag([1.0, -1.0, -1.0]), [0, 0, 1600.0])
    with pytest.raises(FitError, match="top face missing|no beam corner|face"):
        compute_wcs(Cloud(xyz), T)


def test_refuses_when_end_face_hidden():
    scan = sim_scan(1000)
    xyz = scan.cloud.xyz.copy()
    xyz[scan.face_labels == 0] = np.nan  # the end face returns no data
    with pytest.raises(FitError, match="corner|end"):
        compute_wcs(Cloud(xyz, scan.cloud.rgb), scan.world_T_camera)


def test_refuses_too_few_points():
    scan = sim_scan(1000)
    xyz = scan.cloud.xyz[::6, ::6]  # 36x fewer points than the settings need
    with pytest.raises(FitError, match="need >= 1000|inliers"):
        compute_wcs(Cloud(np.ascontiguousarray(xyz)), scan.world_T_camera)


def test_refuses_out_of_square_faces():
    rng = np.random.default_rng(3)
    beam = random_beam(rng, chips=False)
    from timber_wcs.sim.timber import _tilted
    from timber_wcs.wcs.geometry import Plane

    n_end = _tilted(np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]), 6.0)  # end cut 6° out of square
    planes = dict(beam.planes, end=Plane.from_point_normal([0, 0, 0], n_end))
    beam = dataclasses.replace(beam, planes=planes)
    scan = render_scan(random_scene(rng, beam=beam), rng)
    with pytest.raises(FitError, match="apart|corner"):
        compute_wcs(scan.cloud, scan.world_T_camera)


def test_end_flush_with_the_table_edge_takes_the_height_from_the_support():
    scan = sim_scan(3029)  # the table's front edge lies 0.4 mm behind the end face: no visible bottom edge
    r = compute_wcs(scan.cloud, scan.world_T_camera)
    e = wcs_errors(r, scan.truth)
    assert "support plane" in r.quality["height_from"]
    assert abs(e["height_mm"]) < 0.3 and e["origin_mm"] < 0.25
