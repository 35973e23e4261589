"""The per-piece loop on the simulated cell: kinematics, chained calibrate -> capture -> compute, faults."""

import numpy as np
import pytest
import yaml

from timber_wcs.calibration.results import read_calibration
from timber_wcs.capture.camera import ReplayCamera, SimulatedCamera
from timber_wcs.capture.cell import SimulatedCell
from timber_wcs.capture.kinematics import forward_kinematics, inverse_kinematics
from timber_wcs.capture.robot import SimulatedRobot
from timber_wcs.cli.main import main
from timber_wcs.errors import CalibrationError, DeviceError
from timber_wcs.kuka import matrix_to_xyzabc
from timber_wcs.transforms import rotation_angle_deg
from timber_wcs.wcs.settings import SolverSettings
from timber_wcs.workflow import calibrate_live, load_cell, measure_piece

from ..conftest import FIXTURES

CELL_FILE = FIXTURES.parents[1] / "config" / "cell.yaml"


def test_kr210_home_pose_and_reach():
    X, Y, Z, A, B, C = matrix_to_xyzabc(forward_kinematics([0, -90, 90, 0, 0, 0]))
    assert np.allclose([X, Y, Z, A, B, C], [1990, 0, 2110, 0, 90, 0], atol=1e-6)
    # upper arm horizontal, forearm swept: the farthest wrist centre is the rated ~3100 mm reach from axis 1
    reach = 0.0
    for a3 in np.linspace(-120, 168, 2881):
        T = forward_kinematics([0, 0, a3, 0, 0, 0])
        wrist = T[:3, 3] - 240.0 * T[:3, 2]
        reach = max(reach, float(np.hypot(wrist[0], wrist[1])))
    assert 3090.0 < reach < 3110.0
    # A1 turns the arm about the vertical axis, clockwise seen from above for positive angles
    assert forward_kinematics([30, -90, 90, 0, 0, 0])[1, 3] < 0
    q = np.array([10, -80, 100, 20, 30, 40.0])
    assert np.allclose(inverse_kinematics(forward_kinematics(q), q + 5), q, atol=1e-6)


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """The simulated cell calibrated from its configured 20 poses (a live run, recorded first)."""
    tmp = tmp_path_factory.mktemp("cell")
    cell_cfg = load_cell(CELL_FILE)
    cell = SimulatedCell.create(int(cell_cfg["simulator_seed"]))
    robot = SimulatedRobot(1)
    camera = SimulatedCamera(cell, robot, 1)
    cell.show = "board"
    out, path = calibrate_live(robot, camera, cell_cfg["calibration_joints_deg"], tmp)
    assert out.verdict == "ok"
    return cell_cfg, cell, robot, camera, path, tmp


def test_chained_loop_recovers_true_base(calibrated):
    cell_cfg, cell, robot, camera, cal_path, tmp = calibrated
    cal = read_calibration(cal_path, camera_id=camera.camera_id)
    settings = SolverSettings(beam_axis_hint_world=(1.0, 0.0, 0.0))
    for seed in (31, 32, 33):
        truth = cell.place_piece(np.random.default_rng(seed), cell_cfg["capture_joints_deg"])
        res = measure_piece(robot, camera, cal, cell_cfg, tmp / "runs", None, settings, str(cal_path))
        assert res.ok, res.reason
        M = np.asarray(res.output["quality"]["world_T_wcs"])
        assert np.linalg.norm(M[:3, 3] - truth.world_T_wcs[:3, 3]) < 0.3
        assert rotation_angle_deg(M[:3, :3], truth.world_T_wcs[:3, :3]) < 0.05
        for f in ("output_parameters.yaml", "original_pointcloud.npz", "transformed_cloud.ply",
                  "pose_capture_info.yaml", "measure_log.yaml", "wcs.png"):
            assert (res.folder / f).exists(), f
    index = (tmp / "runs" / "index.csv").read_text().splitlines()
    assert index[0].startswith("date,piece,status") and len(index) == 4
    # pieces are never overwritten: same id again gets a new folder
    res1 = measure_piece(robot, camera, cal, cell_cfg, tmp / "runs", "P1", settings)
    res2 = measure_piece(robot, camera, cal, cell_cfg, tmp / "runs", "P1", settings)
    assert res1.folder != res2.folder and res2.folder.name == "P1-2"


@pytest.mark.parametrize("fault", ["timeout", "stop_mid_move"])
def test_faults_mark_the_piece_failed(calibrated, fault):
    cell_cfg, cell, _, _, cal_path, tmp = calibrated
    robot = SimulatedRobot(2, fail="stop_mid_move" if fault == "stop_mid_move" else None)
    camera = SimulatedCamera(cell, robot, 2, fail=fault if fault == "timeout" else None)
    cal = read_calibration(cal_path)
    cell.place_piece(np.random.default_rng(5), cell_cfg["capture_joints_deg"])
    res = measure_piece(robot, camera, cal, cell_cfg, tmp / f"runs-{fault}", "X1", SolverSettings())
    assert not res.ok and ("timed out" in res.reason or "stopped mid-move" in res.reason)
    assert (res.folder / "FAILED.txt").exists() and not (res.folder / "output_parameters.yaml").exists()
    assert not any(p.name.startswith(".") for p in res.folder.parent.iterdir())  # no half-written folder left
    assert "failed" in (tmp / f"runs-{fault}" / "index.csv").read_text()


def test_device_faults_at_connection():
    cell = SimulatedCell.create()
    with pytest.raises(DeviceError, match="not reachable"):
        SimulatedRobot(fail="unreachable")
    with pytest.raises(DeviceError, match="not connected"):
        SimulatedCamera(cell, SimulatedRobot(), fail="not_connected")
    with pytest.raises(DeviceError, match="no capture_NNN"):
        ReplayCamera(FIXTURES)


def test_measure_refuses_bad_calibrations(calibrated, tmp_path, capsys):
    _, _, _, _, cal_path, _ = calibrated
    data = yaml.safe_load(cal_path.read_text())
    cases = {
        "missing.yaml": None,
        "fail.yaml": dict(data, verdict="fail", reasons=["residuals too large"]),
        "other_camera.yaml": dict(data, camera_id="ZIVID-OTHER"),
        "nonrigid.yaml": dict(data, flange_T_camera=[[1.1, 0, 0, 50], [0, 1, 0, 0], [0, 0, 1, 100], [0, 0, 0, 1]]),
    }
    for name, content in cases.items():
        p = tmp_path / name
        if content is not None:
            p.write_text(yaml.safe_dump(content))
        code = main(["measure", "--calibration", str(p), "--cell", str(CELL_FILE), "--runs", str(tmp_path / "runs")])
        err = capsys.readouterr().err
        assert code == 2, name
        assert any(w in err for w in ("not found", "fail", "another camera", "connected camera", "orthonormal")), err
    assert not (tmp_path / "runs").exists() or not list((tmp_path / "runs").rglob("output_parameters.yaml"))
    with pytest.raises(CalibrationError):
        read_calibration(tmp_path / "fail.yaml")


def test_optional_sdks_say_what_to_install():
    from timber_wcs.capture.camera import ZividCamera
    from timber_wcs.capture.robot import RoboDKRobot

    for cls, package in ((RoboDKRobot, "robodk"), (ZividCamera, "zivid")):
        try:
            __import__(package)
            continue  # the SDK is installed here: nothing to check
        except ImportError:
            pass
        with pytest.raises(DeviceError, match=rf"pip install 'timber-wcs\[{package}\]'"):
            cls()
