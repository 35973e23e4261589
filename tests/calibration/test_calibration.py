"""Hand-eye calibration: simulated datasets with truth, the real Tabb 2017 data, Zivid's test vector, refusals."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from timber_wcs.calibration.boards import BoardSpec
from timber_wcs.calibration.dataset import PoseRecord, read_dataset, write_pose
from timber_wcs.calibration.detect import detect_board
from timber_wcs.calibration.handeye import opencv_hand_eye
from timber_wcs.calibration.results import read_calibration, results_dict, write_results
from timber_wcs.calibration.run import DEFAULTS, calibrate
from timber_wcs.cli.main import main
from timber_wcs.errors import CalibrationError, InputError
from timber_wcs.io.clouds import Cloud
from timber_wcs.kuka import xyzabc_to_matrix
from timber_wcs.sim.board import render_board, simulate_calibration
from timber_wcs.transforms import invert, rotation_angle_deg, transform_points

from ..conftest import FIXTURES, SHARED_DATA

TABB = FIXTURES / "handeye_tabb2017"


def _records(sim):
    out = []
    for i, cap in enumerate(sim.captures):
        d = detect_board(cap.rgb, cap.xyz, sim.board)
        out.append(PoseRecord(i, cap.base_T_flange, d.camera_T_board))
    return out


def _errors(X, truth):
    E = invert(truth) @ X
    return float(np.linalg.norm(E[:3, 3])), rotation_angle_deg(np.eye(3), E[:3, :3])


@pytest.mark.parametrize("mode", ["eye-in-hand", "eye-to-hand"])
def test_simulated_dataset_recovers_camera_transform(mode):
    sim = simulate_calibration(7, mode=mode, poses=12)
    out = calibrate(_records(sim), mode, DEFAULTS, log=lambda m: None)
    mm, deg = _errors(out.X, sim.truth)
    assert mm < 0.3 and deg < 0.03
    assert out.verdict == "ok" and out.summary["residual_mm"]["median"] < 0.3


def test_detection_uses_3d_corners_and_pnp_cross_check():
    sim = simulate_calibration(3, poses=1)
    cap = sim.captures[0]
    cam = sim.camera
    K = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1.0]])
    d = detect_board(cap.rgb, cap.xyz, sim.board, intrinsics=K)
    truth = invert(sim.truth) @ invert(cap.base_T_flange) @ sim.board_pose  # camera_T_board (noise-free pose)
    assert d.corners_found == 54 and d.fit_rms_mm < 0.1
    assert np.linalg.norm(d.camera_T_board[:3, 3] - truth[:3, 3]) < 0.5
    assert d.pnp_difference_mm is not None and d.pnp_difference_mm < 5.0


def test_board_missing_is_skipped_and_reported(tmp_path):
    sim = simulate_calibration(4, poses=6)
    for i, cap in enumerate(sim.captures):
        rgb = cap.rgb if i < 5 else np.full_like(cap.rgb, 90)  # last pose: no board visible
        write_pose(tmp_path, i, cap.base_T_flange, capture=Cloud(cap.xyz, rgb))
    out = calibrate(read_dataset(tmp_path), "eye-in-hand", DEFAULTS, log=lambda m: None)
    assert out.summary["board_found"] == 5
    assert any("board not found in 1 of 6" in r for r in out.reasons) and out.verdict == "warn"
    assert "skipped" in out.per_pose[5]


def test_real_tabb_data_is_as_consistent_as_the_best_opencv_method():
    records = read_dataset(TABB)
    assert len(records) == 88
    settings = DEFAULTS | {"board": {"kind": "checkerboard", "cols": 8, "rows": 6, "square_mm": 28.5}}
    out = calibrate(records, "eye-in-hand", settings, log=lambda m: None)
    A = [r.base_T_flange for r in records]
    B = [r.camera_T_board for r in records]

    def spread(X):
        P = np.array([(a @ X @ b)[:3, 3] for a, b in zip(A, B, strict=True)])
        return float(np.mean(np.linalg.norm(P - P.mean(axis=0), axis=1)))

    best_opencv = min(spread(X) for X in opencv_hand_eye(A, B).values())
    assert spread(out.X) <= best_opencv
    authors = np.linalg.inv(_authors_z())  # the eye-in-hand answer is inv(Z)
    assert rotation_angle_deg(out.X[:3, :3], authors[:3, :3]) < 1.0


def _authors_z() -> np.ndarray:
    """Z (gripper -> camera) of the authors' solution, read from the shared data (else the README's copy)."""
    p = SHARED_DATA / "handeye_tabb2017" / "robot_world_hand_eye_calibration" / "rwhe_AA_RPI" / "transformations.txt"
    if p.exists():
        text = p.read_text().split("Z 0")[1].split()
        return np.array([float(v) for v in text[:16]]).reshape(4, 4)
    return np.array([[0.997365, -0.0725279, 0.00171889, 8.98549], [0.072544, 0.997283, -0.0128158, 29.718],
                     [-0.000784715, 0.0129068, 0.999916, -2.96242], [0, 0, 0, 1]])


def test_zivid_sample_vector():
    base = FIXTURES / "zivid_sample_transforms"

    def zivid_matrix(p: Path) -> np.ndarray:
        return np.array(yaml.safe_load(p.read_text())["FloatMatrix"]["Data"], float)

    base_T_camera = zivid_matrix(base / "RobotTransform.yaml") @ zivid_matrix(base / "EyeInHandTransform.yaml")
    p = transform_points(base_T_camera, np.array([83.95, 28.84, 305.7]))
    assert np.allclose(p, [531.03, -5.44, 164.60], atol=0.01)


# --- bad datasets -------------------------------------------------------------------------------------


def _board_records(poses):
    sim = simulate_calibration(1, poses=1)
    board_T = sim.board_pose
    out = []
    for i, A in enumerate(poses):
        camera_T_board = invert(A @ sim.truth) @ board_T
        out.append(PoseRecord(i, A, camera_T_board))
    return out


def test_two_poses_refused():
    recs = _board_records([xyzabc_to_matrix([1000, 0, 800, 0, 170, 0]), xyzabc_to_matrix([1000, 50, 800, 20, 170, 5])])
    with pytest.raises(CalibrationError, match="too few poses"):
        calibrate(recs, "eye-in-hand", DEFAULTS, log=lambda m: None)


def test_rotations_about_one_axis_are_degenerate():
    recs = _board_records([xyzabc_to_matrix([1000 + 10 * i, 5 * i, 800, 15 * i, 180, 0]) for i in range(8)])
    with pytest.raises(CalibrationError, match="degenerate"):
        calibrate(recs, "eye-in-hand", DEFAULTS, log=lambda m: None)


def test_metres_refused():
    recs = _board_records([xyzabc_to_matrix([1.0 + 0.01 * i, 0.02 * i, 0.8, 10 * i, 170 - 3 * i, 5 * i])
                           for i in range(8)])
    with pytest.raises(CalibrationError, match="metres"):
        calibrate(recs, "eye-in-hand", DEFAULTS, log=lambda m: None)


def test_non_rigid_pose_file_refused(tmp_path):
    write_pose(tmp_path, 0, np.diag([1.0, 1.0, 1.0, 1.0]) * [[1], [1], [1], [1]] @ np.eye(4), np.eye(4))
    data = yaml.safe_load((tmp_path / "pose_000.yaml").read_text())
    data["base_T_flange"][0][0] = 1.2
    (tmp_path / "pose_000.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match="not orthonormal"):
        read_dataset(tmp_path)


def test_results_file_validated_on_reading(tmp_path):
    X = xyzabc_to_matrix([50, 80, 150, 10, 5, 170])
    data = results_dict("eye-in-hand", X, np.eye(4), "test", [], {}, "ok", [], {}, "ZV2-123", {})
    write_results(tmp_path / "c.yaml", data)
    assert np.allclose(read_calibration(tmp_path / "c.yaml").transform, X)
    with pytest.raises(CalibrationError, match="connected camera"):
        read_calibration(tmp_path / "c.yaml", camera_id="OTHER")
    bad = dict(data, flange_T_camera=(np.asarray(data["flange_T_camera"]) * [1, 1, 1, 1]).tolist())
    bad["flange_T_camera"][0][3] /= 1000.0
    bad["flange_T_camera"][1][3] /= 1000.0
    bad["flange_T_camera"][2][3] /= 1000.0
    write_results(tmp_path / "m.yaml", bad)
    with pytest.raises(CalibrationError, match="metres"):
        read_calibration(tmp_path / "m.yaml")
    write_results(tmp_path / "f.yaml", dict(data, verdict="fail", reasons=["residuals too large"]))
    with pytest.raises(CalibrationError, match="fail"):
        read_calibration(tmp_path / "f.yaml")


def test_cli_offline_and_verify(tmp_path, capsys):
    out = tmp_path / "calibration_results.yaml"
    code = main(["calibrate", "--dataset", str(TABB), "--mode", "eye-in-hand", "--out", str(out), "--json",
                 "--config", str(_tabb_config(tmp_path))])
    assert code == 2  # the real 2D-camera data leaves ~16 mm residuals: the verdict is fail, said clearly
    data = yaml.safe_load(out.read_text())
    assert data["verdict"] == "fail" and "residuals too large" in data["reasons"][0]
    assert len(data["per_pose"]) == 88 and "residual_mm" in data["per_pose"][0]
    capsys.readouterr()
    assert main(["verify-calibration", "--calibration", str(out), "--dataset", str(TABB), "--json"]) == 0


def _tabb_config(tmp_path):
    p = tmp_path / "cal.yaml"
    p.write_text("calibration:\n  board: {kind: checkerboard, cols: 8, rows: 6, square_mm: 28.5}\n")
    return p


def test_render_board_is_in_camera_frame():
    board = BoardSpec("checkerboard", 9, 6, 30.0)
    from timber_wcs.sim.scene import CameraModel

    cam = CameraModel().decimated(4)
    T = xyzabc_to_matrix([0, 0, 600, 0, 0, 0])
    xyz, rgb = render_board(board, T, cam, np.random.default_rng(0), noise_mm_at_700=0.0)
    z = xyz[..., 2][np.isfinite(xyz[..., 2])]
    assert np.allclose(z, 600.0, atol=1e-3) and rgb.min() < 50 and rgb.max() > 200


def test_charuco_partly_occluded_still_counts():
    from timber_wcs.sim.scene import CameraModel

    board = BoardSpec("charuco", 8, 6, 30.0, 22.0, "DICT_5X5_100")
    cam = CameraModel()
    T = xyzabc_to_matrix([-90, -60, 550, 8, 12, -4])  # camera_T_board: board z (into it) away from the camera
    xyz, rgb = render_board(board, T, cam, np.random.default_rng(0))
    rgb = rgb.copy()
    rgb[:, : rgb.shape[1] // 2 - 60] = 90  # a hand or a cable hides the left part of the board
    d = detect_board(rgb, xyz, board)
    assert 8 <= d.corners_found < d.corners_total
    assert np.linalg.norm(d.camera_T_board[:3, 3] - T[:3, 3]) < 0.5
    assert rotation_angle_deg(d.camera_T_board[:3, :3], T[:3, :3]) < 0.2


def test_board_missing_in_most_poses_refused(tmp_path):
    sim = simulate_calibration(4, poses=6)
    for i, cap in enumerate(sim.captures):
        rgb = cap.rgb if i < 2 else np.full_like(cap.rgb, 90)  # the board is found in 2 of 6 poses only
        write_pose(tmp_path, i, cap.base_T_flange, capture=Cloud(cap.xyz, rgb))
    with pytest.raises(CalibrationError, match="too few poses with the board found: 2 of 6"):
        calibrate(read_dataset(tmp_path), "eye-in-hand", DEFAULTS, log=lambda m: None)
