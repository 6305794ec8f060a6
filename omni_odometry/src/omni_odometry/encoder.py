"""Body motion from rim joint positions: position deltas, free of wraps, through the FK.

Joint positions [rad] come in the URDF joint order and sign of :class:`JointMapping`; the
displacement is the forward kinematics (pseudo-inverse) of the deltas, so a dropped message
loses nothing: the next delta covers the gap.
"""
from __future__ import annotations

import numpy as np

from omni_common.se2 import wrap_angle
from omni_kinematics.kinematics import JointMapping, OmniKinematics

TWO_PI = 2.0 * np.pi


def joint_deltas(q_prev, q, dt: float, v_prev=None, v=None) -> np.ndarray:
    """Joint position change [rad] from q_prev to q, whether the positions wrap or not.

    Continuous joints may be reported unbounded or wrapped to (-pi, pi]. With velocities, the
    delta is the raw difference shifted by the multiple of 2 pi nearest to the mean velocity
    times ``dt`` (right even across gaps longer than half a turn); without them, the raw
    difference when it is under half a turn, else the shortest rotation.
    """
    d = np.asarray(q, dtype=float) - np.asarray(q_prev, dtype=float)
    if v is not None and v_prev is not None:
        expected = 0.5 * (np.asarray(v, dtype=float) + np.asarray(v_prev, dtype=float)) * dt
        return d + TWO_PI * np.round((expected - d) / TWO_PI)
    return np.where(np.abs(d) <= np.pi, d, wrap_angle(d))


class EncoderOdometry:
    """Turns successive joint samples into body-frame displacements (dx [m], dy [m], dth [rad]).

    ``slip`` (the report's k_slip) scales the translation; the rotation is not scaled. A step
    whose joints would have turned faster than ``max_joint_speed`` [rad/s] is an encoder fault
    (a controller restart, a corrupt sample), not motion: it is not integrated, the new
    positions become the reference and ``jump`` holds that speed until the next good step.
    """

    def __init__(self, kinematics: OmniKinematics, mapping: JointMapping, slip: float = 1.0,
                 max_joint_speed: float = float('inf')):
        self.kinematics = kinematics
        self.mapping = mapping
        self.slip = float(slip)
        self.max_joint_speed = float(max_joint_speed)
        self.reset()

    def reset(self) -> None:
        self._t = None
        self._q = None
        self._v = None
        self.jump = None

    def update(self, t: float, q, v=None):
        """Feed a sample (stamp [s], joint positions, optional velocities, joint order).

        Returns ``(dt, displacement)`` since the previous sample, or None for the first sample
        or a stamp that is not newer than the previous one.
        """
        q = np.asarray(q, dtype=float)
        v = None if v is None else np.asarray(v, dtype=float)
        if self._t is None or t <= self._t:
            if self._t is None:
                self._t, self._q, self._v = t, q, v
            return None
        dt = t - self._t
        dq = joint_deltas(self._q, q, dt, self._v, v)
        self._t, self._q, self._v = t, q, v
        speed = float(np.max(np.abs(dq))) / dt
        if not speed <= self.max_joint_speed:
            self.jump = speed
            return None
        self.jump = None
        return dt, self.displacement(dq)

    def displacement(self, dq) -> np.ndarray:
        """Body displacement (dx, dy, dth) for joint position deltas [rad] in joint order."""
        d = self.kinematics.forward(self.mapping.from_joints(dq))
        return np.array([self.slip * d[0], self.slip * d[1], d[2]])
