"""The interface every trajectory critic of the local planners implements.

A critic is one cost function of base_local_planner / dwa_local_planner (nav2 DWB calls them
critics). In each control cycle the planner calls, for every critic in the configured order:

- ``prepare(ctx)`` once, with the :class:`ScoringContext` of the cycle (costmap, footprint,
  robot pose, the global plan inside the local costmap, the goal); a critic caches what it
  needs there (a distance map, the footprint's perimeter);
- ``score(trajs, alive)`` with the batch of candidate trajectories: an (N,) array of costs, one
  per trajectory, a *negative* cost rejecting it; only rows where ``alive`` is True need real
  values (earlier critics rejected the others), so cheap rejecters go first;
- ``debrief(pose, twist)`` once the command is chosen (the oscillation critic sets its flags).

The planner adds ``weight(ctx) * cost`` over the critics and keeps the least. ``weight`` is the
critic's ``scale`` (the DWAPlannerROS parameter it is named after); distance critics, whose
costs are in cells, scale by the costmap's resolution too, as dwa_local_planner does. A critic
whose weight is 0 is skipped unless ``always`` is set (a pure rejecter, like the obstacle
critic). ``cloud_field`` names the column of dwa_local_planner's ``cost_cloud`` the critic's
per-cell cost goes to (None: not in the cloud). ``reset()`` forgets state on a new goal.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omni_common.se2 import transform_points

from ...costmap.grid import Costmap2D
from ..trajectories import Trajectories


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
    extras: dict = field(default_factory=dict)  # what critics share within one cycle
    # the obstacle observations of the local costmap: [(stamp [s], points (n, 2+) [m])]
    observations: tuple = ()
    now: float | None = None  # [s] the cycle's time (the observations' clock)
    on_static: object = None  # points (n, 2) -> (n,) bool: on a known wall (or None)


class TrajectoryCritic:
    """Base class of the critics (see the module documentation for the protocol)."""

    name = "critic"
    always = False  # scored even when its weight is 0 (a rejecter)
    cloud_field: str | None = None

    def __init__(self, scale: float = 1.0):
        self.scale = float(scale)
        self.ctx: ScoringContext | None = None

    def weight(self, ctx: ScoringContext) -> float:
        return self.scale

    def prepare(self, ctx: ScoringContext) -> None:
        self.ctx = ctx

    def score(self, trajs: Trajectories, alive: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def debrief(self, pose, twist) -> None:
        """The command ``twist`` was chosen at robot ``pose``."""

    def reset(self) -> None:
        """A new goal."""


def forward_points(poses: np.ndarray, distance: float) -> np.ndarray:
    """Points ``distance`` [m] ahead of poses (..., 3) along their heading -> (..., 2)."""
    return transform_points(poses, (distance, 0.0))
