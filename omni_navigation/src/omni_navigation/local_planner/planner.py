"""What DWAPlannerROS and TrajectoryPlannerROS share around their sampling.

``LocalPlanner`` holds the global plan (in the local costmap's frame), prunes it, cuts the part
inside the local costmap (its last pose is the local goal), checks the goal tolerances (with
xy latching), and at the goal position stops within the acceleration limits, then turns in
place to the goal yaw, each command checked by the obstacle critic. A subclass adds
``build_critics`` (its cost functions from its parameters), ``find_best`` (how it samples and
chooses a trajectory) and ``in_place_limits`` (its turning speeds at the goal). Everything is
in the local costmap's frame; no ROS here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from omni_common.se2 import wrap_angle

from ..costmap.grid import Costmap2D
from .critics import ObstacleFootprintCritic, ScoringContext, TrajectoryCritic
from .scoring import cell_costs, score_trajectories
from .trajectories import Trajectories, acc_limits, rollout


@dataclass
class LocalPlanResult:
    ok: bool
    twist: np.ndarray  # (3,) vx [m/s], vy [m/s], vth [rad/s] in the robot frame
    local_plan: np.ndarray  # (T, 3) poses of the chosen trajectory
    reason: str = ""
    trajectories: Trajectories | None = None  # all candidates (for trajectory_cloud)
    costs: np.ndarray | None = None  # their total costs, negative = rejected
    context: ScoringContext | None = None


def failure(reason: str, trajs=None, costs=None, ctx=None) -> LocalPlanResult:
    return LocalPlanResult(False, np.zeros(3), np.zeros((0, 3)), reason, trajs, costs, ctx)


def prune_plan(plan: np.ndarray, pose) -> np.ndarray:
    """Drop the poses the robot has passed (base_local_planner's prunePlan: up to the first
    pose within 1 m, starting from the closest one)."""
    if len(plan) == 0:
        return plan
    d = np.hypot(plan[:, 0] - pose[0], plan[:, 1] - pose[1])
    return plan[int(np.argmin(d)):]


def plan_in_window(plan: np.ndarray, costmap: Costmap2D, pose) -> np.ndarray:
    """The part of the plan from the pose nearest the robot up to its first pose off the
    local costmap (its last pose is the local goal, as base_local_planner's setLocalGoal)."""
    if len(plan) == 0:
        return plan
    d = np.hypot(plan[:, 0] - pose[0], plan[:, 1] - pose[1])
    start = int(np.argmin(d))
    _, _, inside = costmap.world_to_map(plan[start:, 0], plan[start:, 1])
    out = np.nonzero(~inside)[0]
    end = start + int(out[0]) if out.size else len(plan)
    return plan[start:max(end, start + 1)]


def in_place_speed(ang: float, vel_yaw: float, lo: float, hi: float, acc: float,
                   dt: float) -> float:
    """Signed turning speed [rad/s] towards an angle ``ang`` [rad] away, from the turn rate
    ``vel_yaw``: |ang| within [lo, hi], within acc dt of |vel_yaw|, and slow enough to stop
    at acc by the goal (base_local_planner's rotateToGoal)."""
    speed = min(hi, max(lo, abs(ang)))
    speed = min(max(speed, abs(vel_yaw) - acc * dt), abs(vel_yaw) + acc * dt)
    speed = min(speed, math.sqrt(2.0 * acc * abs(ang)))
    return math.copysign(speed, ang)


class LocalPlanner:
    """Base of the local planners (see the module documentation)."""

    goal_needs_stop = True  # goal_reached also requires the robot to have stopped

    def __init__(self, params):
        self.reconfigure(params)
        self.plan = np.zeros((0, 3))
        self.latched = False
        self.turning_to_goal = False  # at the goal: keep turning, do not brake again

    def build_critics(self, params) -> list[TrajectoryCritic]:
        """The critics for ``params``, in scoring order (cheap rejecters first)."""
        raise NotImplementedError

    def reconfigure(self, params) -> None:
        """New parameters (dynamic_reconfigure), used from the next cycle on: the critics are
        rebuilt with their new weights; the plan and the latched goal tolerance stay."""
        self.params = p = params.validate()
        self.critics = self.build_critics(p)
        # the stop-and-rotate check at the goal uses an obstacle critic even if none is listed
        self.obstacle = next((c for c in self.critics if isinstance(c, ObstacleFootprintCritic)),
                             None) or ObstacleFootprintCritic(0.0, 1.0, math.inf, 0.0)

    def set_plan(self, plan: np.ndarray) -> None:
        """The global plan (n, 3) in the local frame (re-sent every cycle as tf moves)."""
        self.plan = np.asarray(plan, dtype=float)

    def reset(self) -> None:
        """A new goal: forget the latched tolerance, the turn at the goal and the critics' state
        (oscillation)."""
        self.latched = False
        self.turning_to_goal = False
        for critic in self.critics:
            critic.reset()

    # --- goal checks ---------------------------------------------------------------------
    def goal(self) -> np.ndarray:
        return self.plan[-1]

    def position_reached(self, pose) -> bool:
        if len(self.plan) == 0:
            return False
        g = self.goal()
        reached = np.hypot(pose[0] - g[0], pose[1] - g[1]) <= self.params.xy_goal_tolerance
        if reached and self.params.latch_xy_goal_tolerance:
            self.latched = True
        return bool(reached or self.latched)

    def stopped(self, vel) -> bool:
        p = self.params
        return bool(np.hypot(vel[0], vel[1]) <= p.trans_stopped_vel and
                    abs(vel[2]) <= p.theta_stopped_vel)

    def goal_reached(self, pose, vel) -> bool:
        if not self.position_reached(pose):
            return False
        yaw_err = abs(wrap_angle(self.goal()[2] - pose[2]))
        return bool(yaw_err <= self.params.yaw_goal_tolerance and
                    (self.stopped(vel) or not self.goal_needs_stop))

    # --- control -------------------------------------------------------------------------
    def context(self, costmap: Costmap2D, footprint, circumscribed_cost, pose,
                observations=(), now=None, on_static=None) -> ScoringContext:
        local = self.plan
        if self.params.prune_plan:
            local = prune_plan(local, pose)
        local = plan_in_window(local, costmap, pose)
        return ScoringContext(costmap, np.asarray(footprint), int(circumscribed_cost),
                              np.asarray(pose, dtype=float), local,
                              local[-1, :2] if len(local) else np.asarray(pose[:2]),
                              self.goal(), getattr(self.params, "forward_point_distance", 0.0),
                              observations=tuple(observations), now=now,
                              on_static=on_static)

    def compute_velocity(self, costmap: Costmap2D, footprint, circumscribed_cost, pose,
                         vel, observations=(), now=None, on_static=None) -> LocalPlanResult:
        """The twist to command now, given the robot pose and velocity (robot frame), and
        for the MovingObstacle critic the costmap's obstacle observations [(stamp, points)]
        at time ``now`` [s] and the test of points on known walls (``tracking.static_test``,
        or None)."""
        pose = np.asarray(pose, dtype=float)
        vel = np.asarray(vel, dtype=float)
        if len(self.plan) == 0:
            return failure("no plan")
        ctx = self.context(costmap, footprint, circumscribed_cost, pose, observations, now,
                           on_static)
        if self.position_reached(pose):
            return self.stop_and_rotate(ctx, pose, vel)
        return self.find_best(ctx, pose, vel)

    def find_best(self, ctx: ScoringContext, pose, vel) -> LocalPlanResult:
        raise NotImplementedError

    def score(self, ctx: ScoringContext, trajs: Trajectories):
        return score_trajectories(self.critics, ctx, trajs)

    def debrief(self, pose, twist) -> None:
        for critic in self.critics:
            critic.debrief(pose, twist)

    def cost_cloud(self, ctx: ScoringContext):
        """(cell centres, {column: cost}) of the planner's cost_cloud for this cycle."""
        return cell_costs(self.critics, ctx)

    def in_place_limits(self, ang: float) -> tuple[float, float]:
        """(least, greatest) turning speed [rad/s] at the goal for a turn of ``ang`` [rad]."""
        raise NotImplementedError

    def stop_and_rotate(self, ctx: ScoringContext, pose, vel) -> LocalPlanResult:
        """At the goal position: brake at the acceleration limits, then turn to the goal yaw
        without braking again until it is within yaw_goal_tolerance, then command zero
        (base_local_planner's LatchedStopRotateController and its rotating_to_goal_)."""
        p = self.params
        dt = p.sim_period
        ang = float(wrap_angle(self.goal()[2] - pose[2]))
        if abs(ang) <= p.yaw_goal_tolerance:  # zero at once, unchecked (as ROS)
            self.turning_to_goal = False
            return LocalPlanResult(True, np.zeros(3), np.asarray(pose, dtype=float)[None])
        if not self.turning_to_goal and not self.stopped(vel):
            twist = np.sign(vel) * np.maximum(np.abs(vel) - acc_limits(p) * dt, 0.0)
        else:
            self.turning_to_goal = True
            lo, hi = self.in_place_limits(ang)
            twist = np.array([0.0, 0.0, in_place_speed(ang, vel[2], lo, hi, p.acc_lim_theta,
                                                       dt)])
        trajs = Trajectories(twist[None], *(rollout(pose, twist[None], p.sim_time, 10)
                                            for _ in range(2)))
        self.obstacle.prepare(ctx)
        if self.obstacle.score(trajs, np.ones(1, dtype=bool))[0] < 0.0:
            return failure("stop or rotation at the goal would collide")
        return LocalPlanResult(True, twist, trajs.poses[0])
