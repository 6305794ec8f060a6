"""TrajectoryPlannerROS's core: base_local_planner's trajectory rollout (or DWA) controller.

It shares the roll-out, the critics and the goal handling with DWAPlannerROS
(``local_planner``) and differs in what it samples and how it chooses (base_local_planner's
TrajectoryPlanner::createTrajectories):

1. the cheapest valid ``forward`` trajectory (see ``sampling``), velocities ramping from the
   current ones at the acceleration limits over sim_time;
2. an in-place rotation replaces it when it costs no more (or the forward choice strafes),
   turns faster than one vtheta step, and its end, looked ``heading_lookahead`` ahead, is the
   nearest to the local goal (in the goal distance map) so far; a side is skipped once the
   robot turned that way twice without moving ``oscillation_reset_dist`` (stuck flags);
3. only if nothing above is valid: the holonomic strafes of ``y_vels``, by the same rule;
4. else back up at ``escape_vel`` and stay in escape mode (no forward samples) until the robot
   moved ``escape_reset_dist`` or turned ``escape_reset_theta``.

Cost of a trajectory: occdist_scale x the highest cell cost under it + path_distance_bias x the
path distance + goal_distance_bias x the goal distance of its last pose (in cells, or metres
with ``meter_scoring``), + 0.3 x the heading difference with ``heading_scoring`` (the distances
then taken at heading_scoring_timestep), or goal_distance_bias x the squared distance to the
goal with ``simple_attractor``. Two differences from ROS on purpose: the escape move must not
collide (ROS backs up even into an obstacle), and a stuck flag blocks the side it was set for
(ROS's rotation test checks the opposite side's flag).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import wrap_angle

from ..local_planner.critics import (
    GoalAttractionCritic,
    GoalDistanceCritic,
    HeadingCritic,
    ObstacleFootprintCritic,
    PathDistanceCritic,
    ScoringContext,
    distance_map,
    forward_points,
)
from ..local_planner.planner import LocalPlanner, LocalPlanResult, failure
from ..local_planner.trajectories import simulate
from .params import TrajectoryPlannerParams
from .sampling import Samples, sample

HEADING_WEIGHT = 0.3  # base_local_planner's fixed weight of heading_scoring


def make_critics(p: TrajectoryPlannerParams) -> list:
    """The cost functions of a TrajectoryPlannerROS with parameters ``p``, in scoring order."""
    critics = [ObstacleFootprintCritic(p.occdist_scale, p.max_vel_x, np.inf, 0.0)]
    if p.simple_attractor:
        return critics + [GoalAttractionCritic(p.goal_distance_bias)]
    critics += [PathDistanceCritic(p.path_distance_bias, per_meter=p.meter_scoring),
                GoalDistanceCritic(p.goal_distance_bias, per_meter=p.meter_scoring)]
    if p.heading_scoring:
        critics.append(HeadingCritic(HEADING_WEIGHT))
    return critics


@dataclass
class SideFlags:
    """base_local_planner's in-place oscillation flags for one motion (rotating, strafing)."""

    left: bool = False  # last chosen that way
    right: bool = False
    stuck_left: bool = False  # chosen that way twice in a row without moving away
    stuck_right: bool = False

    def chose(self, sign: float) -> None:
        if sign > 0:
            self.stuck_left |= self.left
            self.left = True
        elif sign < 0:
            self.stuck_right |= self.right
            self.right = True

    def blocked(self, sign: float) -> bool:
        return self.stuck_left if sign > 0 else self.stuck_right


class TrajectoryPlanner(LocalPlanner):
    goal_needs_stop = False  # TrajectoryPlannerROS is done once within both tolerances

    def __init__(self, params: TrajectoryPlannerParams | None = None):
        super().__init__(params or TrajectoryPlannerParams())
        self.on_reset()

    def build_critics(self, p: TrajectoryPlannerParams):
        return make_critics(p)

    def on_reset(self) -> None:
        self.rotating, self.strafing = SideFlags(), SideFlags()
        self.flag_pose = None  # where the robot was when it last chose a move without vx > 0
        self.escape_pose = None  # where escape mode began (None: not escaping)

    def reset(self) -> None:
        super().reset()
        self.on_reset()

    def in_place_limits(self, ang: float) -> tuple[float, float]:
        p = self.params
        return p.min_in_place_vel_theta, (p.max_vel_theta if ang > 0 else -p.min_vel_theta)

    def trajectories(self, ctx: ScoringContext, pose, vel, samples: Samples):
        p = self.params
        trajs = simulate(p, pose, vel, samples.twists, accelerate=True)
        if p.heading_scoring:
            t = np.arange(1, trajs.poses.shape[1] + 1) * p.sim_time / trajs.poses.shape[1]
            trajs.score_index = int(min(np.searchsorted(t, p.heading_scoring_timestep),
                                        len(t) - 1))
        return trajs

    def find_best(self, ctx: ScoringContext, pose, vel) -> LocalPlanResult:
        p = self.params
        goal_dist = float(np.hypot(*(ctx.local_goal[:2] - pose[:2])))
        samples = sample(p, vel, goal_dist, self.escape_pose is not None)
        trajs = self.trajectories(ctx, pose, vel, samples)
        scores = self.score(ctx, trajs)
        cost = np.where(scores.alive, scores.total, -1.0)
        best = self.choose(ctx, trajs, samples, cost)
        if best is None:
            best = int(samples.rows("escape")[0])
            if cost[best] < 0:
                return failure("no valid trajectory (forward, in-place, strafing and escape "
                               "moves all rejected)", trajs, cost, ctx)
            if self.escape_pose is None:
                self.escape_pose = np.array(pose, dtype=float)
        twist = samples.twists[best].copy()
        self.update_flags(pose, twist)
        self.debrief(pose, twist)
        return LocalPlanResult(True, twist, trajs.poses[best], "", trajs, cost, ctx)

    def choose(self, ctx, trajs, samples: Samples, cost: np.ndarray) -> int | None:
        """Index of the chosen trajectory (steps 1-3 of the module documentation) or None."""
        forward = samples.rows("forward")
        valid = forward[cost[forward] >= 0]
        best = int(valid[np.argmin(cost[valid])]) if valid.size else None
        ahead = self.lookahead_goal_distance(ctx, trajs)
        best, heading = self.prefer(samples, cost, ahead, best, np.inf, "rotate")
        if best is None and self.params.holonomic_robot:
            best, _ = self.prefer(samples, cost, ahead, None, heading, "strafe")
        return best

    def prefer(self, samples: Samples, cost, ahead, best, heading, group):
        """ROS's rule for in-place moves: walk ``group`` in order, taking a move that is valid,
        no dearer than the current choice (or the choice strafes, for rotations), heads
        nearer the goal than any taken so far, and is not on a stuck side."""
        rotate = group == "rotate"
        flags = self.rotating if rotate else self.strafing
        for i in samples.rows(group):
            sign = samples.nominal_vtheta[i] if rotate else samples.twists[i, 1]
            if cost[i] < 0 or (rotate and abs(sign) <= samples.dvtheta):
                continue
            if best is not None and cost[i] > cost[best] and \
                    not (rotate and samples.twists[best, 1] != 0.0):
                continue
            if ahead[i] < heading and not flags.blocked(sign):
                best, heading = int(i), ahead[i]
        return best, heading

    def lookahead_goal_distance(self, ctx: ScoringContext, trajs) -> np.ndarray:
        """Goal distance [cells] at heading_lookahead ahead of each end (inf off the map)."""
        dist = distance_map(ctx, GoalDistanceCritic.key, np.asarray(ctx.local_goal)[None, :2])
        pts = forward_points(trajs.poses[:, -1], self.params.heading_lookahead)
        mx, my, inside = ctx.costmap.world_to_map(pts[:, 0], pts[:, 1])
        out = np.full(len(pts), np.inf)
        out[inside] = dist[my[inside], mx[inside]]
        return out

    def update_flags(self, pose, twist) -> None:
        """Set the oscillation flags after a choice; clear them, and leave escape mode, once
        the robot has moved far enough (base_local_planner)."""
        p = self.params
        if not twist[0] > 0:
            if twist[2] != 0.0:
                self.rotating.chose(-1.0 if twist[2] < 0 else 1.0)
            elif twist[1] != 0.0:
                self.strafing.chose(1.0 if twist[1] > 0 else -1.0)
            self.flag_pose = np.array(pose[:2], dtype=float)
        if self.flag_pose is not None and \
                np.hypot(*(np.asarray(pose[:2]) - self.flag_pose)) > p.oscillation_reset_dist:
            self.rotating, self.strafing = SideFlags(), SideFlags()
        if self.escape_pose is not None:
            moved = np.hypot(*(np.asarray(pose[:2]) - self.escape_pose[:2]))
            turned = abs(wrap_angle(pose[2] - self.escape_pose[2]))
            if moved > p.escape_reset_dist or turned > p.escape_reset_theta:
                self.escape_pose = None
