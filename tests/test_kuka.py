import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from timber_wcs.kuka import abc_to_rotation, matrix_to_xyzabc, rotation_to_abc, xyzabc_to_matrix


def test_hand_computed_cases():
    # A = 90: x -> y
    R = abc_to_rotation(90, 0, 0)
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0])
    # B = 90: x -> -z (Ry(90) maps x to -z)
    assert np.allclose(abc_to_rotation(0, 90, 0) @ [1, 0, 0], [0, 0, -1])
    # C = 90: y -> z
    assert np.allclose(abc_to_rotation(0, 0, 90) @ [0, 1, 0], [0, 0, 1])
    # order: Rz(A) Ry(B) Rx(C) applied to a vector means Rx first
    R = abc_to_rotation(90, 0, 90)
    assert np.allclose(R @ [0, 1, 0], [0, 0, 1])  # Rx(90) y->z, Rz(90) leaves z
    T = xyzabc_to_matrix([1234.5, -56.7, 901.2, 12.3, -0.8, 179.5])
    assert np.allclose(matrix_to_xyzabc(T), [1234.5, -56.7, 901.2, 12.3, -0.8, 179.5])


def test_matches_scipy_intrinsic_zyx():
    rng = np.random.default_rng(1)
    for a, b, c in rng.uniform([-180, -90, -180], [180, 90, 180], size=(200, 3)):
        ours = abc_to_rotation(a, b, c)
        ref = Rotation.from_euler("ZYX", [a, b, c], degrees=True).as_matrix()
        assert np.allclose(ours, ref, atol=1e-12)


def test_round_trip_10000_random_rotations():
    rots = Rotation.random(10000, random_state=7).as_matrix()
    rng = np.random.default_rng(7)
    worst = 0.0
    for R, t in zip(rots, rng.normal(scale=2000, size=(10000, 3)), strict=False):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, t
        worst = max(worst, float(np.abs(xyzabc_to_matrix(matrix_to_xyzabc(T)) - T).max()))
    assert worst < 1e-9


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("offset_deg", [0.0, 1e-12, 1e-9, 1e-6, 1e-4, 0.01, 0.5])
def test_gimbal_lock_by_matrices(sign, offset_deg):
    worst = 0.0
    for a in np.linspace(-179.0, 179.0, 9):
        for c in np.linspace(-179.0, 179.0, 9):
            R = abc_to_rotation(a, sign * (90.0 - offset_deg), c)
            A, B, C = rotation_to_abc(R)
            assert -90.0 <= B <= 90.0
            worst = max(worst, float(np.abs(abc_to_rotation(A, B, C) - R).max()))
    assert worst < 1e-9


def test_exact_lock_puts_rotation_in_a():
    A, B, C = rotation_to_abc(abc_to_rotation(30.0, 90.0, 10.0))
    assert C == 0.0 and pytest.approx(90.0) == B
    assert np.allclose(abc_to_rotation(A, B, C), abc_to_rotation(30.0, 90.0, 10.0), atol=1e-12)
