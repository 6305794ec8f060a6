"""base_local_planner's MapGridCostFunction as critics: distances to the plan and the goal."""
from __future__ import annotations

import numpy as np

from ...costmap.costs import INSCRIBED_INFLATED_OBSTACLE
from ...grid_search import geodesic_distance
from .base import ScoringContext, TrajectoryCritic, forward_points


def distance_map(ctx: ScoringContext, key: str, points: np.ndarray) -> np.ndarray:
    """Geodesic distance [cells] through the free cells of the local costmap from the cells
    under ``points`` (MapGrid's wavefront), cached in the context under ``key``."""
    if key not in ctx.extras:
        cm = ctx.costmap
        seeds = np.zeros(cm.data.shape, dtype=bool)
        mx, my, inside = cm.world_to_map(points[:, 0], points[:, 1])
        seeds[my[inside], mx[inside]] = True
        blocked = cm.data >= INSCRIBED_INFLATED_OBSTACLE
        ctx.extras[key] = geodesic_distance(blocked, seeds)
    return ctx.extras[key]


class PathDistanceCritic(TrajectoryCritic):
    """Distance [cells] through free space from a trajectory's end to the nearest plan cell
    (MapGrid path_costs; an end that cannot reach the plan rejects). With ``forward`` > 0 it
    scores the point that far ahead of the end instead, and never rejects (alignment_costs);
    ``off_near_goal`` turns it off within ``forward`` of the goal, where keeping the nose on the
    path destabilises the approach (dwa_local_planner's alignment critic).

    ``per_meter``: the weight is scale x resolution, so the scale prices metres
    (dwa_local_planner always; TrajectoryPlannerROS with meter_scoring), else cells."""

    names = ("PathDist", "PathAlign")  # without, with a forward point
    key = "path_distance_map"
    field = "path_cost"  # its cost_cloud column (alignment is not in dwa_local_planner's)

    def __init__(self, scale, forward: float = 0.0, off_near_goal: bool = False,
                 per_meter: bool = True):
        super().__init__(scale)
        self.forward = forward
        self.off_near_goal = off_near_goal
        self.per_meter = per_meter
        self.name = self.names[forward > 0.0]
        self.cloud_field = self.field if forward <= 0.0 else None

    def weight(self, ctx):
        if self.off_near_goal and \
                np.hypot(*(ctx.robot_pose[:2] - ctx.goal[:2])) <= self.forward:
            return 0.0
        return self.scale * (ctx.costmap.resolution if self.per_meter else 1.0)

    def targets(self, ctx) -> np.ndarray:
        return ctx.plan[:, :2]

    def prepare(self, ctx):
        super().prepare(ctx)
        self.dist = distance_map(ctx, self.key, self.targets(ctx))

    def score(self, trajs, alive):
        pts = forward_points(trajs.ends, self.forward)
        mx, my, inside = self.ctx.costmap.world_to_map(pts[:, 0], pts[:, 1])
        out = np.full(len(pts), -1.0)
        out[inside] = self.dist[my[inside], mx[inside]]
        out[~np.isfinite(out)] = -1.0
        if self.forward > 0.0:  # alignment and goal-front do not reject (ROS)
            out[out < 0] = 0.0
        return out


class GoalDistanceCritic(PathDistanceCritic):
    """Distance [cells] through free space from a trajectory's end (or its forward point) to
    the local goal, the last plan pose inside the local costmap (MapGrid goal_costs)."""

    names = ("GoalDist", "GoalAlign")
    key = "goal_distance_map"
    field = "goal_cost"

    def targets(self, ctx) -> np.ndarray:
        return np.asarray(ctx.local_goal[:2], dtype=float)[None]


class GoalAttractionCritic(TrajectoryCritic):
    """Squared straight-line distance [m^2] from a trajectory's end to the final goal
    (TrajectoryPlannerROS's simple_attractor, in place of the plan's distance maps)."""

    name = "GoalAttraction"

    def score(self, trajs, alive):
        d = trajs.ends[:, :2] - np.asarray(self.ctx.goal[:2])[None]
        return np.sum(d * d, axis=1)
