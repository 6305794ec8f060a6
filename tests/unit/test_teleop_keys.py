"""teleop_keyboard's key table (teleop_twist_keyboard's holonomic layout) and its state."""
import math

import pytest

from omni_kinematics.teleop import (
    MOVE_BINDINGS,
    TeleopParams,
    TeleopState,
    speeds_for_key,
    twist_for_key,
)

S, T = 0.5, 2.0


@pytest.mark.parametrize('key, expected', [
    ('i', (S, 0, 0)), (',', (-S, 0, 0)), ('j', (0, 0, T)), ('l', (0, 0, -T)),
    ('u', (S, 0, T)), ('o', (S, 0, -T)), ('m', (-S, 0, -T)), ('.', (-S, 0, T)),
    ('I', (S, 0, 0)), ('<', (-S, 0, 0)), ('J', (0, S, 0)), ('L', (0, -S, 0)),
    ('U', (S, S, 0)), ('O', (S, -S, 0)), ('M', (-S, S, 0)), ('>', (-S, -S, 0)),
    ('k', (0, 0, 0)), ('K', (0, 0, 0)), (' ', (0, 0, 0)),
])
def test_twist_for_key(key, expected):
    assert twist_for_key(key, S, T) == pytest.approx(expected)


def test_other_keys_give_no_twist():
    for key in 'qzwxecaA1\x1b':
        assert twist_for_key(key, S, T) is None


def test_every_holonomic_direction_is_covered():
    """The eight shifted keys are the eight compass directions of translation, without yaw."""
    shifted = {MOVE_BINDINGS[k] for k in 'UIOJLM<>'}
    expected = {(int(round(math.cos(a))), int(round(math.sin(a))), 0)
                for a in [i * math.pi / 4 for i in range(8)]}
    assert shifted == expected


@pytest.mark.parametrize('key, expected', [
    ('q', (S * 1.1, T * 1.1)), ('z', (S * 0.9, T * 0.9)), ('w', (S * 1.1, T)),
    ('x', (S * 0.9, T)), ('e', (S, T * 1.1)), ('c', (S, T * 0.9)),
])
def test_speed_keys(key, expected):
    assert speeds_for_key(key, S, T, 10.0, 10.0) == pytest.approx(expected)
    assert speeds_for_key('i', S, T, 10.0, 10.0) is None


def test_speed_keys_capped():
    assert speeds_for_key('q', 0.95, 3.9, 1.0, 4.0) == pytest.approx((1.0, 4.0))


def test_state_motion_speed_change_and_timeout():
    state = TeleopState(TeleopParams(speed=0.5, turn=1.0, key_timeout=0.7))
    assert state.twist(0.0) == (0, 0, 0)
    assert not state.handle_key('U', 1.0)
    assert state.twist(1.5) == pytest.approx((0.5, 0.5, 0.0))
    assert state.handle_key('w', 1.6)                       # speed up keeps the direction
    assert state.twist(1.7) == pytest.approx((0.55, 0.55, 0.0))
    assert state.twist(2.4) == (0, 0, 0)                   # 0.8 s without a key
    state.handle_key('j', 3.0)
    state.handle_key('a', 3.1)                              # unbound key stops
    assert state.twist(3.2) == (0, 0, 0)


def test_state_without_timeout_keeps_moving():
    state = TeleopState(TeleopParams(key_timeout=0.0))
    state.handle_key('i', 0.0)
    assert state.twist(100.0) == pytest.approx((0.3, 0.0, 0.0))
    state.handle_key('k', 101.0)
    assert state.twist(101.0) == (0, 0, 0)


@pytest.mark.parametrize('kwargs, field', [({'speed': 2.0}, 'speed'), ({'turn': 0.0}, 'turn'),
                                           ({'rate': 0.0}, 'rate'), ({'key_timeout': -1.0},
                                                                     'key_timeout')])
def test_params_validate(kwargs, field):
    with pytest.raises(ValueError, match=field):
        TeleopParams(**kwargs).validate()
