"""Ours: keeping clear of where moving obstacles will be (not in ROS's DWA).

The critic tracks the small clusters of the local costmap's observations (:mod:`..tracking`)
and moves each moving one along its velocity over the trajectory's times.

- A trajectory's clearance is the least distance, over its poses (not the robot's pose now:
  a robot already too near a body must still tell the ways out apart) and the moving bodies,
  between the robot's circumscribed circle at the pose and the body's circle where the body
  will be at that time. After the trajectory's sim_time the robot is taken to stand at its
  last pose, up to ``horizon`` [s]: a robot backing away from a faster walker only puts the
  meeting off; one that steps aside stays clear. A body's circle grows by ``SPREAD`` [m/s]
  times the time ahead (at most ``SPREAD_MAX`` [m]): a person may turn, and the tracked
  velocity follows a turn some 0.3 s late.
- Cost ``max(0, wanted - clearance) / wanted``: 0 when clear, 1 at touching (``wanted`` is
  moving_obstacle_clearance).
- A trajectory whose clearance is negative (it would meet the body) is rejected, unless every
  trajectory still alive would. Then each costs ``1 + MEET_COST * (how soon + depth)``: how
  soon the circles (grown) first meet, as a share of the horizon (1 now, 0 at its end), and
  the depth [m] of the circles' (not grown) deepest overlap. So the robot still gets out of
  the way as best it can within the dynamic window (later, and less deep), and the next
  cycle's window reaches further. (An overlap integrated over time would favour meeting a
  walker head-on at speed: the pass is shorter.)
"""
from __future__ import annotations

import numpy as np

from ..tracking import ObstacleTracker
from .base import TrajectoryCritic

HOLD_STEP = 0.2  # [s] between the checks of the robot standing at a trajectory's end
SPREAD, SPREAD_MAX = 0.4, 0.6  # [m/s], [m] growth of a body's circle with the time ahead
MEET_COST = 20.0  # of a meeting trajectory, per horizon of earliness and per metre of depth


class MovingObstacleCritic(TrajectoryCritic):
    name = "MovingObstacle"

    def __init__(self, scale: float, clearance: float, min_speed: float, max_size: float,
                 sim_time: float, horizon: float):
        super().__init__(scale)
        self.clearance = max(float(clearance), 1e-3)
        self.sim_time = float(sim_time)
        self.horizon = max(float(horizon), self.sim_time)
        self.tracker = ObstacleTracker(max_size=max_size, min_speed=min_speed)
        self.bodies = []

    def reset(self) -> None:
        """A new goal keeps the tracks: the bodies do not stop moving."""

    def prepare(self, ctx):
        super().prepare(ctx)
        for stamp, points in ctx.observations:
            self.tracker.update(points, stamp, ctx.on_static)
        self.bodies = self.tracker.moving()
        fp = np.asarray(ctx.footprint, dtype=float)
        self.robot_radius = float(np.hypot(fp[:, 0], fp[:, 1]).max()) if len(fp) else 0.0

    def score(self, trajs, alive):
        n, steps = trajs.poses.shape[:2]
        cost = np.zeros(n)
        if not self.bodies or n == 0:
            return cost
        now = self.ctx.now if self.ctx.now is not None else max(b.stamp for b in self.bodies)
        held = int(np.ceil((self.horizon - self.sim_time) / HOLD_STEP))
        rel = np.concatenate([self.sim_time * np.arange(1, steps + 1) / steps,
                              self.sim_time + HOLD_STEP * np.arange(1, held + 1)])
        times = now + rel  # the trajectory's poses, then the robot standing at its end
        xy = np.concatenate([trajs.poses[..., :2],
                             np.repeat(trajs.poses[:, -1:, :2], held, axis=1)], axis=1)
        touch = np.full(xy.shape[:2], np.inf)  # gap between the circles [m], (n, T)
        for body in self.bodies:
            centres = body.at(times)  # (T, 2)
            d = np.hypot(*(xy - centres[None]).transpose(2, 0, 1))
            touch = np.minimum(touch, d - body.radius - self.robot_radius)
        gap = touch - np.minimum(SPREAD * rel, SPREAD_MAX)  # to the grown circles
        least = gap.min(axis=1)
        cost = np.maximum(0.0, self.clearance - least) / self.clearance
        meets = least < 0.0
        if not meets.any():
            return cost
        if np.any(alive & ~meets):
            return np.where(meets, -1.0, cost)
        soon = 1.0 - rel[np.argmax(gap < 0.0, axis=1)] / rel[-1]
        depth = np.maximum(-touch.min(axis=1), 0.0)
        return 1.0 + MEET_COST * (soon + depth)
