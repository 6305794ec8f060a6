"""base_local_planner's TwirlingCostFunction as a critic."""
from __future__ import annotations

import numpy as np

from .base import TrajectoryCritic


class TwirlingCritic(TrajectoryCritic):
    """|vth| [rad/s]: penalises spinning (twirling_scale, 0 = off)."""

    name = "Twirling"

    def score(self, trajs, alive):
        return np.abs(trajs.twists[:, 2])
