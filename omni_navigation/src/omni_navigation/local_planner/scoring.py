"""Scoring a batch of trajectories with a list of critics, shared by the local planners.

``score_trajectories`` runs the critics in order over the batch, rejecting on the first
negative cost, and returns the weighted total of each trajectory. ``cell_costs`` is what
dwa_local_planner publishes as its ``cost_cloud``: each critic that has a cloud column scores a
trajectory standing still at every cell centre (with the robot's heading), so the cloud shows
the critics' own scores, weighted as in the total.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .critics import ScoringContext, TrajectoryCritic
from .trajectories import Trajectories


@dataclass
class Scores:
    total: np.ndarray  # (N,) weighted sum over the critics; -1 where rejected
    alive: np.ndarray  # (N,) not rejected by any critic
    rejecter: str = ""  # the critic that rejected the last alive trajectories (if all are)


def score_trajectories(critics: list[TrajectoryCritic], ctx: ScoringContext,
                       trajs: Trajectories) -> Scores:
    n = len(trajs.twists)
    total = np.zeros(n)
    alive = np.ones(n, dtype=bool)
    rejecter = ""
    for critic in critics:
        weight = critic.weight(ctx)
        if weight == 0.0 and not critic.always:
            continue
        critic.prepare(ctx)
        s = critic.score(trajs, alive)
        alive &= s >= 0.0
        total += weight * np.where(s >= 0.0, s, 0.0)
        if not alive.any():
            rejecter = critic.name
            break
    total[~alive] = -1.0
    return Scores(total, alive, rejecter)


def cell_trajectories(ctx: ScoringContext) -> tuple[np.ndarray, Trajectories]:
    """Cell centres (H*W, 2) of the costmap and a zero-twist, one-pose trajectory at each."""
    cm = ctx.costmap
    my, mx = np.mgrid[0:cm.size_y, 0:cm.size_x]
    wx, wy = cm.map_to_world(mx.ravel(), my.ravel())
    poses = np.stack([wx, wy, np.full(wx.shape, float(ctx.robot_pose[2]))], axis=1)[:, None, :]
    return np.stack([wx, wy], axis=1), Trajectories(np.zeros((len(wx), 3)), poses, poses)


def cell_costs(critics: list[TrajectoryCritic], ctx: ScoringContext):
    """(cell centres (n, 2), {cloud column: weighted cost per cell, NaN where rejected})."""
    xy, cells = cell_trajectories(ctx)
    alive = np.ones(len(xy), dtype=bool)
    columns = {}
    for critic in critics:
        if critic.cloud_field is None:
            continue
        critic.prepare(ctx)
        s = critic.score(cells, alive)
        columns[critic.cloud_field] = np.where(s >= 0.0, critic.weight(ctx) * s, np.nan)
    return xy, columns
