"""Loop closure's parameters (:mod:`omni_slam.loops.closer`).

Ours, not slam_gmapping's, with their tuned values as defaults (docs/slam.md, "How the replay
defaults were chosen"); read flat with the node's other groups
(:class:`omni_slam.params.GMappingParams`).
"""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, param


@dataclass(frozen=True)
class LoopParams(Params):
    loop_closure: bool = param(True, doc='close loops')
    loop_min_path: float = param(10.0, gt=0.0, unit="m",
                                 doc='driven since a node to close a loop on it')
    # so the approach's scans do not count
    loop_detour: bool = param(True, doc='loop_min_path counted as a detour: the drive from the '
                              'node to here beyond the straight line')
    loop_window: float = param(0.05, gt=0.0, unit="m/m",
                               doc='search half width per metre driven')
    loop_min_inliers: float = param(0.5, ge=0.0, le=1.0,
                                    doc='share of endpoints on the old map')
