from pathlib import Path

import pytest

from timber_wcs.errors import ConfigError
from timber_wcs.wcs.settings import SolverSettings, load_settings

CONFIG = Path(__file__).resolve().parents[1] / "config" / "wcs.yaml"


def test_config_file_equals_built_in_defaults():
    assert load_settings(CONFIG) == SolverSettings()


def test_overrides_and_errors(tmp_path):
    s = load_settings(CONFIG, ["crop_length_mm=250", "beam_axis_hint_world=[1, 0, 0]"])
    assert s.crop_length_mm == 250.0 and s.beam_axis_hint_world == (1.0, 0.0, 0.0)
    with pytest.raises(ConfigError, match="unknown setting 'nope'"):
        load_settings(None, ["nope=1"])
    with pytest.raises(ConfigError, match="'ransac_iterations' must be an integer"):
        load_settings(None, ["ransac_iterations=1.5"])
    with pytest.raises(ConfigError, match="must be a number"):
        load_settings(None, ["crop_length_mm=abc"])
    (tmp_path / "s.yaml").write_text("solver:\n  max_plane_rms_mm: [1]\n")
    with pytest.raises(ConfigError, match="max_plane_rms_mm"):
        load_settings(tmp_path / "s.yaml")
