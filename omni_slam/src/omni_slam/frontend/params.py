"""The scan-matched odometry front end's parameters (:mod:`omni_slam.frontend.scan_odometry`).

Ours, not slam_gmapping's, with their tuned values as defaults (docs/slam.md, "How the replay
defaults were chosen", says how each was chosen and what it measured); read flat with the node's
other groups (:class:`omni_slam.params.GMappingParams`).
"""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, param


@dataclass(frozen=True)
class FrontendParams(Params):
    frontend: bool = param(True, doc='the filter works on scan-matched odometry')
    frontend_window: int = param(8, ge=1, le=1000, doc='key scans in the local map')
    frontend_key_distance: float = param(0.1, ge=0.0, unit="m",
                                         doc='moved before a new key scan')
    frontend_key_angle: float = param(0.05, ge=0.0, unit="rad", doc='... or turned')
    # the odometry is then kept along the weak direction
    frontend_degeneracy: float = param(0.02, ge=0.0, le=1.0,
            doc="smallest / largest eigenvalue of the match's translational information below "
                'which the match is degenerate (a corridor)')
    frontend_match_scale: float = param(8.0, gt=0.0,
            doc="the match's real error / the error its curvature predicts")
    frontend_min_inliers: float = param(0.1, ge=0.0, le=1.0, doc='share of endpoints matched')
    frontend_noise: float = param(1.0, ge=0.0, doc="standard deviation of the particles' "
                                  "motion noise / that of the front end's match")
    frontend_hold_degenerate: bool = param(True,
            doc="in a degenerate scan, the particles' own scan match keeps each particle's "
                'predicted pose along the weak direction too')
