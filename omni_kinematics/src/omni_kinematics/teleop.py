"""Keyboard teleoperation of the holonomic base, without ROS: the key table and its state.

The layout is teleop_twist_keyboard's (holonomic mode on the shifted keys)::

    Moving around:            Holonomic (hold shift):
       u    i    o               U    I    O
       j    k    l               J    K    L
       m    ,    .               M    <    >

    i / ,  forward / back         j / l   rotate left / right
    u o    forward + rotate       m .     back + rotate
    I / <  forward / back         J / L   strafe left / right
    U O M >  diagonals            k, K, space: stop (any other key stops too)
    q / z  all speeds +- 10 %     w / x   linear +- 10 %     e / c   angular +- 10 %

Each motion key gives unit factors (x, y, yaw) that multiply the current linear speed [m/s] and
turn rate [rad/s].
"""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, param

# key -> (forward, left, yaw) unit factors
MOVE_BINDINGS: dict[str, tuple[int, int, int]] = {
    'i': (1, 0, 0), 'o': (1, 0, -1), 'j': (0, 0, 1), 'l': (0, 0, -1),
    'u': (1, 0, 1), ',': (-1, 0, 0), '.': (-1, 0, 1), 'm': (-1, 0, -1),
    'I': (1, 0, 0), 'O': (1, -1, 0), 'J': (0, 1, 0), 'L': (0, -1, 0),
    'U': (1, 1, 0), '<': (-1, 0, 0), '>': (-1, -1, 0), 'M': (-1, 1, 0),
}
# key -> (linear factor, angular factor)
SPEED_BINDINGS: dict[str, tuple[float, float]] = {
    'q': (1.1, 1.1), 'z': (0.9, 0.9), 'w': (1.1, 1.0), 'x': (0.9, 1.0),
    'e': (1.0, 1.1), 'c': (1.0, 0.9),
}
STOP_KEYS = frozenset('kK ')

LAYOUT = __doc__.split('::', 1)[1].split('\nEach motion key')[0].rstrip()


@dataclass(frozen=True)
class TeleopParams(Params):
    """Parameters of the teleop_keyboard node (``~name``)."""

    speed: float = param(0.3, gt=0.0, unit='m/s', doc='initial linear speed (<= max_speed)')
    turn: float = param(1.0, gt=0.0, unit='rad/s', doc='initial turn rate (<= max_turn)')
    max_speed: float = param(1.0, gt=0.0, le=10.0, unit='m/s', doc='cap of the speed keys')
    max_turn: float = param(4.0, gt=0.0, le=20.0, unit='rad/s', doc='cap of the turn keys')
    rate: float = param(10.0, gt=1.0, le=100.0, unit='Hz', doc='/cmd_vel publish rate')
    # wall time without a key before stopping; longer than X's 660 ms auto-repeat delay of a
    # held key; 0 = never
    key_timeout: float = param(0.7, ge=0.0, le=60.0, unit='s',
                              doc='stop when no key came for this long (0: never)')

    def rules(self):
        yield self.speed <= self.max_speed, 'speed', f'<= max_speed ({self.max_speed}) [m/s]'
        yield self.turn <= self.max_turn, 'turn', f'<= max_turn ({self.max_turn}) [rad/s]'


def twist_for_key(key: str, speed: float, turn: float):
    """(vx [m/s], vy [m/s], wz [rad/s]) for a motion or stop key, None for any other key."""
    if key in STOP_KEYS:
        return 0.0, 0.0, 0.0
    if key not in MOVE_BINDINGS:
        return None
    fx, fy, fyaw = MOVE_BINDINGS[key]
    return fx * speed, fy * speed, fyaw * turn


def speeds_for_key(key: str, speed: float, turn: float, max_speed: float, max_turn: float):
    """New (speed, turn) for a speed key (capped at the maxima), None for any other key."""
    if key not in SPEED_BINDINGS:
        return None
    fs, ft = SPEED_BINDINGS[key]
    return min(speed * fs, max_speed), min(turn * ft, max_turn)


class TeleopState:
    """The current speeds, the motion key held and the twist to publish.

    ``handle_key`` returns True when the speeds changed (the caller prints them). A motion keeps
    its direction when the speeds change, as in teleop_twist_keyboard.
    """

    def __init__(self, params: TeleopParams):
        self.params = params
        self.speed = params.speed
        self.turn = params.turn
        self.factors = (0, 0, 0)
        self.last_key_time: float | None = None

    def handle_key(self, key: str, now: float) -> bool:
        self.last_key_time = now
        speeds = speeds_for_key(key, self.speed, self.turn,
                                self.params.max_speed, self.params.max_turn)
        if speeds is not None:
            self.speed, self.turn = speeds
            return True
        self.factors = MOVE_BINDINGS.get(key, (0, 0, 0))
        return False

    def twist(self, now: float) -> tuple[float, float, float]:
        """The twist to publish at ``now`` [s]: zero once ``key_timeout`` passed without a key."""
        timeout = self.params.key_timeout
        if timeout > 0.0 and (self.last_key_time is None or now - self.last_key_time > timeout):
            self.factors = (0, 0, 0)
        fx, fy, fyaw = self.factors
        return fx * self.speed, fy * self.speed, fyaw * self.turn
