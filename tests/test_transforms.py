import numpy as np
import pytest

from timber_wcs.errors import InputError
from timber_wcs.transforms import check_transform, invert, look_at, transform_points


def test_invert_and_apply():
    T = look_at([100.0, 200.0, 900.0], [0.0, 0.0, 0.0])
    p = np.array([[1.0, 2.0, 3.0], [-5.0, 0.5, 700.0]])
    assert np.allclose(transform_points(invert(T), transform_points(T, p)), p)
    assert np.allclose(invert(T) @ T, np.eye(4))


@pytest.mark.parametrize(
    "matrix, message",
    [
        (np.eye(3), "expected a 4x4"),
        (np.diag([1.001, 1, 1, 1]), "not orthonormal"),
        (np.diag([1, 1, -1, 1]), "determinant"),
        (np.vstack([np.eye(4)[:3], [0, 0, 1, 1]]), "last row"),
        (np.full((4, 4), np.nan), "NaN"),
        ([["a"] * 4] * 4, "not a 4x4 matrix of numbers"),
    ],
)
def test_check_transform_refuses(matrix, message):
    with pytest.raises(InputError, match=message):
        check_transform(matrix, "world_to_camera")


def test_check_transform_accepts_rounded_yaml_values():
    T = look_at([100.0, 200.0, 900.0], [0.0, 0.0, 0.0])
    out = check_transform(np.round(T, 7))
    assert np.allclose(out[:3, :3].T @ out[:3, :3], np.eye(3), atol=1e-12)
