"""AMCL motion models: sample mean and variance against the closed forms of the alphas."""
import numpy as np
import pytest

from omni_navigation.amcl.motion_models import (
    DiffCorrectedMotionModel,
    DiffMotionModel,
    OmniCorrectedMotionModel,
    OmniMotionModel,
    make_motion_model,
)

N = 200_000
ALPHAS = (0.05, 0.08, 0.1, 0.12, 0.07)
RTOL = 0.03  # relative standard error of a variance from 2e5 samples is 0.3 %


def _origin(n=N):
    return np.zeros((n, 3))


def _spread(model, term):
    """Variance of a noise term alpha * delta^2: a variance (corrected) or a std (ROS)."""
    corrected = isinstance(model, (DiffCorrectedMotionModel, OmniCorrectedMotionModel))
    return term if corrected else term ** 2


@pytest.mark.parametrize("cls", [DiffMotionModel, DiffCorrectedMotionModel])
def test_diff_straight_line_spread(cls):
    a1, a2, a3, a4, _ = ALPHAS
    t = 0.5
    model = cls(alphas=ALPHAS)
    out = model.sample(_origin(), (1.0, 2.0, 0.0), (1.0 + t, 2.0, 0.0), np.random.default_rng(1))
    var_rot = _spread(model, a2 * t * t)  # rot1 and rot2, each
    var_trans = _spread(model, a3 * t * t)
    e_trans2 = t * t + var_trans
    # x = T cos(R1), y = T sin(R1) with T ~ N(t, var_trans), R1 ~ N(0, var_rot) independent.
    var_y = e_trans2 * (1.0 - np.exp(-2.0 * var_rot)) / 2.0
    var_x = e_trans2 * (1.0 + np.exp(-2.0 * var_rot)) / 2.0 - (t * np.exp(-var_rot / 2.0)) ** 2
    assert np.mean(out[:, 0]) == pytest.approx(t * np.exp(-var_rot / 2.0),
                                              abs=5 * np.sqrt(var_x / N))
    assert np.var(out[:, 0]) == pytest.approx(var_x, rel=RTOL)
    assert np.var(out[:, 1]) == pytest.approx(var_y, rel=RTOL)
    assert np.var(out[:, 2]) == pytest.approx(2.0 * var_rot, rel=RTOL)


@pytest.mark.parametrize("cls", [DiffMotionModel, DiffCorrectedMotionModel])
def test_diff_rotation_in_place_spread(cls):
    a1, a2, a3, a4, _ = ALPHAS
    r = 0.8
    model = cls(alphas=ALPHAS)
    out = model.sample(_origin(), (0.0, 0.0, 0.3), (0.0, 0.0, 0.3 + r), np.random.default_rng(2))
    # rot1 = 0 (no translation), rot2 = r: translation noise from a4, heading noise from a1.
    assert np.mean(out[:, 2]) == pytest.approx(r, abs=2e-3)
    assert np.var(out[:, 2]) == pytest.approx(_spread(model, a1 * r * r), rel=RTOL)
    assert np.var(out[:, 0]) == pytest.approx(_spread(model, a4 * r * r), rel=RTOL)
    assert np.all(out[:, 1] == 0.0)


def test_diff_backwards_motion_is_not_a_half_turn():
    model = DiffCorrectedMotionModel(alphas=ALPHAS)
    out = model.sample(_origin(20_000), (0.0, 0.0, 0.0), (-0.5, 0.0, 0.0),
                       np.random.default_rng(3))
    assert np.mean(out[:, 0]) == pytest.approx(-0.5, abs=0.01)
    # rot1 = pi but its noise uses |rot1 - pi| = 0: heading spread only from translation (a2).
    heading_err = np.angle(np.exp(1j * out[:, 2]))
    assert np.var(heading_err) == pytest.approx(2 * ALPHAS[1] * 0.25, rel=0.05)


@pytest.mark.parametrize("cls", [OmniMotionModel, OmniCorrectedMotionModel])
@pytest.mark.parametrize("direction", ["forward", "sideways"])
def test_omni_translation_spread(cls, direction):
    a1, a2, a3, a4, a5 = ALPHAS
    t = 0.6
    model = cls(alphas=ALPHAS)
    new = (t, 0.0, 0.0) if direction == "forward" else (0.0, t, 0.0)
    out = model.sample(_origin(), (0.0, 0.0, 0.0), new, np.random.default_rng(4))
    along, across = (out[:, 0], out[:, 1]) if direction == "forward" else (out[:, 1], out[:, 0])
    assert np.mean(along) == pytest.approx(t, abs=5 * np.sqrt(_spread(model, a3 * t * t) / N))
    assert np.var(along) == pytest.approx(_spread(model, a3 * t * t), rel=RTOL)
    assert np.var(across) == pytest.approx(_spread(model, a5 * t * t), rel=RTOL)
    assert np.var(out[:, 2]) == pytest.approx(_spread(model, a2 * t * t), rel=RTOL)


@pytest.mark.parametrize("cls", [OmniMotionModel, OmniCorrectedMotionModel])
def test_omni_rotation_spread(cls):
    a1, a2, a3, a4, a5 = ALPHAS
    r = 0.7
    model = cls(alphas=ALPHAS)
    out = model.sample(_origin(), (0.0, 0.0, 0.0), (0.0, 0.0, r), np.random.default_rng(5))
    assert np.var(out[:, 2]) == pytest.approx(_spread(model, a4 * r * r), rel=RTOL)
    # translation (along x, bearing 0) and strafe (along y) both from a1 * r^2
    assert np.var(out[:, 0]) == pytest.approx(_spread(model, a1 * r * r), rel=RTOL)
    assert np.var(out[:, 1]) == pytest.approx(_spread(model, a1 * r * r), rel=RTOL)


@pytest.mark.parametrize("name", ["diff", "omni", "diff-corrected", "omni-corrected"])
def test_motion_is_relative_to_each_particle(name):
    """A forward step in odom moves a particle facing +y along +y; zero alphas: no noise."""
    model = make_motion_model(name, (0.0,) * 5)
    poses = np.array([[1.0, 1.0, np.pi / 2], [0.0, 0.0, np.pi]])
    out = model.sample(poses, (2.0, 3.0, 0.4), (2.0 + 0.3 * np.cos(0.4), 3.0 + 0.3 * np.sin(0.4),
                                                0.5), np.random.default_rng(6))
    np.testing.assert_allclose(out[0], [1.0, 1.3, np.pi / 2 + 0.1], atol=1e-12)
    np.testing.assert_allclose(out[1], [-0.3, 0.0, -np.pi + 0.1], atol=1e-12)


def test_headings_wrapped():
    model = OmniCorrectedMotionModel(alphas=ALPHAS)
    poses = np.tile([0.0, 0.0, 3.1], (1000, 1))
    out = model.sample(poses, (0, 0, 0), (0.0, 0.0, 0.5), np.random.default_rng(7))
    assert np.all(out[:, 2] >= -np.pi) and np.all(out[:, 2] < np.pi)


def test_unknown_model_type():
    with pytest.raises(ValueError, match="odom_model_type"):
        make_motion_model("tricycle", ALPHAS)
