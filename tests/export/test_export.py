import json
import runpy
from pathlib import Path

import numpy as np
import pytest
import yaml

from timber_wcs.cli.main import main
from timber_wcs.errors import ConfigError, InputError
from timber_wcs.export.formats import compas_frames, export_text
from timber_wcs.export.krl import config_dat_lines, frame_literal
from timber_wcs.export.params import MeasuredBase, read_output_parameters
from timber_wcs.kuka import xyzabc_to_matrix

from ..conftest import FIXTURES

COMPONENT = Path(__file__).resolve().parents[2] / "scripts" / "grasshopper" / "wcs_base_component.py"


def test_krl_line_matches_hand_written_golden_file():
    expected = (FIXTURES / "export" / "base5_config_dat.txt").read_text()
    assert config_dat_lines([1234.5, -56.7, 901.2, 12.3, -0.8, 179.5], 5, "BEAM_WCS") == expected


def test_frame_literal_has_no_spaces_after_commas_and_no_negative_zero():
    expected = "{X 0.000,Y 0.000,Z 0.000,A 0.0000,B 90.0000,C -180.0000}"
    assert frame_literal([0.0, -0.0, 1e-9, -1e-7, 90, -180]) == expected


@pytest.mark.parametrize("index, name", [(0, "BEAM"), (33, "BEAM"), (5, "1BEAM"), (5, "BEAM WCS"), (5, "A" * 25)])
def test_krl_rejects_bad_index_or_name(index, name):
    with pytest.raises(ConfigError):
        config_dat_lines([0, 0, 0, 0, 0, 0], index, name)


def test_read_back_validates(result_file, tmp_path):
    base = read_output_parameters(result_file)
    assert base.ok and np.allclose(xyzabc_to_matrix(base.xyzabc), base.world_T_wcs, atol=1e-6)
    data = yaml.safe_load(result_file.read_text())
    data["X"] += 5.0  # a hand edit: the angles/position no longer match the matrix
    (tmp_path / "edited.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match="do not match"):
        read_output_parameters(tmp_path / "edited.yaml")
    del data["Height"]
    (tmp_path / "nokey.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match="missing key 'Height'"):
        read_output_parameters(tmp_path / "nokey.yaml")


@pytest.mark.parametrize("fmt", ["krl", "yaml", "json", "compas"])
def test_export_cli_formats(result_file, capsys, fmt):
    assert main(["export", "--params", str(result_file), "--format", fmt, "--base-index", "7"]) == 0
    out = capsys.readouterr().out
    base = read_output_parameters(result_file)
    if fmt == "krl":
        assert f"BASE_DATA[7]={frame_literal(base.xyzabc)}" in out and 'BASE_NAME[7,]="BEAM_WCS"' in out
        assert "DECL FRAME BEAM_WCS={X " in out
    elif fmt == "yaml":
        assert yaml.safe_load(out)["base"]["X"] == base.xyzabc[0]
    elif fmt == "json":
        assert json.loads(out)["section"]["Width"] == base.width_mm
    else:
        data = json.loads(out)
        f = data["wcs_frame"]["data"]
        assert np.allclose(f["point"], base.world_T_wcs[:3, 3]) and np.allclose(f["xaxis"], base.world_T_wcs[:3, 0])


def test_compas_centreline_frame_is_the_section_centre():
    M = xyzabc_to_matrix([1000, 200, 800, 10, 0, 0])
    base = MeasuredBase((1000, 200, 800, 10, 0, 0), 90.0, 80.0, M, "ok", (0.0, 90.0), (-80.0, 0.0))
    c = compas_frames(base)
    assert np.allclose(c["centreline_frame"]["data"]["point"], M[:3, 3] + M[:3, :3] @ [0, 45, -40])


def test_export_text_unknown_format():
    M = np.eye(4)
    with pytest.raises(ConfigError, match="unknown export format"):
        export_text(MeasuredBase((0, 0, 0, 0, 0, 0), 90, 90, M, "ok"), "csv")


# --- the Grasshopper component, run outside Rhino with rhino3dm ------------------------------------------


def test_grasshopper_component_plane_matches_base(result_file):
    g = runpy.run_path(str(COMPONENT), init_globals={"path": str(result_file)})
    base = read_output_parameters(result_file)
    assert g["ok"] is True and g["message"].startswith("ok")
    plane = g["base_plane"]
    M = xyzabc_to_matrix(base.xyzabc)
    o = plane.Origin
    assert np.allclose([o.X, o.Y, o.Z], M[:3, 3], atol=1e-6)
    for axis, col in ((plane.XAxis, 0), (plane.YAxis, 1), (plane.ZAxis, 2)):
        assert np.allclose([axis.X, axis.Y, axis.Z], M[:3, col], atol=1e-6)
    assert g["width"] == base.width_mm and g["height"] == base.height_mm
    assert g["xyzabc"] == list(base.xyzabc)


def test_grasshopper_component_refuses_missing_refused_and_stale(result_file, tmp_path):
    g = runpy.run_path(str(COMPONENT), init_globals={"path": str(tmp_path / "nope.yaml")})
    assert g["ok"] is False and "no result file" in g["message"] and g["base_plane"] is None
    data = yaml.safe_load(result_file.read_text())
    data["quality"]["verdict"] = "refused"
    (tmp_path / "refused.yaml").write_text(yaml.safe_dump(data))
    g = runpy.run_path(str(COMPONENT), init_globals={"path": str(tmp_path / "refused.yaml")})
    assert g["ok"] is False and "refused" in g["message"]
    data["quality"]["verdict"] = "ok"
    data["provenance"]["computed_at"] = "2020-01-01T00:00:00+00:00"
    (tmp_path / "stale.yaml").write_text(yaml.safe_dump(data))
    g = runpy.run_path(str(COMPONENT), init_globals={"path": str(tmp_path / "stale.yaml")})
    assert g["ok"] is False and "old" in g["message"]


def test_grasshopper_component_is_python39_syntax():
    import ast

    ast.parse(COMPONENT.read_text(), feature_version=(3, 9))
