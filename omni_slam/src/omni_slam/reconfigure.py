"""slam_gmapping's dynamic_reconfigure definition (served at ``/slam_gmapping``).

ROS's slam_gmapping has no .cfg; this one lists the parameters that can change while mapping:
the map publishing, the scan matcher, the motion model, the update gating and resampling. The
particle count, the map extent and resolution, the frames and the seed are fixed at start, as the
filter's maps are built on them.
"""
from __future__ import annotations

from omni_common.reconfigure import RESTORE, ReconfigureSpec, entries

from .params import GMappingParams

GMAPPING = ReconfigureSpec("gmapping", "SlamGMapping", GMappingParams, entries(
    "throttle_scans", "map_update_interval", "transform_publish_period", "tf_delay",
    "occ_thresh", "sigma", "kernelSize", "lstep", "astep", "iterations", "lsigma", "ogain",
    "lskip", "minimumScore", "srr", "srt", "str", "stt", "linearUpdate", "angularUpdate",
    "temporalUpdate", "resampleThreshold", "llsamplerange", "llsamplestep", "lasamplerange",
    "lasamplestep", "linearOdometryReliability", "angularOdometryReliability", RESTORE),
    node="slam_gmapping")

SPECS = (GMAPPING,)
