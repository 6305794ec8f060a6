"""The parameters of slam_gmapping: one frozen dataclass, ROS names, ROS defaults, units.

Names and defaults are those of the ROS ``slam_gmapping`` node (gmapping 1.4, ROS wiki "gmapping"),
so a YAML file written for it loads unchanged. ``maxRange`` and ``maxUrange`` default to ``None``:
as in slam_gmapping, maxRange is then the first scan's ``range_max - 0.01`` and maxUrange equals
maxRange (:meth:`GMappingParams.resolve_ranges`). ``seed`` (repeatable runs), ``trace_free``
(particle maps also count the beams crossing a cell, see :mod:`omni_slam.filter.tiles`) and
``clear_no_return`` (no-return beams clear free space, :mod:`omni_slam.filter.grid`),
``publish_map_updates`` and ``map_full_every`` (:mod:`omni_slam.map_updates`) are ours;
``linearOdometryReliability`` / ``angularOdometryReliability`` are GMapping's internal scan
matcher settings (not ROS parameters of slam_gmapping), 0 by default as there. The ``frontend*``
fields (the scan-matched odometry front end, :mod:`omni_slam.frontend.scan_odometry`) and ``loop*``
fields
(loop closure, :mod:`omni_slam.loops.closer`) are ours too, with their tuned values as defaults
(docs/slam.md, "How the replay defaults were chosen", says how each was chosen and what it
measured); with the front end on, srr..stt are the wheel odometry's error
model that the front end takes as its prior.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from omni_common import params as common
from omni_common.params import Params, frame, param

POS = dict(gt=0.0)
NONNEG = dict(ge=0.0)


@dataclass(frozen=True)
class GMappingParams(Params):
    # --- wrapper (node) parameters ---
    base_frame: str = frame("base_link")
    map_frame: str = frame("map")
    odom_frame: str = frame("odom")
    throttle_scans: int = param(1, ge=1, le=1000)  # process one scan in every n [-]
    map_update_interval: float = param(5.0, **POS, unit="s")  # between two map recalculations
    # between map->odom broadcasts (0 disables)
    transform_publish_period: float = param(0.05, **NONNEG, unit="s")
    tf_delay: float = param(0.05, **NONNEG, unit="s")  # tf lookup delay (= publish period there)
    occ_thresh: float = param(0.25, ge=0.0, le=1.0)  # occupancy above which a cell is occupied
    # --- laser ---
    maxRange: float | None = param(None, **POS, unit="m")   # beams beyond are discarded
    #                                                          (None: range_max - 0.01)
    maxUrange: float | None = param(None, **POS, unit="m")  # usable range, beams cropped to it
    #                                                          (None: maxRange)
    # --- scan matcher ---
    sigma: float = param(0.05, **POS, unit="m^2")  # endpoint matching: score exp(-d^2 / sigma)
    kernelSize: int = param(1, ge=0, le=10, unit="cells")  # half width of the search
    lstep: float = param(0.05, **POS, unit="m")     # initial translational optimisation step
    astep: float = param(0.05, **POS, unit="rad")   # initial angular optimisation step
    iterations: int = param(5, ge=0, le=30)         # step halvings of the hill climber
    lsigma: float = param(0.075, **POS, unit="m^2")  # likelihood term -d^2 / lsigma per beam
    ogain: float = param(3.0, **POS)                # gain smoothing the weights: exp(l/(ogain N))
    lskip: int = param(0, ge=0, le=1000)            # beams skipped between two used in matching
    minimumScore: float = param(0.0, **NONNEG)      # score below which odometry is kept
    # --- motion model ---
    srr: float = param(0.1, **NONNEG, unit="m/m")      # translation noise per translation
    srt: float = param(0.2, **NONNEG, unit="rad/m")    # angular noise per translation
    str: float = param(0.1, **NONNEG, unit="m/rad")    # translation noise per rotation
    stt: float = param(0.2, **NONNEG, unit="rad/rad")  # angular noise per rotation
    # --- update gating and filter ---
    linearUpdate: float = param(1.0, **NONNEG, unit="m")     # process a scan after this move
    angularUpdate: float = param(0.5, **NONNEG, unit="rad")  # ... or after this rotation
    temporalUpdate: float = param(-1.0, unit="s")  # ... or after this time (negative: off)
    resampleThreshold: float = param(0.5, ge=0.0, le=1.0)  # resample when Neff < it x particles
    particles: int = param(30, ge=1, le=10000)
    # --- map extent ---
    xmin: float = param(-100.0, unit="m")
    ymin: float = param(-100.0, unit="m")
    xmax: float = param(100.0, unit="m")
    ymax: float = param(100.0, unit="m")
    delta: float = param(0.05, **POS, unit="m/cell")
    # --- improved proposal sampling around the scan-match optimum ---
    llsamplerange: float = param(0.01, **NONNEG, unit="m")  # half range of the xy samples
    llsamplestep: float = param(0.01, **POS, unit="m")
    lasamplerange: float = param(0.005, **NONNEG, unit="rad")  # half range of the angle samples
    lasamplestep: float = param(0.005, **POS, unit="rad")
    # --- ours ---
    seed: int = 0                         # [-] seed of the filter's np.random.Generator
    trace_free: bool = False              # particle maps also count beams crossing cells
    # beams with no return (+inf) mark free cells up to maxUrange; False: dropped, as GMapping
    # drops every reading beyond maxRange (a scan of nothing, e.g. a tipped robot, clears nothing)
    clear_no_return: bool = False
    # map_updates (map_msgs/OccupancyGridUpdate): the window of the cells changed since the last
    # map, for each map of the last one's size and origin (omni_slam.map_updates)
    publish_map_updates: bool = True
    # the whole map goes on map at every n-th map (and when its size or origin changes); the
    # others only as their window on map_updates. 1: every map, as slam_gmapping
    map_full_every: int = param(1, ge=1, le=1000)
    # GMapping's internal odometry gains of the scan matcher (0: off)
    linearOdometryReliability: float = param(0.0, **NONNEG, unit="1/m^2")
    angularOdometryReliability: float = param(0.0, **NONNEG, unit="1/rad^2")
    # --- ours: the scan-matched odometry front end (omni_slam.frontend.scan_odometry) ---
    frontend: bool = True                # the filter works on scan-matched odometry
    frontend_window: int = param(8, ge=1, le=1000)  # key scans in the local map
    frontend_key_distance: float = param(0.1, **NONNEG, unit="m")  # moved before a new key scan
    frontend_key_angle: float = param(0.05, **NONNEG, unit="rad")  # ... or turned
    # smallest / largest eigenvalue of the match's translational information below which the
    # match is degenerate (a corridor): the odometry is kept along the weak direction
    frontend_degeneracy: float = param(0.02, ge=0.0, le=1.0)
    # the match's real error / the error its curvature predicts (omni_slam.frontend.icp)
    frontend_match_scale: float = param(8.0, gt=0.0)
    frontend_min_inliers: float = param(0.1, ge=0.0, le=1.0)  # share of endpoints matched
    # standard deviation of the particles' motion noise / that of the front end's match
    frontend_noise: float = param(1.0, **NONNEG)
    # where the front end found the scan degenerate (a corridor), the particles' own scan match
    # keeps each particle's predicted pose along the weak direction too
    frontend_hold_degenerate: bool = True
    # --- ours: loop closure on the best particle (omni_slam.loops.closer) ---
    loop_closure: bool = True
    loop_min_path: float = param(10.0, gt=0.0, unit="m")  # driven since a node to close on it
    # ... counted as a detour: the drive from the node to here beyond the straight line, so the
    # approach's scans do not count
    loop_detour: bool = True
    loop_window: float = param(0.05, gt=0.0, unit="m/m")  # search half width per metre driven
    loop_min_inliers: float = param(0.5, ge=0.0, le=1.0)  # share of endpoints on the old map

    def resolve_ranges(self, range_max: float) -> "GMappingParams":
        """Fill maxRange / maxUrange from a scan's ``range_max`` [m] the way slam_gmapping does."""
        max_range = self.maxRange if self.maxRange is not None else range_max - 0.01
        max_urange = self.maxUrange if self.maxUrange is not None else max_range
        return dataclasses.replace(self, maxRange=float(max_range), maxUrange=float(max_urange))

    def rules(self):
        yield self.xmax > self.xmin, "xmax", f"> xmin ({self.xmin}) [m]"
        yield self.ymax > self.ymin, "ymax", f"> ymin ({self.ymin}) [m]"


def from_mapping(values: dict) -> GMappingParams:
    """Build the parameters from a dict (YAML, parameter server); unknown keys are ignored.

    Ints given for float fields are converted; a wrong type raises ValueError naming the field
    (the reader every node uses: :func:`omni_common.params.from_mapping`).
    """
    return common.from_mapping(GMappingParams, values)
