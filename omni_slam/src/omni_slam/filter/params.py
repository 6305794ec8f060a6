"""The particle filter's parameters: laser, scan matcher, motion model, update gating, map.

Names and defaults are those of the ROS ``slam_gmapping`` node (gmapping 1.4, ROS wiki "gmapping"),
so a YAML file written for it loads unchanged (read flat with the node's other groups,
:class:`omni_slam.params.GMappingParams`). ``maxRange`` and ``maxUrange`` default to ``None``: as
in slam_gmapping, maxRange is then the first scan's ``range_max - 0.01`` and maxUrange equals
maxRange (:meth:`FilterParams.resolve_ranges`). ``seed`` (repeatable runs), ``trace_free``
(particle maps also count the beams crossing a cell, see :mod:`omni_slam.filter.tiles`) and
``clear_no_return`` (no-return beams clear free space, :mod:`omni_slam.filter.grid`) are ours;
``linearOdometryReliability`` / ``angularOdometryReliability`` are GMapping's internal scan
matcher settings (not ROS parameters of slam_gmapping), 0 by default as there. With the front
end on, srr..stt are the wheel odometry's error model that the front end takes as its prior.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from omni_common.params import Params, param
from omni_slam.filter.motion import MotionModel

POS = dict(gt=0.0)
NONNEG = dict(ge=0.0)


@dataclass(frozen=True)
class FilterParams(Params):
    # --- laser ---
    maxRange: float | None = param(None, **POS, unit="m",
            doc='beams beyond are discarded (None: range_max - 0.01)')
    maxUrange: float | None = param(None, **POS, unit="m",
                                    doc='usable range, beams cropped to it (None: maxRange)')
    # --- scan matcher ---
    sigma: float = param(0.05, **POS, unit="m^2",
                         doc='endpoint matching: score exp(-d^2 / sigma)')
    kernelSize: int = param(1, ge=0, le=10, unit="cells", doc='half width of the search')
    lstep: float = param(0.05, **POS, unit="m", doc='initial translational optimisation step')
    astep: float = param(0.05, **POS, unit="rad", doc='initial angular optimisation step')
    iterations: int = param(5, ge=0, le=30, doc='step halvings of the hill climber')
    lsigma: float = param(0.075, **POS, unit="m^2", doc='likelihood term -d^2 / lsigma per beam')
    ogain: float = param(3.0, **POS, doc='gain smoothing the weights: exp(l / (ogain N))')
    lskip: int = param(0, ge=0, le=1000, doc='beams skipped between two used in matching')
    minimumScore: float = param(0.0, **NONNEG, doc='score below which the odometry is kept')
    # --- motion model ---
    srr: float = param(0.1, **NONNEG, unit="m/m", doc='translation noise per translation')
    srt: float = param(0.2, **NONNEG, unit="rad/m", doc='angular noise per translation')
    str: float = param(0.1, **NONNEG, unit="m/rad", doc='translation noise per rotation')
    stt: float = param(0.2, **NONNEG, unit="rad/rad", doc='angular noise per rotation')
    # --- update gating and filter ---
    linearUpdate: float = param(1.0, **NONNEG, unit="m", doc='process a scan after this move')
    angularUpdate: float = param(0.5, **NONNEG, unit="rad",
                                 doc='... or after this rotation')
    temporalUpdate: float = param(-1.0, unit="s", doc='... or after this time (negative: off)')
    resampleThreshold: float = param(0.5, ge=0.0, le=1.0,
                                     doc='resample when Neff < this x particles')
    particles: int = param(30, ge=1, le=10000, doc='number of particles')
    # --- map extent ---
    xmin: float = param(-100.0, unit="m", doc="the initial map's lowest x")
    ymin: float = param(-100.0, unit="m", doc="the initial map's lowest y")
    xmax: float = param(100.0, unit="m", doc="the initial map's highest x")
    ymax: float = param(100.0, unit="m", doc="the initial map's highest y")
    delta: float = param(0.05, **POS, unit="m/cell", doc="the map's resolution")
    # --- improved proposal sampling around the scan-match optimum ---
    llsamplerange: float = param(0.01, **NONNEG, unit="m", doc='half range of the xy samples')
    llsamplestep: float = param(0.01, **POS, unit="m", doc='step of the xy samples')
    lasamplerange: float = param(0.005, **NONNEG, unit="rad",
                                 doc='half range of the angle samples')
    lasamplestep: float = param(0.005, **POS, unit="rad", doc='step of the angle samples')
    # --- ours ---
    seed: int = param(0, doc="seed of the filter's np.random.Generator")
    trace_free: bool = param(False, doc='particle maps also count beams crossing cells')
    # False: as GMapping drops every reading beyond maxRange (a scan of nothing, e.g. a tipped
    # robot, clears nothing)
    clear_no_return: bool = param(False,
            doc='beams with no return (inf, above range_max) mark free cells up to maxUrange')
    linearOdometryReliability: float = param(0.0, **NONNEG, unit="1/m^2",
            doc="GMapping's internal odometry gain of the scan matcher (0: off)")
    angularOdometryReliability: float = param(0.0, **NONNEG, unit="1/rad^2",
            doc="GMapping's internal odometry gain of the scan matcher (0: off)")

    def resolve_ranges(self, range_max: float) -> "FilterParams":
        """Fill maxRange / maxUrange from a scan's ``range_max`` [m] the way slam_gmapping does."""
        max_range = self.maxRange if self.maxRange is not None else range_max - 0.01
        max_urange = self.maxUrange if self.maxUrange is not None else max_range
        return dataclasses.replace(self, maxRange=float(max_range), maxUrange=float(max_urange))

    def motion_model(self) -> MotionModel:
        """The odometry error model of srr..stt."""
        return MotionModel(self.srr, self.srt, self.str, self.stt)

    def rules(self):
        yield self.xmax > self.xmin, "xmax", f"> xmin ({self.xmin}) [m]"
        yield self.ymax > self.ymin, "ymax", f"> ymin ({self.ymin}) [m]"
