"""SE(2) helpers against closed forms and invariants."""
import numpy as np
import pytest

from omni_common.se2 import (
    compose,
    exp_twist,
    inverse,
    quaternion_from_yaw,
    relative,
    wrap_angle,
    yaw_from_quaternion,
)


@pytest.mark.parametrize("a", [0.0, np.pi, -np.pi, 3 * np.pi, -7.5, 1e-9, 2 * np.pi - 1e-12])
def test_wrap_angle_range_and_equivalence(a):
    w = wrap_angle(a)
    assert -np.pi <= w < np.pi
    assert np.isclose(np.cos(w), np.cos(a)) and np.isclose(np.sin(w), np.sin(a))


def test_wrap_angle_array():
    a = np.linspace(-20, 20, 1001)
    w = wrap_angle(a)
    assert w.shape == a.shape
    assert np.all((w >= -np.pi) & (w < np.pi))
    assert np.allclose(np.exp(1j * w), np.exp(1j * a))


def test_compose_inverse_is_identity():
    rng = np.random.default_rng(1)
    p = rng.uniform(-5, 5, size=(100, 3))
    ident = compose(p, inverse(p))
    assert np.allclose(ident, 0.0, atol=1e-12)
    q = rng.uniform(-5, 5, size=(100, 3))
    assert np.allclose(compose(p, relative(p, q))[:, :2], q[:, :2])


def test_compose_known_values():
    assert np.allclose(compose([1.0, 2.0, np.pi / 2], [1.0, 0.0, 0.0]), [1.0, 3.0, np.pi / 2])


@pytest.mark.parametrize("vx,vy,wz,dt", [(1.0, 0.0, 1.0, np.pi / 2), (0.3, -0.2, -0.7, 2.0),
                                         (0.5, 0.5, 0.0, 1.0), (0.0, 0.0, 2.0, 1.0)])
def test_exp_twist_matches_fine_euler_integration(vx, vy, wz, dt):
    n = 200000
    h = dt / n
    th = np.arange(n) * h * wz + 0.5 * h * wz
    x = np.sum((vx * np.cos(th) - vy * np.sin(th)) * h)
    y = np.sum((vx * np.sin(th) + vy * np.cos(th)) * h)
    assert np.allclose(exp_twist(vx, vy, wz, dt), [x, y, wz * dt], atol=1e-7)


def test_exp_twist_quarter_circle():
    assert np.allclose(exp_twist(1.0, 0.0, 1.0, np.pi / 2), [1.0, 1.0, np.pi / 2])


def test_quaternion_round_trip():
    for th in np.linspace(-np.pi, np.pi, 37)[:-1]:
        assert np.isclose(yaw_from_quaternion(*quaternion_from_yaw(th)), th)


@pytest.mark.parametrize('scale', [1e-9, 0.3, 2.0, 1e200, -5.0])
def test_yaw_of_a_quaternion_that_is_not_normalised(scale):
    """A goal or pose with a non-normalised quaternion keeps its heading (the unit formula
    1 - 2 (y^2 + z^2) gave 131 deg for (0, 0, 2, 2), a 90 deg rotation)."""
    for th in np.linspace(-3.0, 3.0, 13):
        q = np.array(quaternion_from_yaw(th)) * scale
        assert np.isclose(yaw_from_quaternion(*q), th)
    assert yaw_from_quaternion(0.0, 0.0, 0.0, 0.0) == 0.0
