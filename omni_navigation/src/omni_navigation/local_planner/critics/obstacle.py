"""base_local_planner's ObstacleCostFunction as a critic."""
from __future__ import annotations

import numpy as np

from omni_common.se2 import transform_points

from ...costmap.costs import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION
from ...costmap.footprint import perimeter_points
from .base import TrajectoryCritic


class ObstacleFootprintCritic(TrajectoryCritic):
    """Rejects a trajectory whose (speed-scaled) footprint touches a lethal or unknown cell, or
    whose centre is in the inscribed zone, at any point up to sim_time + stop_time_buffer; its
    cost is the largest centre cost along the trajectory."""

    name = "ObstacleFootprint"
    always = True
    cloud_field = "occ_cost"

    def __init__(self, scale, max_vel_trans, scaling_speed, max_scaling_factor):
        super().__init__(scale)
        self.max_vel_trans = max_vel_trans
        self.scaling_speed, self.max_scaling_factor = scaling_speed, max_scaling_factor

    def footprint_scale(self, vmag: np.ndarray) -> np.ndarray:
        span = max(self.max_vel_trans - self.scaling_speed, 1e-9)
        ratio = np.clip((vmag - self.scaling_speed) / span, 0.0, 1.0)
        return np.where(vmag > self.scaling_speed, 1.0 + self.max_scaling_factor * ratio, 1.0)

    def prepare(self, ctx):
        super().prepare(ctx)
        self.perimeter = perimeter_points(ctx.footprint, ctx.costmap.resolution)

    def score(self, trajs, alive):
        cm = self.ctx.costmap
        poses = trajs.check_poses
        centre = cm.cost_at(poses[..., 0], poses[..., 1], outside=NO_INFORMATION)
        reject = np.any((centre >= INSCRIBED_INFLATED_OBSTACLE), axis=1) | ~alive
        near = (centre >= self.ctx.circumscribed_cost) & ~reject[:, None]
        rows, cols = np.nonzero(near)
        if rows.size:
            p = poses[rows, cols]
            scale = self.footprint_scale(np.hypot(trajs.twists[rows, 0], trajs.twists[rows, 1]))
            fp = self.perimeter[None] * scale[:, None, None]
            w = transform_points(p[:, None, :], fp)
            edge = cm.cost_at(w[..., 0], w[..., 1], outside=NO_INFORMATION)
            hit = np.any((edge == LETHAL_OBSTACLE) | (edge == NO_INFORMATION), axis=1)
            reject[np.unique(rows[hit])] = True
        cost = centre[:, :trajs.poses.shape[1]].max(axis=1).astype(float)
        return np.where(reject, -1.0, cost)
