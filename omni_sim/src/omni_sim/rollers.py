"""Roller joint angles of the omni wheels, from the contact kinematics (no pybullet, no rospy).

The rollers are lumped into the rims for the physics (see :mod:`omni_sim.robot_model`); for
joint_states they are animated instead: on each wheel the roller that touches the ground (the one
whose direction from the rim's centre is nearest "down") spins at the slip speed along the axle
over the roller radius, the others keep their angle. Units SI (m, s, rad).
"""
from __future__ import annotations

import numpy as np

from omni_common.se2 import wrap_angle
from omni_sim.rigid3d import cross

ROLLER_RADIUS = 0.010                # [m] roller radius at its middle (URDF r_roller)


class RollerModel:
    """The rollers of ``wheels`` (rim joints, base_link frame) and ``rollers`` (per wheel, its
    roller joints in the rim frame; every wheel the same number)."""

    def __init__(self, wheels, rollers):
        n_rollers = len(rollers[0])
        if any(len(rs) != n_rollers for rs in rollers):
            raise ValueError('every wheel needs the same number of *_roller_* joints')
        self.positions = np.zeros((len(wheels), n_rollers))      # [rad]
        self.velocities = np.zeros((len(wheels), n_rollers))     # [rad/s]
        self._time = 0.0                                         # sim time [s] of the update
        self._wheel_pos_base = np.array([w.origin[:3, 3] for w in wheels])
        self._wheel_axle_base = np.array([w.origin[:3, :3] @ w.axis for w in wheels])
        # Direction of "down" (base -z) in each rim joint frame, for the roller in contact.
        down = np.array([w.origin[:3, :3].T @ [0.0, 0.0, -1.0] for w in wheels])
        self._down_angle = np.arctan2(down[:, 1], down[:, 0])
        self._roller_phi = np.array([[np.arctan2(r.origin[1, 3], r.origin[0, 3]) for r in rs]
                                     for rs in rollers]) if rollers[0] else None

    def reset(self, time_back: bool) -> None:
        """Stop every roller (angles kept); with ``time_back``, sim time starts again from 0."""
        if time_back:
            self._time = 0.0
        self.velocities[:] = 0.0

    def update(self, time: float, rim_angles, rot, v, w) -> None:
        """Integrate up to ``time`` [s] with the rim angles [rad] and base_link's rotation
        ``rot`` (world <- base_link) and velocities ``v`` [m/s], ``w`` [rad/s] in the world."""
        dt = time - self._time
        self._time = time
        if self._roller_phi is None:
            return
        centres = self._wheel_pos_base @ rot.T
        v_wheel = v + cross(w, centres)                       # (W, 3) world
        axial = np.einsum('wk,wk->w', v_wheel, self._wheel_axle_base @ rot.T)
        off = wrap_angle(rim_angles[:, None] + self._roller_phi - self._down_angle[:, None])
        k = np.argmin(np.abs(off), axis=1)
        self.velocities[:] = 0.0
        self.velocities[np.arange(len(self.velocities)), k] = axial / ROLLER_RADIUS
        self.positions += self.velocities * dt
