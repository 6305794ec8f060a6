"""base_local_planner's MapGridCostFunction as critics: distances to the plan and the goal.

Each critic scores the last pose of a trajectory (or the point ``forward`` [m] ahead of it) by
a wavefront distance [cells] to its targets. The plain ones (PathDist, GoalDist) reject a point
off the local costmap or with no free way to the targets. The forward ones (PathAlign, GoalAlign;
dwa_local_planner's alignment and goal-front costs, which do not stop on failure) reject only a
point off the costmap; an unreachable one costs what MapGrid gives it: the number of cells of
the costmap (+1 when the cell itself is free), more than any reachable cell.

GoalAlign aims the forward point at the goal-front target: the local goal shifted ``forward``
beyond itself along the direction from the robot to it, so that the robot's end pose at the
goal, facing the way it came, scores 0 on both goal terms (dwa_local_planner's
front_global_plan). PathAlign is off once the robot is within ``forward`` x sqrt(cheat_factor)
of the local goal, where keeping the nose on the path destabilises the approach.
"""
from __future__ import annotations

import math

import numpy as np

from ...costmap.costs import INSCRIBED_INFLATED_OBSTACLE, NO_INFORMATION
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


def goal_front(ctx: ScoringContext, shift: float) -> np.ndarray:
    """(2,) [m] the goal-front target: the local goal moved ``shift`` [m] further along the
    direction from the robot to it; when that is off the costmap or on an unknown cell, the last
    point still on known cells of the plan's final leg, walked at the costmap's resolution from
    the pose before the local goal to the moved one (MapGrid's local goal of that plan)."""
    goal = np.asarray(ctx.local_goal[:2], dtype=float)
    heading = math.atan2(goal[1] - ctx.robot_pose[1], goal[0] - ctx.robot_pose[0])
    front = goal + shift * np.array([math.cos(heading), math.sin(heading)])
    start = ctx.plan[-2, :2] if len(ctx.plan) > 1 else front
    cm = ctx.costmap
    steps = max(1, math.ceil(float(np.hypot(*(front - start))) / cm.resolution))
    leg = start + np.linspace(0.0, 1.0, steps + 1)[:, None] * (front - start)
    known = cm.cost_at(leg[:, 0], leg[:, 1], outside=NO_INFORMATION) != NO_INFORMATION
    if known.all():
        return front
    return leg[int(np.argmin(known)) - 1] if known[0] else goal


class PathDistanceCritic(TrajectoryCritic):
    """Distance [cells] through free space from a trajectory's end to the nearest plan cell
    (MapGrid path_costs). With ``forward`` > 0 it scores the point that far ahead of the end
    instead (alignment_costs; see the module documentation for what rejects); ``off_near_goal``
    turns it off within ``forward`` x sqrt(``cheat_factor``) of the local goal.

    ``per_meter``: the weight is scale x resolution, so the scale prices metres
    (dwa_local_planner always; TrajectoryPlannerROS with meter_scoring), else cells."""

    names = ("PathDist", "PathAlign")  # without, with a forward point
    key = "path_distance_map"
    field = "path_cost"  # its cost_cloud column (alignment is not in dwa_local_planner's)

    def __init__(self, scale, forward: float = 0.0, off_near_goal: bool = False,
                 per_meter: bool = True, cheat_factor: float = 1.0):
        super().__init__(scale)
        self.forward = forward
        self.off_near_goal = off_near_goal
        self.cheat_factor = cheat_factor
        self.per_meter = per_meter
        self.name = self.names[forward > 0.0]
        self.cloud_field = self.field if forward <= 0.0 else None

    def weight(self, ctx):
        if self.off_near_goal:
            d = ctx.robot_pose[:2] - np.asarray(ctx.local_goal[:2])
            if float(d @ d) <= self.forward ** 2 * self.cheat_factor:
                return 0.0
        return self.scale * (ctx.costmap.resolution if self.per_meter else 1.0)

    def targets(self, ctx) -> np.ndarray:
        return ctx.plan[:, :2]

    def map_key(self) -> str:
        return self.key

    def prepare(self, ctx):
        super().prepare(ctx)
        self.dist = distance_map(ctx, self.map_key(), self.targets(ctx))

    def score(self, trajs, alive):
        pts = forward_points(trajs.ends, self.forward)
        cm = self.ctx.costmap
        mx, my, inside = cm.world_to_map(pts[:, 0], pts[:, 1])
        out = np.full(len(pts), -1.0)
        out[inside] = self.dist[my[inside], mx[inside]]
        lost = inside & ~np.isfinite(out)
        if self.forward > 0.0:  # MapGrid's costs of a blocked or unreachable cell
            blocked = cm.data[my[lost], mx[lost]] >= INSCRIBED_INFLATED_OBSTACLE
            out[lost] = cm.data.size + np.where(blocked, 0.0, 1.0)
        else:
            out[lost] = -1.0
        return out


class GoalDistanceCritic(PathDistanceCritic):
    """Distance [cells] through free space from a trajectory's end to the local goal, the last
    plan pose inside the local costmap (MapGrid goal_costs); with ``forward`` > 0, from the point
    that far ahead of the end to the goal-front target (goal_front_costs, :func:`goal_front`)."""

    names = ("GoalDist", "GoalAlign")
    key = "goal_distance_map"
    field = "goal_cost"

    def targets(self, ctx) -> np.ndarray:
        if self.forward > 0.0:
            return goal_front(ctx, self.forward)[None]
        return np.asarray(ctx.local_goal[:2], dtype=float)[None]

    def map_key(self) -> str:
        return "goal_front_distance_map" if self.forward > 0.0 else self.key


class GoalAttractionCritic(TrajectoryCritic):
    """Squared straight-line distance [m^2] from a trajectory's end to the final goal
    (TrajectoryPlannerROS's simple_attractor, in place of the plan's distance maps)."""

    name = "GoalAttraction"

    def score(self, trajs, alive):
        d = trajs.ends[:, :2] - np.asarray(self.ctx.goal[:2])[None]
        return np.sum(d * d, axis=1)
