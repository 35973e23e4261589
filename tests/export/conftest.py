import pytest

from timber_wcs.pipeline import compute_files
from timber_wcs.wcs.settings import SolverSettings

from ..conftest import FIXTURES


@pytest.fixture(scope="session")
def result_file(tmp_path_factory):
    """A real output_parameters.yaml, computed from the beam_a fixture."""
    out = tmp_path_factory.mktemp("result")
    d = FIXTURES / "scans" / "beam_a"
    compute_files(d / "scan.npz", d / "pose_capture_info.yaml", out, SolverSettings(), png=False)
    return out / "output_parameters.yaml"
