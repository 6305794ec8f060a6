"""base_local_planner's heading_scoring as a critic."""
from __future__ import annotations

import numpy as np

from omni_common.se2 import wrap_angle

from ...costmap.costs import INSCRIBED_INFLATED_OBSTACLE
from .base import TrajectoryCritic

UNSEEN = 1e3  # [rad] the cost when no plan pose is in sight (ROS: DBL_MAX)
MAX_TARGETS = 40  # plan poses tried, spread evenly over the plan in the window


class HeadingCritic(TrajectoryCritic):
    """|angle| [rad] between a trajectory's scored pose's heading and the direction to the
    farthest plan pose in clear sight of it (no cell on the line inscribed, lethal or
    unknown). TrajectoryPlannerROS adds it with weight 0.3 when heading_scoring is true."""

    name = "Heading"

    def score(self, trajs, alive):
        cm, plan = self.ctx.costmap, self.ctx.plan
        ends = trajs.ends
        out = np.full(len(ends), UNSEEN)
        if len(plan) == 0:
            return out
        idx = np.unique(np.linspace(0, len(plan) - 1, min(len(plan), MAX_TARGETS)).astype(int))
        mx, my, inside = cm.world_to_map(plan[idx, 0], plan[idx, 1])
        gx, gy = cm.map_to_world(mx[inside], my[inside])  # cell centres, as ROS
        if gx.size == 0:
            return out
        dx = gx[None, :] - ends[:, 0:1]
        dy = gy[None, :] - ends[:, 1:2]
        n = int(np.ceil(2.0 * np.hypot(dx, dy).max() / cm.resolution)) + 1  # half cells
        t = np.linspace(0.0, 1.0, n)[None, None, :]
        cost = cm.cost_at(ends[:, 0:1, None] + t * dx[..., None],
                          ends[:, 1:2, None] + t * dy[..., None])
        seen = np.all(cost < INSCRIBED_INFLATED_OBSTACLE, axis=2)  # (N, M)
        last = seen.shape[1] - 1 - np.argmax(seen[:, ::-1], axis=1)
        rows = np.nonzero(seen.any(axis=1))[0]
        target = np.arctan2(dy[rows, last[rows]], dx[rows, last[rows]])
        out[rows] = np.abs(wrap_angle(target - ends[rows, 2]))
        return out
