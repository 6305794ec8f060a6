"""A speed limit near unknown space: the robot drives no faster than the lidar can vouch for.

Cells of the local costmap that no scan has seen yet (NO_INFORMATION, when its obstacle layer
tracks unknown space) may hide anything. Where a trajectory ends (its last collision-checked
pose, sim_time + stop_time_buffer ahead), the gap between the robot's circumscribed circle and
the nearest unknown cell sets the fastest translation allowed:

    v_max(gap) = max_vel_unknown + (max_vel_trans - max_vel_unknown) * min(1, gap / slowdown)

so the robot comes up to unknown space at ``max_vel_unknown`` and reaches full speed only
``unknown_slowdown_dist`` away from it. Faster trajectories are rejected; if that would reject
every one still alive, the slowest of them pass (the robot brakes as hard as the dynamic window
lets it). A costmap without unknown cells sets no limit. Not in ROS's DWAPlannerROS: list
``UnknownSpeed`` in ``~DWAPlannerROS/critics`` to use it.
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt

from ...costmap.costs import NO_INFORMATION
from .base import TrajectoryCritic

EPS = 1e-6  # [m/s]


class UnknownSpeedCritic(TrajectoryCritic):
    name = "UnknownSpeed"
    always = True

    def __init__(self, max_vel_unknown: float, slowdown: float, max_vel_trans: float):
        super().__init__(1.0)
        self.v_unknown = min(max_vel_unknown, max_vel_trans)
        self.slowdown = slowdown
        self.v_max = max_vel_trans

    def prepare(self, ctx):
        super().prepare(ctx)
        unknown = ctx.costmap.data == NO_INFORMATION
        self.dist = None
        if unknown.any():
            key = "unknown_distance"
            if key not in ctx.extras:
                ctx.extras[key] = distance_transform_edt(~unknown) * ctx.costmap.resolution
            self.dist = ctx.extras[key]
        fp = np.asarray(ctx.footprint, dtype=float).reshape(-1, 2)
        self.radius = float(np.max(np.hypot(fp[:, 0], fp[:, 1]))) if len(fp) else 0.0

    def limit(self, gap) -> np.ndarray:
        """Fastest translation [m/s] allowed at a gap [m] to unknown space."""
        ramp = 1.0 if self.slowdown <= 0.0 else np.clip(np.asarray(gap) / self.slowdown, 0, 1)
        return self.v_unknown + (self.v_max - self.v_unknown) * ramp

    def score(self, trajs, alive):
        n = len(trajs.twists)
        if self.dist is None:
            return np.zeros(n)
        end = trajs.check_poses[:, -1, :]
        mx, my, inside = self.ctx.costmap.world_to_map(end[:, 0], end[:, 1])
        d = np.zeros(n)  # off the window: as if unknown
        d[inside] = self.dist[my[inside], mx[inside]]
        speed = np.hypot(trajs.twists[:, 0], trajs.twists[:, 1])
        ok = speed <= self.limit(np.maximum(d - self.radius, 0.0)) + EPS
        if not np.any(ok & alive) and np.any(alive):
            ok = speed <= speed[alive].min() + EPS
        return np.where(ok, 0.0, -1.0)
