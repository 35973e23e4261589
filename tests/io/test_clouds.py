import numpy as np
import pytest

from timber_wcs.errors import InputError
from timber_wcs.io.clouds import Cloud, read_cloud, write_cloud


def _cloud(rows=6, cols=7):
    rng = np.random.default_rng(0)
    xyz = rng.uniform(100, 900, (rows, cols, 3)).astype(np.float32)
    xyz[1, 2] = np.nan
    rgb = rng.integers(0, 255, (rows, cols, 3)).astype(np.uint8)
    return Cloud(xyz, rgb)


@pytest.mark.parametrize("suffix", [".ply", ".npz"])
def test_organized_round_trip(tmp_path, suffix):
    c = _cloud()
    p = write_cloud(tmp_path / f"scan{suffix}", c)
    back = read_cloud(p)
    assert back.organized and back.shape == (6, 7)
    assert np.array_equal(back.xyz, c.xyz, equal_nan=True)
    assert np.array_equal(back.rgb, c.rgb)


def test_ascii_ply_and_unit_scaling(tmp_path):
    p = tmp_path / "a.ply"
    p.write_text("ply\nformat ascii 1.0\ncomment organized rows 1 cols 2\nelement vertex 2\n"
                 "property float x\nproperty float y\nproperty float z\nend_header\n0.1 0.2 0.7\nnan nan nan\n")
    c = read_cloud(p, unit="m")
    assert c.shape == (1, 2)
    assert np.allclose(c.xyz[0, 0], [100, 200, 700])
    assert np.isnan(c.xyz[0, 1]).all()


@pytest.mark.parametrize("content, message", [
    (b"not a ply at all", "not a PLY"),
    (b"ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
     b"property float z\nend_header\n\x00\x01", "corrupt PLY"),
])
def test_corrupt_ply(tmp_path, content, message):
    p = tmp_path / "bad.ply"
    p.write_bytes(content)
    with pytest.raises(InputError, match=message):
        read_cloud(p)


def test_organized_comment_must_match(tmp_path):
    p = tmp_path / "b.ply"
    p.write_text("ply\nformat ascii 1.0\ncomment organized rows 2 cols 2\nelement vertex 1\n"
                 "property float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n")
    with pytest.raises(InputError, match="organized 2x2"):
        read_cloud(p)


def test_npz_errors(tmp_path):
    np.savez(tmp_path / "noxyz.npz", points=np.zeros((3, 3)))
    with pytest.raises(InputError, match="no 'xyz'"):
        read_cloud(tmp_path / "noxyz.npz")
    (tmp_path / "trunc.npz").write_bytes(b"PK\x03\x04garbage")
    with pytest.raises(InputError, match="corrupt"):
        read_cloud(tmp_path / "trunc.npz")
    with pytest.raises(InputError, match="not found"):
        read_cloud(tmp_path / "missing.npz")


def test_zdf_without_sdk_says_what_to_install(tmp_path):
    pytest.importorskip("numpy")
    try:
        import zivid  # noqa: F401
        pytest.skip("Zivid SDK installed")
    except ImportError:
        pass
    p = tmp_path / "x.zdf"
    p.write_bytes(b"zdf")
    with pytest.raises(InputError, match=r"pip install 'timber-wcs\[zivid\]'"):
        read_cloud(p)
