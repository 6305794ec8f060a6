"""DWAPlannerROS's core: choose a twist by scoring sampled trajectories; stop and rotate at
the goal (LatchedStopRotateController). Frames: everything in the local costmap's frame."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import wrap_angle

from ..costmap.grid import Costmap2D
from ..local_planner.critics import ObstacleFootprintCritic, ScoringContext, make_critics
from ..local_planner.scoring import cell_costs, score_trajectories
from ..local_planner.trajectories import Trajectories, generate, rollout
from .params import DWAParams


@dataclass
class DWAResult:
    ok: bool
    twist: np.ndarray  # (3,) vx [m/s], vy [m/s], vth [rad/s] in the robot frame
    local_plan: np.ndarray  # (T, 3) poses of the chosen trajectory
    reason: str = ""
    trajectories: Trajectories | None = None  # all candidates (for trajectory_cloud)
    costs: np.ndarray | None = None  # their total costs, negative = rejected
    context: ScoringContext | None = None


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


class DWAPlanner:
    def __init__(self, params: DWAParams | None = None):
        self.reconfigure(params or DWAParams())
        self.plan = np.zeros((0, 3))
        self.latched = False

    def reconfigure(self, params: DWAParams) -> None:
        """New parameters (dynamic_reconfigure), used from the next cycle on: the critics are
        rebuilt with their new weights; the plan and the latched goal tolerance stay."""
        self.params = p = params.validate()
        self.critics = make_critics(p.critics, p)  # in scoring order: cheap rejecters first
        # the stop-and-rotate check at the goal uses an obstacle critic even if none is listed
        self.obstacle = next((c for c in self.critics if isinstance(c, ObstacleFootprintCritic)),
                             make_critics(["ObstacleFootprint"], p)[0])

    def set_plan(self, plan: np.ndarray) -> None:
        """The global plan (n, 3) in the local frame (re-sent every cycle as tf moves)."""
        self.plan = np.asarray(plan, dtype=float)

    def reset(self) -> None:
        """A new goal: forget the latched tolerance and the critics' state (oscillation)."""
        self.latched = False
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
        return bool(yaw_err <= self.params.yaw_goal_tolerance and self.stopped(vel))

    # --- control -------------------------------------------------------------------------
    def context(self, costmap: Costmap2D, footprint, circumscribed_cost, pose) -> ScoringContext:
        local = self.plan
        if self.params.prune_plan:
            local = prune_plan(local, pose)
        local = plan_in_window(local, costmap, pose)
        return ScoringContext(costmap, np.asarray(footprint), int(circumscribed_cost),
                              np.asarray(pose, dtype=float), local,
                              local[-1, :2] if len(local) else np.asarray(pose[:2]),
                              self.goal(), self.params.forward_point_distance)

    def compute_velocity(self, costmap: Costmap2D, footprint, circumscribed_cost, pose,
                         vel) -> DWAResult:
        """The twist to command now, given the robot pose and velocity (robot frame)."""
        pose = np.asarray(pose, dtype=float)
        vel = np.asarray(vel, dtype=float)
        if len(self.plan) == 0:
            return DWAResult(False, np.zeros(3), np.zeros((0, 3)), "no plan")
        ctx = self.context(costmap, footprint, circumscribed_cost, pose)
        if self.position_reached(pose):
            return self._stop_and_rotate(ctx, pose, vel)
        return self.find_best(ctx, pose, vel)

    def find_best(self, ctx: ScoringContext, pose, vel) -> DWAResult:
        trajs = generate(self.params, pose, vel)
        n = len(trajs.twists)
        if n == 0:
            return DWAResult(False, np.zeros(3), np.zeros((0, 3)), "no valid velocity sample")
        scores = score_trajectories(self.critics, ctx, trajs)
        if not scores.alive.any():
            return DWAResult(False, np.zeros(3), np.zeros((0, 3)),
                             f"no valid trajectory (all {n} rejected by the {scores.rejecter} "
                             "critic)", trajs, scores.total, ctx)
        best = int(np.argmin(np.where(scores.alive, scores.total, np.inf)))
        twist = trajs.twists[best].copy()
        for critic in self.critics:
            critic.debrief(pose, twist)
        return DWAResult(True, twist, trajs.poses[best], "", trajs, scores.total, ctx)

    def cost_cloud(self, ctx: ScoringContext):
        """(cell centres, {column: cost}) of dwa_local_planner's cost_cloud for this cycle."""
        return cell_costs(self.critics, ctx)

    def _stop_and_rotate(self, ctx: ScoringContext, pose, vel) -> DWAResult:
        p = self.params
        dt = p.sim_period
        if not self.stopped(vel):
            acc = np.array([p.acc_lim_x, p.acc_lim_y, p.acc_lim_theta]) * dt
            twist = np.sign(vel) * np.maximum(np.abs(vel) - acc, 0.0)
        else:
            ang = wrap_angle(self.goal()[2] - pose[2])
            speed = min(p.max_vel_theta, max(p.min_vel_theta, abs(ang)))
            speed = np.clip(speed, abs(vel[2]) - p.acc_lim_theta * dt,
                            abs(vel[2]) + p.acc_lim_theta * dt)
            speed = min(speed, np.sqrt(2.0 * p.acc_lim_theta * abs(ang)))
            twist = np.array([0.0, 0.0, np.copysign(speed, ang)])
        trajs = Trajectories(twist[None], *(rollout(pose, twist[None], p.sim_time, 10)
                                            for _ in range(2)))
        self.obstacle.prepare(ctx)
        if self.obstacle.score(trajs, np.ones(1, dtype=bool))[0] < 0.0:
            return DWAResult(False, np.zeros(3), np.zeros((0, 3)),
                             "stop or rotation at the goal would collide")
        return DWAResult(True, twist, trajs.poses[0])
