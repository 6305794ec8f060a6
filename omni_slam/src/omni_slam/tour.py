"""A waypoint tour for a holonomic robot: the core of the ``tour`` node (no rospy).

The robot (pose x [m], y [m], yaw [rad] in the tour's frame) drives to each waypoint in turn with a
proportional velocity command, saturated at ``max_speed`` and rate-limited by ``max_accel``,
expressed in the body frame (vx, vy) since the omni drive moves sideways as well as forwards; the
heading is held at ``yaw`` of the waypoint if it gives one, else at the heading of the start.
A waypoint is passed within ``tolerance``; the tour is done at the last one.

Tour files are waypoint files (:mod:`omni_common.waypoints`) in the ``world`` frame, ``yaw_deg``
optional: ``frame_id: world`` and ``waypoints: [{x: .., y: .., yaw_deg: ..}, ...]``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from omni_common.params import Params, param
from omni_common.se2 import inverse_transform_points, wrap_angle
from omni_common.waypoints import Waypoint


@dataclass(frozen=True)
class TourParams(Params):
    max_speed: float = param(0.3, gt=0.0, unit="m/s", doc='fastest translation')
    max_accel: float = param(0.6, gt=0.0, unit="m/s^2", doc='largest acceleration')
    max_turn: float = param(0.6, gt=0.0, unit="rad/s", doc='fastest turn')
    k_pos: float = param(1.2, gt=0.0, unit="1/s", doc='position gain')
    k_yaw: float = param(1.5, gt=0.0, unit="1/s", doc='heading gain')
    tolerance: float = param(0.12, gt=0.0, unit="m", doc='a waypoint is passed this close')
    final_tolerance: float = param(0.05, gt=0.0, unit="m",
                                   doc='the last waypoint is reached this close')


class TourController:
    def __init__(self, waypoints: list[Waypoint], params: TourParams | None = None):
        self.waypoints = list(waypoints)
        self.params = (params or TourParams()).validate()
        self.index = 0
        self.velocity = np.zeros(2)  # last world-frame velocity command [m/s]
        self.yaw_target: float | None = None

    @property
    def done(self) -> bool:
        return self.index >= len(self.waypoints)

    def command(self, pose, dt: float) -> tuple[float, float, float]:
        """Body twist (vx [m/s], vy [m/s], wz [rad/s]) for robot ``pose`` after ``dt`` [s]."""
        p = self.params
        x, y, yaw = (float(v) for v in pose)
        if self.yaw_target is None:
            self.yaw_target = yaw
        self.advance(x, y)
        if self.done:
            self.velocity[:] = 0.0
            return 0.0, 0.0, 0.0
        wp = self.waypoints[self.index]
        if wp.yaw is not None:
            self.yaw_target = wp.yaw
        err = np.array([wp.x - x, wp.y - y])
        want = p.k_pos * err
        speed = float(np.hypot(*want))
        if speed > p.max_speed:
            want *= p.max_speed / speed
        step = want - self.velocity
        max_step = p.max_accel * max(dt, 1e-3)
        norm = float(np.hypot(*step))
        if norm > max_step:
            step *= max_step / norm
        self.velocity = self.velocity + step
        vx, vy = inverse_transform_points((0.0, 0.0, yaw), self.velocity)  # world -> body
        wz = float(np.clip(p.k_yaw * wrap_angle(self.yaw_target - yaw), -p.max_turn, p.max_turn))
        return float(vx), float(vy), wz

    def advance(self, x: float, y: float) -> None:
        while not self.done:
            wp = self.waypoints[self.index]
            last = self.index == len(self.waypoints) - 1
            tol = self.params.final_tolerance if last else self.params.tolerance
            if math.hypot(wp.x - x, wp.y - y) > tol:
                return
            self.index += 1
