"""The parameters of slam_gmapping: one frozen dataclass, ROS names, ROS defaults, units.

Names and defaults are those of the ROS ``slam_gmapping`` node (gmapping 1.4, ROS wiki "gmapping"),
so a YAML file written for it loads unchanged. ``maxRange`` and ``maxUrange`` default to ``None``:
as in slam_gmapping, maxRange is then the first scan's ``range_max - 0.01`` and maxUrange equals
maxRange (:meth:`GMappingParams.resolve_ranges`). ``seed`` (repeatable runs) and ``trace_free``
(particle maps also count the beams crossing a cell, see :mod:`omni_slam.tiles`) are ours;
``linearOdometryReliability`` / ``angularOdometryReliability`` are GMapping's internal scan
matcher settings (not ROS parameters of slam_gmapping), 0 by default as there.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from omni_kinematics import ros_params


@dataclass(frozen=True)
class GMappingParams:
    # --- wrapper (node) parameters ---
    base_frame: str = "base_link"
    map_frame: str = "map"
    odom_frame: str = "odom"
    throttle_scans: int = 1               # process one scan in every n [-]
    map_update_interval: float = 5.0      # [s] between two map recalculations
    transform_publish_period: float = 0.05  # [s] between map->odom broadcasts (0 disables)
    tf_delay: float = 0.05                # [s] tf lookup delay (slam_gmapping: = publish period)
    occ_thresh: float = 0.25              # [-] occupancy above which a cell is published occupied
    # --- laser ---
    maxRange: float | None = None         # [m] beams beyond are discarded (None: range_max - 0.01)
    maxUrange: float | None = None        # [m] usable range, beams cropped to it (None: maxRange)
    # --- scan matcher ---
    sigma: float = 0.05                   # [m^2] endpoint matching: score term exp(-d^2 / sigma)
    kernelSize: int = 1                   # [cells] half width of the correspondence search
    lstep: float = 0.05                   # [m] initial translational optimisation step
    astep: float = 0.05                   # [rad] initial angular optimisation step
    iterations: int = 5                   # [-] step halvings of the hill climber
    lsigma: float = 0.075                 # [m^2] likelihood term -d^2 / lsigma per beam
    ogain: float = 3.0                    # [-] gain smoothing the weights: exp(l / (ogain N))
    lskip: int = 0                        # [-] beams skipped between two used in matching
    minimumScore: float = 0.0             # [-] scan-match score below which odometry is kept
    # --- motion model ---
    srr: float = 0.1                      # [m/m] translation noise per translation
    srt: float = 0.2                      # [rad/m] angular noise per translation
    str: float = 0.1                      # [m/rad] translation noise per rotation
    stt: float = 0.2                      # [rad/rad] angular noise per rotation
    # --- update gating and filter ---
    linearUpdate: float = 1.0             # [m] process a scan after this translation
    angularUpdate: float = 0.5            # [rad] ... or after this rotation
    temporalUpdate: float = -1.0          # [s] ... or after this time (negative: off)
    resampleThreshold: float = 0.5        # [-] resample when Neff < resampleThreshold * particles
    particles: int = 30                   # [-]
    # --- map extent ---
    xmin: float = -100.0                  # [m]
    ymin: float = -100.0                  # [m]
    xmax: float = 100.0                   # [m]
    ymax: float = 100.0                   # [m]
    delta: float = 0.05                   # [m/cell]
    # --- improved proposal sampling around the scan-match optimum ---
    llsamplerange: float = 0.01           # [m] half range of the translational samples
    llsamplestep: float = 0.01            # [m]
    lasamplerange: float = 0.005          # [rad] half range of the angular samples
    lasamplestep: float = 0.005           # [rad]
    # --- ours ---
    seed: int = 0                         # [-] seed of the filter's np.random.Generator
    trace_free: bool = False              # particle maps also count beams crossing cells
    linearOdometryReliability: float = 0.0   # [1/m^2] GMapping's internal odometry gain (0: off)
    angularOdometryReliability: float = 0.0  # [1/rad^2] GMapping's internal odometry gain

    def resolve_ranges(self, range_max: float) -> "GMappingParams":
        """Fill maxRange / maxUrange from a scan's ``range_max`` [m] the way slam_gmapping does."""
        max_range = self.maxRange if self.maxRange is not None else range_max - 0.01
        max_urange = self.maxUrange if self.maxUrange is not None else max_range
        return dataclasses.replace(self, maxRange=float(max_range), maxUrange=float(max_urange))

    def validate(self) -> "GMappingParams":
        """Raise ValueError naming the first bad parameter and its accepted range; return self."""
        for name, ok, accepted in self._checks():
            if not ok:
                raise ValueError(f"parameter {name}={getattr(self, name)!r}: must be {accepted}")
        return self

    def _checks(self):
        pos = "a finite number > 0"
        nonneg = "a finite number >= 0"
        for name in ("sigma", "lstep", "astep", "lsigma", "ogain", "delta", "linearUpdate",
                     "angularUpdate", "transform_publish_period", "map_update_interval"):
            v = getattr(self, name)
            strict = name not in ("transform_publish_period", "linearUpdate", "angularUpdate")
            yield name, _finite(v) and (v > 0 if strict else v >= 0), pos if strict else nonneg
        for name in ("srr", "srt", "str", "stt", "llsamplerange", "lasamplerange", "tf_delay",
                     "minimumScore", "linearOdometryReliability", "angularOdometryReliability"):
            yield name, _finite(getattr(self, name)) and getattr(self, name) >= 0, nonneg
        for name in ("llsamplestep", "lasamplestep"):
            yield name, _finite(getattr(self, name)) and getattr(self, name) > 0, pos
        for name in ("maxRange", "maxUrange"):
            v = getattr(self, name)
            yield name, v is None or (_finite(v) and v > 0), "None or a finite number > 0"
        yield "temporalUpdate", _finite(self.temporalUpdate), "a finite number (< 0: off)"
        yield "occ_thresh", 0.0 <= self.occ_thresh <= 1.0, "in [0, 1]"
        yield "resampleThreshold", 0.0 <= self.resampleThreshold <= 1.0, "in [0, 1]"
        for name, lo, hi in (("particles", 1, 10000), ("kernelSize", 0, 10), ("iterations", 0, 30),
                             ("lskip", 0, 1000), ("throttle_scans", 1, 1000)):
            v = getattr(self, name)
            yield name, _int(v) and lo <= v <= hi, f"an int in [{lo}, {hi}]"
        yield "xmax", self.xmax > self.xmin, "> xmin"
        yield "ymax", self.ymax > self.ymin, "> ymin"
        yield "trace_free", isinstance(self.trace_free, bool), "true or false"
        for name in ("base_frame", "map_frame", "odom_frame"):
            yield name, isinstance(getattr(self, name), str) and bool(getattr(self, name)), \
                "a non-empty frame name"


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def from_mapping(values: dict) -> GMappingParams:
    """Build the parameters from a dict (YAML, parameter server); unknown keys are ignored.

    Ints given for float fields are converted; a wrong type raises ValueError naming the field
    (the reader every node uses: :func:`omni_kinematics.ros_params.from_mapping`).
    """
    return ros_params.from_mapping(GMappingParams, values)
