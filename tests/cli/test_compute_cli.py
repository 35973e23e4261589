"""``wcs compute`` end to end on the recorded fixtures: exit codes, files, messages, no stale results."""

import json
import shutil

import numpy as np
import pytest
import yaml

from timber_wcs.cli.main import main

from ..conftest import FIXTURES

SCANS = FIXTURES / "scans"
OK_SCANS = ["beam_a", "beam_b_other_side", "beam_c"]


def run(capsys, *args):
    code = main(list(map(str, args)))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("name", OK_SCANS)
def test_compute_fixture_matches_truth(tmp_path, capsys, name):
    d = SCANS / name
    code, out, err = run(capsys, "compute", "--cloud", d / "scan.npz", "--capture-info", d / "pose_capture_info.yaml",
                         "--out", tmp_path)
    assert code == 0, err
    assert "OK — all checks passed" in out
    data = yaml.safe_load((tmp_path / "output_parameters.yaml").read_text())
    assert list(data)[:8] == ["X", "Y", "Z", "A", "B", "C", "Width", "Height"]
    assert set(data) == {"X", "Y", "Z", "A", "B", "C", "Width", "Height", "units", "quality", "provenance"}
    truth = yaml.safe_load((d / "truth.yaml").read_text())
    T = np.array(truth["world_T_wcs"])
    M = np.array(data["quality"]["world_T_wcs"])
    assert np.linalg.norm(M[:3, 3] - T[:3, 3]) < 0.25
    assert np.degrees(np.arccos(np.clip(M[:3, 0] @ T[:3, 0], -1, 1))) < 0.1
    assert np.degrees(np.arccos(np.clip(M[:3, 2] @ T[:3, 2], -1, 1))) < 0.1
    assert abs(data["Width"] - truth["Width"]) < 0.5 and abs(data["Height"] - truth["Height"]) < 0.5
    assert np.allclose([data[k] for k in "XYZ"], M[:3, 3], atol=1e-3)
    assert (tmp_path / "cropped_cloud.ply").stat().st_size > 1000
    assert (tmp_path / "wcs.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_json_output(tmp_path, capsys):
    d = SCANS / "beam_a"
    code, out, _ = run(capsys, "compute", "--cloud", d / "scan.npz", "--capture-info", d / "pose_capture_info.yaml",
                       "--out", tmp_path, "--json", "--no-png")
    assert code == 0
    data = json.loads(out)
    assert {"X", "Y", "Z", "A", "B", "C", "Width", "Height", "quality"} <= set(data)
    assert not (tmp_path / "wcs.png").exists()


def test_refused_scan_exits_2_with_one_line_and_removes_stale_result(tmp_path, capsys):
    good, bad = SCANS / "beam_a", SCANS / "hidden_end"
    code, _, _ = run(capsys, "compute", "--cloud", good / "scan.npz", "--capture-info",
                     good / "pose_capture_info.yaml", "--out", tmp_path, "--no-png")
    assert code == 0 and (tmp_path / "output_parameters.yaml").exists()
    code, out, err = run(capsys, "compute", "--cloud", bad / "scan.npz", "--capture-info",
                         bad / "pose_capture_info.yaml", "--out", tmp_path)
    assert code == 2
    assert err.count("\n") == 1 and "error:" in err and ("corner" in err or "face" in err)
    assert not (tmp_path / "output_parameters.yaml").exists()  # the earlier (stale) result is gone too
    assert not (tmp_path / "cropped_cloud.ply").exists()


@pytest.mark.parametrize("mutate, message", [
    (lambda d: (d / "scan.npz").write_bytes(b"PK\x03\x04 truncated"), "corrupt"),
    (lambda d: (d / "pose_capture_info.yaml").write_text("robot_joints_deg: [0, 0]\n"),
     "missing key 'world_to_camera'"),
    (lambda d: (d / "pose_capture_info.yaml").write_text(
        "world_to_camera: [[1,0,0,1.8],[0,1,0,0.1],[0,0,1,0.9],[0,0,0,1]]\n"), "looks like metres"),
    (lambda d: (d / "pose_capture_info.yaml").write_text(
        "world_to_camera: [[1,0.1,0,1800],[0,1,0,100],[0,0,1,900],[0,0,0,1]]\n"), "not orthonormal"),
])
def test_bad_inputs(tmp_path, capsys, mutate, message):
    d = tmp_path / "in"
    shutil.copytree(SCANS / "beam_a", d)
    mutate(d)
    code, _, err = run(capsys, "compute", "--cloud", d / "scan.npz", "--capture-info", d / "pose_capture_info.yaml",
                       "--out", tmp_path / "out")
    assert code == 2
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "out" / "output_parameters.yaml").exists()


def test_cloud_in_metres_refused_unless_declared(tmp_path, capsys):
    d = tmp_path / "in"
    shutil.copytree(SCANS / "beam_a", d)
    with np.load(d / "scan.npz") as f:
        xyz, rgb = f["xyz"] / 1000.0, f["rgb"]
    np.savez(d / "scan_m.npz", xyz=xyz.astype(np.float32), rgb=rgb)
    args = ["compute", "--cloud", d / "scan_m.npz", "--capture-info", d / "pose_capture_info.yaml", "--no-png"]
    code, _, err = run(capsys, *args, "--out", tmp_path / "a")
    assert code == 2 and "look like metres" in err
    code, _, err = run(capsys, *args, "--out", tmp_path / "b", "--cloud-unit", "m")
    assert code == 0, err


def test_unknown_setting_is_an_error(tmp_path, capsys):
    d = SCANS / "beam_a"
    code, _, err = run(capsys, "compute", "--cloud", d / "scan.npz", "--capture-info", d / "pose_capture_info.yaml",
                       "--out", tmp_path, "--set", "crop_lenght_mm=200")
    assert code == 2 and "unknown setting 'crop_lenght_mm'" in err


def test_overrides_reach_the_solver(tmp_path, capsys):
    d = SCANS / "beam_a"
    code, _, _ = run(capsys, "compute", "--cloud", d / "scan.npz", "--capture-info", d / "pose_capture_info.yaml",
                     "--out", tmp_path, "--set", "crop_length_mm=150", "--no-png")
    assert code == 0
    data = yaml.safe_load((tmp_path / "output_parameters.yaml").read_text())
    assert data["provenance"]["settings"]["crop_length_mm"] == 150.0


def _write_scan(folder, cloud, world_T_camera):
    from timber_wcs.io.capture_info import CaptureInfo, write_capture_info
    from timber_wcs.io.clouds import write_cloud

    folder.mkdir(parents=True, exist_ok=True)
    write_cloud(folder / "scan.npz", cloud)
    write_capture_info(folder / "pose_capture_info.yaml", CaptureInfo(world_T_camera))
    return folder / "scan.npz", folder / "pose_capture_info.yaml"


def test_too_few_points_refused(tmp_path, capsys):
    from timber_wcs.io.capture_info import read_capture_info
    from timber_wcs.io.clouds import Cloud, read_cloud

    c = read_cloud(SCANS / "beam_a" / "scan.npz")
    info = read_capture_info(SCANS / "beam_a" / "pose_capture_info.yaml")
    cloud, capture = _write_scan(tmp_path / "in", Cloud(np.ascontiguousarray(c.xyz[::7, ::7])), info.world_T_camera)
    code, _, err = run(capsys, "compute", "--cloud", cloud, "--capture-info", capture, "--out", tmp_path / "out")
    assert code == 2 and err.count("\n") == 1
    assert "need >=" in err or "no beam corner" in err or "too small" in err
    assert not (tmp_path / "out" / "output_parameters.yaml").exists()


def test_out_of_square_piece_refused(tmp_path, capsys):
    import dataclasses

    from timber_wcs.sim.scene import random_scene, render_scan
    from timber_wcs.sim.timber import _tilted, random_beam
    from timber_wcs.wcs.geometry import Plane

    rng = np.random.default_rng(3)
    beam = random_beam(rng, chips=False)
    n_end = _tilted(np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]), 6.0)  # end cut 6° out of square
    beam = dataclasses.replace(beam, planes=dict(beam.planes, end=Plane.from_point_normal([0, 0, 0], n_end)))
    scan = render_scan(random_scene(rng, beam=beam), rng)
    cloud, capture = _write_scan(tmp_path / "in", scan.cloud, scan.world_T_camera)
    code, _, err = run(capsys, "compute", "--cloud", cloud, "--capture-info", capture, "--out", tmp_path / "out")
    assert code == 2 and err.count("\n") == 1 and ("apart" in err or "corner" in err)
    assert not (tmp_path / "out" / "output_parameters.yaml").exists()
