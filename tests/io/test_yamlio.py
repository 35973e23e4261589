import pytest

from timber_wcs.errors import InputError
from timber_wcs.io.capture_info import CaptureInfo, read_capture_info, write_capture_info
from timber_wcs.io.yamlio import load_yaml, write_yaml_atomic
from timber_wcs.transforms import look_at


def test_atomic_write_leaves_no_temp_files(tmp_path):
    write_yaml_atomic(tmp_path / "a.yaml", {"X": 1.5}, "header")
    assert [p.name for p in tmp_path.iterdir()] == ["a.yaml"]
    assert load_yaml(tmp_path / "a.yaml") == {"X": 1.5}


def test_load_yaml_errors(tmp_path):
    (tmp_path / "bad.yaml").write_text("a: [1, 2\n")
    with pytest.raises(InputError, match="not valid YAML"):
        load_yaml(tmp_path / "bad.yaml")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(InputError, match="expected a mapping"):
        load_yaml(tmp_path / "list.yaml")
    (tmp_path / "evil.yaml").write_text("a: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(InputError):
        load_yaml(tmp_path / "evil.yaml")  # safe_load refuses python tags


def test_capture_info_round_trip_and_validation(tmp_path):
    T = look_at([1500.0, -400.0, 1400.0], [2000.0, 0.0, 800.0])
    p = write_capture_info(tmp_path / "pose_capture_info.yaml", CaptureInfo(T, (1, 2, 3, 4, 5, 6)))
    info = read_capture_info(p)
    assert abs(info.world_T_camera - T).max() < 1e-6
    assert info.robot_joints_deg == (1, 2, 3, 4, 5, 6)
    (tmp_path / "x.yaml").write_text("robot_joints_deg: [1, 2]\n")
    with pytest.raises(InputError, match="missing key 'world_to_camera'"):
        read_capture_info(tmp_path / "x.yaml")
    (tmp_path / "y.yaml").write_text("world_to_camera: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n")
    with pytest.raises(InputError, match="'world_to_camera' must have shape"):
        read_capture_info(tmp_path / "y.yaml")
    (tmp_path / "z.yaml").write_text("world_to_camera: [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n")
    with pytest.raises(InputError, match="not orthonormal"):
        read_capture_info(tmp_path / "z.yaml")
