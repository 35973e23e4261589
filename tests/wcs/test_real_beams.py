"""Real beam scans (Augmented Carpentry, GPL, read in place from ../shared/data): refusal, not a wrong answer.

These are whole-beam scans in metres at 6.5-9.6 mm spacing, with no camera. A camera 900 mm in front of each
end is emulated (Open3D hidden-point removal keeps what it would see). Their ends carry joints and few points,
so the solver mostly refuses them — which is the point here: on data nobody tuned it to, every BASE it does
return has a section that matches the beam and square faces, and everything else is a clear refusal.
"""

import numpy as np
import pytest

from timber_wcs.errors import TimberWcsError
from timber_wcs.io.clouds import Cloud, read_cloud
from timber_wcs.transforms import invert, look_at, transform_points
from timber_wcs.wcs.settings import SolverSettings
from timber_wcs.wcs.solver import compute_wcs

from ..conftest import SHARED_DATA

BEAMS = SHARED_DATA / "beams_augmented_carpentry"
FILES = sorted(BEAMS.glob("*_trm_cloud.ply")) if BEAMS.exists() else []


@pytest.mark.skipif(not FILES, reason="shared real beam scans not available")
@pytest.mark.parametrize("path", FILES[:5], ids=lambda p: p.name.split("_")[0])
def test_real_beam_end_is_measured_sanely_or_refused(path):
    import open3d as o3d

    p = read_cloud(path, unit="m").xyz.astype(float)
    p = p[np.isfinite(p).all(axis=1)]
    mu = p.mean(axis=0)
    _, _, Vt = np.linalg.svd(p - mu, full_matrices=False)
    e1, e2, e3 = Vt
    q = (p - mu) @ Vt.T
    extents = np.sort(q.max(axis=0) - q.min(axis=0))[:2]  # the two section extents, mm
    assert 100 < extents[0] < 250 and 100 < extents[1] < 250  # metres were converted
    tip = mu + e1 * q[:, 0].max()
    view = e1 * np.cos(0.7) * np.cos(0.6) + e2 * np.cos(0.7) * np.sin(0.6) + e3 * np.sin(0.7)
    eye = tip + 900 * view
    _, idx = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p)).hidden_point_removal(eye, 90000)
    T = look_at(eye, tip - e1 * 100, up=e3)
    cam = transform_points(invert(T), p[idx]).astype(np.float32)
    s = SolverSettings(coarse_pitch_mm=10.0, min_segment_points=15, min_face_points=40, edge_margin_mm=12.0,
                       max_edge_gap_mm=30.0, ransac_threshold_mm=3.0, fit_band_mm=6.0, up_hint_world=tuple(e3),
                       beam_axis_hint_world=tuple(-e1), max_origin_sigma_mm=3.0, max_axis_sigma_deg=1.0,
                       max_plane_rms_mm=2.0, crop_length_mm=300.0)
    try:
        r = compute_wcs(Cloud(cam), T, s)
    except TimberWcsError as exc:
        assert str(exc)  # a one-line reason
        return
    section = np.sort([r.width_mm, r.height_mm])
    assert np.all(np.abs(section - extents) < 0.05 * extents)
    assert all(abs(v - 90) < 3 for v in r.quality["squareness"].values())
