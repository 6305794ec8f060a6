"""TrajectoryPlannerROS's velocity samples (base_local_planner's TrajectoryPlanner).

Four groups, tried in this order:
- ``forward``: vx_samples values of vx from the window's min_vel_x to its max_vel_x, each with
  vtheta 0 and with vtheta_samples - 1 values from the window's min_vel_theta upwards; for a
  holonomic robot also (0.1, +-0.1, 0), moving forward while strafing a little;
- ``rotate``: vtheta_samples in-place rotations from min to max vtheta, none slower than
  min_in_place_vel_theta;
- ``strafe`` (holonomic only): the y_vels, vx = vtheta = 0;
- ``escape``: escape_vel straight back.
The window: [min_vel_x, max_vel_x] (max_vel_x capped so sim_time at it does not overshoot the
local goal) and [min_vel_theta, max_vel_theta], within what the accelerations reach from the
current velocity in one sim_period (``dwa``) or in sim_time (trajectory rollout).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import TrajectoryPlannerParams

HOLONOMIC_DIAGONALS = ((0.1, 0.1, 0.0), (0.1, -0.1, 0.0))  # [m/s] ROS's fixed values


@dataclass
class Samples:
    """The candidate twists (N, 3) and the group of each (``forward``, ``rotate``, ...)."""

    twists: np.ndarray
    groups: np.ndarray  # (N,) str
    nominal_vtheta: np.ndarray  # (N,) vtheta before the in-place minimum was applied
    dvtheta: float  # [rad/s] the vtheta step (rotations slower than it are not chosen)

    def rows(self, group: str) -> np.ndarray:
        return np.nonzero(self.groups == group)[0]


def window(p: TrajectoryPlannerParams, vel, goal_dist: float):
    """(min_vx, max_vx, min_vth, max_vth) sampled around ``vel`` (vx, vy, vth)."""
    horizon = p.sim_period if p.dwa else p.sim_time
    max_vx = min(p.max_vel_x, goal_dist / p.sim_time)
    max_vx = max(min(max_vx, vel[0] + p.acc_lim_x * horizon), p.min_vel_x)
    min_vx = max(p.min_vel_x, vel[0] - p.acc_lim_x * horizon)
    max_vth = min(p.max_vel_theta, vel[2] + p.acc_lim_theta * horizon)
    min_vth = max(p.min_vel_theta, vel[2] - p.acc_lim_theta * horizon)
    return min_vx, max_vx, min_vth, max_vth


def steps(lo: float, hi: float, n: int) -> tuple[float, float]:
    """(first value, step) of n samples from lo to hi (one sample: lo)."""
    return lo, (hi - lo) / (n - 1) if n > 1 else 0.0


def sample(p: TrajectoryPlannerParams, vel, goal_dist: float, escaping: bool) -> Samples:
    min_vx, max_vx, min_vth, max_vth = window(p, vel, goal_dist)
    vx0, dvx = steps(min_vx, max_vx, p.vx_samples)
    vth0, dvth = steps(min_vth, max_vth, p.vtheta_samples)
    twists, groups, nominal = [], [], []

    def add(group, rows, vtheta=None):
        rows = np.asarray(rows, dtype=float).reshape(-1, 3)
        twists.append(rows)
        groups.extend([group] * len(rows))
        nominal.append(rows[:, 2] if vtheta is None else vtheta)

    if not escaping:
        vx = vx0 + dvx * np.arange(p.vx_samples)
        vth = np.concatenate([[0.0], vth0 + dvth * np.arange(p.vtheta_samples - 1)])
        gx, gth = np.meshgrid(vx, vth, indexing="ij")
        add("forward", np.stack([gx.ravel(), np.zeros(gx.size), gth.ravel()], axis=1))
        if p.holonomic_robot:
            add("forward", HOLONOMIC_DIAGONALS)
    rot = vth0 + dvth * np.arange(p.vtheta_samples)
    limited = np.where(rot > 0, np.maximum(rot, p.min_in_place_vel_theta),
                       np.minimum(rot, -p.min_in_place_vel_theta))
    add("rotate", np.stack([np.zeros_like(rot), np.zeros_like(rot), limited], axis=1), rot)
    if p.holonomic_robot and p.y_velocities:
        vy = np.asarray(p.y_velocities)
        add("strafe", np.stack([np.zeros_like(vy), vy, np.zeros_like(vy)], axis=1))
    add("escape", (p.escape_vel, 0.0, 0.0))
    return Samples(np.concatenate(twists), np.asarray(groups), np.concatenate(nominal), dvth)
