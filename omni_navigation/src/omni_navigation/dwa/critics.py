"""Trajectory critics of the DWA planner, cheapest rejecter first.

Each critic has ``prepare(ctx)`` (once per control cycle) and ``score(trajs, alive)``: an (N,)
array of costs for the trajectories, negative to reject one; only rows with ``alive`` True need
real values. The planner adds ``scale * score`` over the critics and keeps the least.
Scales follow dwa_local_planner: path/alignment ``resolution * path_distance_bias``,
goal/goal-front ``resolution * goal_distance_bias``, obstacle ``occdist_scale``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..costmap.costs import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION
from ..costmap.footprint import perimeter_points
from ..costmap.grid import Costmap2D
from ..planner.search import geodesic_distance
from .trajectories import Trajectories


@dataclass
class ScoringContext:
    """What the critics see in one control cycle (all in the local costmap's frame)."""

    costmap: Costmap2D
    footprint: np.ndarray  # (n, 2) polygon [m] in the robot frame
    circumscribed_cost: int  # inflation cost at the circumscribed radius
    robot_pose: np.ndarray  # (3,)
    plan: np.ndarray  # (n, 3) the global plan within the local costmap
    local_goal: np.ndarray  # (2,) last plan point inside the local costmap
    goal: np.ndarray  # (3,) the final goal of the global plan
    forward_point_distance: float = 0.0
    extras: dict = field(default_factory=dict)


def forward_points(poses: np.ndarray, distance: float) -> np.ndarray:
    """Points ``distance`` [m] ahead of poses (..., 3) along their heading -> (..., 2)."""
    return np.stack([poses[..., 0] + distance * np.cos(poses[..., 2]),
                     poses[..., 1] + distance * np.sin(poses[..., 2])], axis=-1)


class Critic:
    name = "critic"

    def __init__(self, scale: float = 1.0):
        self.scale = scale

    def prepare(self, ctx: ScoringContext) -> None:
        self.ctx = ctx

    def score(self, trajs: Trajectories, alive: np.ndarray) -> np.ndarray:
        raise NotImplementedError


# --- oscillation ---------------------------------------------------------------------------
class OscillationCritic(Critic):
    """base_local_planner's OscillationCostFunction: no direction reversals until the robot
    has moved oscillation_reset_dist [m] or turned oscillation_reset_angle [rad]."""

    name = "oscillation"

    def __init__(self, reset_dist: float, reset_angle: float, min_vel_trans: float):
        super().__init__(1.0)
        self.reset_dist, self.reset_angle = reset_dist, reset_angle
        self.min_vel_trans = min_vel_trans
        self.reset()

    def reset(self) -> None:
        self.only = np.zeros((3, 2), dtype=bool)  # axis (x, y, th) x (pos only, neg only)
        self.moving = np.zeros((3, 2), dtype=bool)  # last sign seen per axis
        self.stationary_pose = None

    def score(self, trajs, alive):
        v = trajs.twists
        bad = np.zeros(len(v), dtype=bool)
        for axis in range(3):
            bad |= (self.only[axis, 0] & (v[:, axis] < 0.0)) | (self.only[axis, 1] &
                                                                 (v[:, axis] > 0.0))
        return np.where(bad, -5.0, 0.0)

    def update(self, pose, twist) -> None:
        """After a command: set flags on reversals, reset them once the robot moved away."""
        axes = [0] if abs(twist[0]) > self.min_vel_trans else [0, 1, 2]
        flag_set = False
        for axis in axes:
            for sign, col in ((1.0, 0), (-1.0, 1)):
                if sign * twist[axis] > 0.0:
                    if self.moving[axis, 1 - col]:
                        self.only[axis, col] = True
                        flag_set = True
                    self.moving[axis, 1 - col] = False
                    self.moving[axis, col] = True
        if flag_set or self.stationary_pose is None:
            self.stationary_pose = np.array(pose, dtype=float)
        if self.only.any():
            d = np.hypot(pose[0] - self.stationary_pose[0], pose[1] - self.stationary_pose[1])
            dth = abs((pose[2] - self.stationary_pose[2] + np.pi) % (2 * np.pi) - np.pi)
            if d > self.reset_dist or dth > self.reset_angle:
                self.only[:] = False
                self.moving[:] = False


# --- obstacles -----------------------------------------------------------------------------
class ObstacleFootprintCritic(Critic):
    """ObstacleCostFunction: rejects a trajectory whose (speed-scaled) footprint touches a
    lethal or unknown cell, or whose centre is in the inscribed zone, at any point up to
    sim_time + stop_time_buffer; its cost is the largest centre cost along the trajectory."""

    name = "obstacle"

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
            c, s = np.cos(p[:, 2:3]), np.sin(p[:, 2:3])
            wx = p[:, 0:1] + c * fp[..., 0] - s * fp[..., 1]
            wy = p[:, 1:2] + s * fp[..., 0] + c * fp[..., 1]
            edge = cm.cost_at(wx, wy, outside=NO_INFORMATION)
            hit = np.any((edge == LETHAL_OBSTACLE) | (edge == NO_INFORMATION), axis=1)
            reject[np.unique(rows[hit])] = True
        cost = centre[:, :trajs.poses.shape[1]].max(axis=1).astype(float)
        return np.where(reject, -1.0, cost)


# --- distances to the plan and the goal -----------------------------------------------------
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


class PathDistanceCritic(Critic):
    """Distance [cells] through free space from a trajectory's end to the nearest plan cell
    (MapGrid path_costs); with ``forward`` > 0, of the point that far ahead of the end
    (alignment_costs, switched off within ``forward`` of the goal)."""

    name = "path_dist"
    key = "path_distance_map"

    def __init__(self, scale, forward: float = 0.0):
        super().__init__(scale)
        self.forward = forward
        self.base_scale = scale

    def targets(self, ctx) -> np.ndarray:
        return ctx.plan[:, :2]

    def prepare(self, ctx):
        super().prepare(ctx)
        self.dist = distance_map(ctx, self.key, self.targets(ctx))
        if self.forward > 0.0 and self.name == "path_dist":
            d_goal = np.hypot(*(ctx.robot_pose[:2] - ctx.goal[:2]))
            self.scale = 0.0 if d_goal <= self.forward else self.base_scale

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

    name = "goal_dist"
    key = "goal_distance_map"

    def targets(self, ctx) -> np.ndarray:
        return np.asarray(ctx.local_goal[:2], dtype=float)[None]


# --- rotation ------------------------------------------------------------------------------
class TwirlingCritic(Critic):
    """|vth| [rad/s]: penalises spinning (twirling_scale, 0 = off)."""

    name = "twirling"

    def score(self, trajs, alive):
        return np.abs(trajs.twists[:, 2])
