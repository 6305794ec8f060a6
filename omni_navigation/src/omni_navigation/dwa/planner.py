"""DWAPlannerROS's core: sample the dynamic window, score the roll-outs with the critics, keep
the cheapest; stop and rotate at the goal (LatchedStopRotateController, shared in
``local_planner.planner``). Frames: everything in the local costmap's frame."""
from __future__ import annotations

import numpy as np

from ..local_planner.critics import ScoringContext, make_critics
from ..local_planner.planner import LocalPlanner, LocalPlanResult, failure
from ..local_planner.trajectories import generate
from .params import DWAParams


class DWAPlanner(LocalPlanner):
    def __init__(self, params: DWAParams | None = None):
        super().__init__(params or DWAParams())

    def build_critics(self, p: DWAParams):
        return make_critics(p.critics, p)

    def find_best(self, ctx: ScoringContext, pose, vel) -> LocalPlanResult:
        goal_dist = float(np.hypot(*(ctx.local_goal[:2] - np.asarray(pose[:2]))))
        trajs = generate(self.params, pose, vel, goal_dist)
        n = len(trajs.twists)
        if n == 0:
            return failure("no valid velocity sample")
        scores = self.score(ctx, trajs)
        if not scores.alive.any():
            return failure(f"no valid trajectory (all {n} rejected by the {scores.rejecter} "
                           "critic)", trajs, scores.total, ctx)
        best = int(np.argmin(np.where(scores.alive, scores.total, np.inf)))
        twist = trajs.twists[best].copy()
        self.debrief(pose, twist)
        return LocalPlanResult(True, twist, trajs.poses[best], "", trajs, scores.total, ctx)

    def in_place_limits(self, ang: float) -> tuple[float, float]:
        return self.params.min_vel_theta, self.params.max_vel_theta
