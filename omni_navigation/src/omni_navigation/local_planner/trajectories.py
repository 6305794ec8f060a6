"""Velocity sampling in the dynamic window and batch roll-out of trajectories.

All samples are rolled out at once: poses (N, T, 3) at times t_k = k sim_time / T, k = 1..T, in
the frame of the robot pose given (the local costmap's, ``odom``). Two roll-outs, as
base_local_planner's generators:

- constant twist (``rollout``): the sample is held from the start, on the exact circular arc of
  a constant body twist (the SE(2) exponential); DWA's ``use_dwa: true``;
- continued acceleration (``rollout_accelerating``): the velocity moves from the robot's
  current one towards the sample at the acceleration limits, integrated step by step;
  TrajectoryPlannerROS always, DWA with ``use_dwa: false``.

The sampling limits are any object with the fields of :class:`Limits` (the planners' parameter
dataclasses have them).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from omni_common.se2 import wrap_angle


class Limits(Protocol):
    """What the DWA sampler reads of a planner's parameters (base_local_planner's names)."""

    max_vel_x: float
    min_vel_x: float
    max_vel_y: float
    min_vel_y: float
    max_vel_trans: float
    min_vel_trans: float
    max_vel_theta: float
    min_vel_theta: float
    acc_lim_x: float
    acc_lim_y: float
    acc_lim_theta: float
    vx_samples: int
    vy_samples: int
    vth_samples: int
    use_dwa: bool
    sim_time: float
    sim_granularity: float
    angular_sim_granularity: float
    stop_time_buffer: float
    sim_period: float

EPS = 1e-4


def velocity_samples(lo: float, hi: float, n: int) -> np.ndarray:
    """base_local_planner's VelocityIterator: n values from lo to hi, plus 0 if straddled."""
    if hi - lo < 1e-9:
        return np.array([lo])
    vals = np.linspace(lo, hi, max(2, n))
    if lo < 0.0 < hi and not np.any(np.abs(vals) < 1e-9):
        vals = np.sort(np.append(vals, 0.0))
    return vals


def acc_limits(p) -> np.ndarray:
    """(acc_lim_x, acc_lim_y, acc_lim_theta) [m/s^2, m/s^2, rad/s^2] of parameters ``p``."""
    return np.array([p.acc_lim_x, p.acc_lim_y, p.acc_lim_theta], dtype=float)


def dynamic_window(p: Limits, vel, goal_dist: float | None = None):
    """(min, max) of (vx, vy, vth) to sample around velocity ``vel``.

    With ``use_dwa`` the window spans what the accelerations reach in one sim_period; without,
    what they reach in sim_time, and vx, vy are capped so that sim_time at that speed does not
    overshoot a goal ``goal_dist`` [m] away (base_local_planner's SimpleTrajectoryGenerator).
    """
    vmax = np.array([p.max_vel_x, p.max_vel_y, p.max_vel_theta])
    vmin = np.array([p.min_vel_x, p.min_vel_y, -p.max_vel_theta])
    if not p.use_dwa and goal_dist is not None:
        cap = goal_dist / p.sim_time
        vmax[:2] = np.maximum(np.minimum(vmax[:2], cap), vmin[:2])
    acc = acc_limits(p) * (p.sim_period if p.use_dwa else p.sim_time)
    v = np.asarray(vel, dtype=float)
    hi = np.minimum(vmax, v + acc)
    lo = np.maximum(vmin, v - acc)
    return np.minimum(lo, hi), np.maximum(lo, hi)


def sample_twists(p: Limits, vel, goal_dist: float | None = None) -> np.ndarray:
    """All (vx, vy, vth) samples (N, 3) of the window: the cartesian product of the axes."""
    lo, hi = dynamic_window(p, vel, goal_dist)
    counts = [max(1, p.vx_samples), max(1, p.vy_samples), max(1, p.vth_samples)]
    axes = [velocity_samples(lo[i], hi[i], counts[i]) for i in range(3)]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def kinematically_valid(p: Limits, twists: np.ndarray) -> np.ndarray:
    """Mask of samples within max_vel_trans that translate or rotate at least the minimum."""
    vmag = np.hypot(twists[:, 0], twists[:, 1])
    too_fast = vmag - EPS > p.max_vel_trans
    too_slow = (vmag + EPS < p.min_vel_trans) & (np.abs(twists[:, 2]) + EPS < p.min_vel_theta)
    return ~too_fast & ~too_slow


def num_steps(p, twists: np.ndarray, duration: float) -> int:
    """Points per trajectory so that none is farther apart than the sim granularities."""
    if len(twists) == 0:
        return 1
    vmag = np.hypot(twists[:, 0], twists[:, 1]).max()
    rot = np.abs(twists[:, 2]).max()
    return max(1, int(np.ceil(max(vmag * duration / p.sim_granularity,
                                  rot * duration / p.angular_sim_granularity))))


def rollout(pose, twists: np.ndarray, duration: float, steps: int) -> np.ndarray:
    """Poses (N, steps, 3) of every twist held for ``duration`` [s] from ``pose`` (x, y, yaw)."""
    t = (np.arange(1, steps + 1) * duration / steps)[None, :]
    vx, vy, wz = (twists[:, i:i + 1] for i in range(3))
    th = wz * t
    small = np.abs(th) < 1e-9
    safe_w = np.where(np.abs(wz) < 1e-12, 1.0, wz)
    sin_term = np.where(small, t, np.sin(th) / safe_w)
    cos_term = np.where(small, 0.5 * wz * t * t, (1.0 - np.cos(th)) / safe_w)
    dx = sin_term * vx - cos_term * vy
    dy = cos_term * vx + sin_term * vy
    c, s = np.cos(pose[2]), np.sin(pose[2])
    out = np.empty(th.shape + (3,))
    out[..., 0] = pose[0] + c * dx - s * dy
    out[..., 1] = pose[1] + s * dx + c * dy
    out[..., 2] = wrap_angle(pose[2] + th)
    return out


def ramp_velocities(vel, twists: np.ndarray, acc, dt: float, steps: int) -> np.ndarray:
    """Velocities (N, steps, 3) after k dt, k = 1..steps: from ``vel`` towards each twist at the
    accelerations ``acc`` (3,), reaching and then holding it."""
    v0 = np.asarray(vel, dtype=float)[None, None, :]
    reach = (np.arange(1, steps + 1) * dt)[None, :, None] * np.asarray(acc)[None, None, :]
    delta = twists[:, None, :] - v0
    return v0 + np.clip(delta, -reach, reach)


def rollout_accelerating(pose, vel, twists: np.ndarray, acc, duration: float,
                         steps: int) -> np.ndarray:
    """Poses (N, steps, 3) when the velocity ramps from ``vel`` to each twist at ``acc``.

    Each step first updates the velocity, then moves with it for dt along the heading of the
    step's start (base_local_planner's integration), the body velocity turned into the frame.
    """
    dt = duration / steps
    v = ramp_velocities(vel, twists, acc, dt, steps)
    th_end = pose[2] + np.cumsum(v[..., 2] * dt, axis=1)
    th_start = np.concatenate([np.full((len(twists), 1), float(pose[2])), th_end[:, :-1]],
                              axis=1)
    c, s = np.cos(th_start), np.sin(th_start)
    out = np.empty(v.shape)
    out[..., 0] = pose[0] + np.cumsum((c * v[..., 0] - s * v[..., 1]) * dt, axis=1)
    out[..., 1] = pose[1] + np.cumsum((s * v[..., 0] + c * v[..., 1]) * dt, axis=1)
    out[..., 2] = wrap_angle(th_end)
    return out


@dataclass
class Trajectories:
    """A batch of candidate trajectories: twists (N, 3) and poses (N, T, 3)."""

    twists: np.ndarray
    poses: np.ndarray
    check_poses: np.ndarray  # (N, T2, 3) up to sim_time + stop_time_buffer, for collisions
    score_index: int = -1  # the pose the distance critics score (TrajectoryPlannerROS's
    #                        heading_scoring scores one pose at heading_scoring_timestep)

    @property
    def ends(self) -> np.ndarray:
        return self.poses[:, self.score_index, :]

    def select(self, rows) -> "Trajectories":
        return Trajectories(self.twists[rows], self.poses[rows], self.check_poses[rows],
                            self.score_index)


def simulate(p, pose, vel, twists: np.ndarray, accelerate: bool = False) -> Trajectories:
    """Roll every twist out for sim_time from ``pose`` at velocity ``vel``.

    One roll-out at dt = sim_time / T serves both: the scored poses (to sim_time) and the
    collision-checked poses (further, to at least sim_time + stop_time_buffer).
    """
    twists = np.asarray(twists, dtype=float).reshape(-1, 3)
    steps = num_steps(p, twists, p.sim_time)
    dt = p.sim_time / steps
    check_steps = steps + int(np.ceil(p.stop_time_buffer / dt - 1e-9))
    if accelerate:
        check = rollout_accelerating(pose, vel, twists, acc_limits(p), check_steps * dt,
                                     check_steps)
    else:
        check = rollout(pose, twists, check_steps * dt, check_steps)
    return Trajectories(twists, check[:, :steps], check)


def generate(p: Limits, pose, vel, goal_dist: float | None = None) -> Trajectories:
    """DWA's candidates: sample the window around ``vel``, drop kinematically invalid twists,
    roll the rest out (continued acceleration unless ``use_dwa``)."""
    twists = sample_twists(p, vel, goal_dist)
    twists = twists[kinematically_valid(p, twists)]
    return simulate(p, pose, vel, twists, accelerate=not p.use_dwa)
