"""Scan-matched odometry: every reading matched against a local map of the last few key scans.

A front end for the particle filter when the wheel odometry is poor (the Intel log's heading drifts
by about 1.4 deg between two readings a second apart). For each reading the odometry increment
since the previous reading is applied to the previous corrected pose, and the scan is then
matched (:class:`omni_slam.scanmatcher.ScanMatcher`, GMapping's score and hill climber) against an
endpoint map (:class:`omni_slam.tiles.TileMaps`, one "particle") built from the last ``window``
key scans at their corrected poses. A reading becomes a key scan when the corrected pose has moved
``key_distance`` [m] or turned ``key_angle`` [rad] since the last key scan. A match whose score is
below ``min_score_ratio`` times the number of usable beams (too few correspondences: a scan
blocked by people, a featureless view) is not trusted: the reading keeps the odometry increment.

The result is a corrected odometry, in the frame of the first reading's odometry pose, with the
same drift-but-no-jumps character as wheel odometry; the particle filter then works on it as on
any odometry (its readings between updates are placed by it). The local map is held in
coordinates relative to the newest key scan, so its extent only has to cover the sensor's range.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from omni_common.params import Params, param
from omni_common.se2 import compose, relative
from omni_slam.scanmatcher import ScanMatcher, mapping_beams, usable_beams
from omni_slam.tiles import TileMaps


@dataclass(frozen=True)
class ScanOdometryParams(Params):
    window: int = param(8, ge=1, le=1000)               # key scans in the local map
    # translation / rotation after which a reading becomes a key scan
    key_distance: float = param(0.1, ge=0.0, unit="m")
    key_angle: float = param(0.05, ge=0.0, unit="rad")
    delta: float = param(0.05, gt=0.0, unit="m/cell")   # local map resolution
    sigma: float = param(0.002, gt=0.0, unit="m^2")     # matcher score exp(-d^2 / sigma)
    kernelSize: int = param(1, ge=0, le=10, unit="cells")
    lstep: float = param(0.05, gt=0.0, unit="m")
    astep: float = param(0.05, gt=0.0, unit="rad")
    iterations: int = param(5, ge=0, le=30)
    # pull towards the odometry prediction
    linearOdometryReliability: float = param(3.0, ge=0.0, unit="1/m^2")
    min_score_ratio: float = param(0.2, ge=0.0)  # trusted match: score >= ratio x usable beams
    # half size of the local map (beams beyond are ignored)
    max_extent: float = param(40.0, gt=0.0, unit="m")


class ScanOdometry:
    """Incremental scan matcher; :meth:`process` returns the corrected pose of each reading."""

    def __init__(self, params: ScanOdometryParams, angles: np.ndarray, max_range: float,
                 max_urange: float):
        self.params = p = params.validate()
        self.angles = np.asarray(angles, dtype=np.float64)
        self.max_range, self.max_urange = float(max_range), float(max_urange)
        self.matcher = ScanMatcher(p.sigma, p.kernelSize, p.lstep, p.astep, p.iterations,
                                   linearOdometryReliability=p.linearOdometryReliability)
        e = p.max_extent
        self.map = TileMaps(1, -e, -e, e, e, p.delta, capacity=256)
        self.keys: deque = deque(maxlen=p.window)   # (pose, mapping beams)
        self.pose: np.ndarray | None = None
        self.odom: np.ndarray | None = None
        self.key_pose: np.ndarray | None = None
        self.trusted = self.untrusted = 0

    def process(self, odom_pose, ranges: np.ndarray) -> np.ndarray:
        """Corrected pose (3,) of a reading with odometry pose ``odom_pose`` and ``ranges``."""
        odom_pose = np.asarray(odom_pose, dtype=np.float64)
        ranges = np.asarray(ranges, dtype=np.float64)
        if self.pose is None:
            self.pose = odom_pose.copy()
        else:
            predicted = compose(self.pose, relative(self.odom, odom_pose))
            self.pose = self._match(predicted, ranges)
        self.odom = odom_pose.copy()
        if self.key_pose is None or self._moved(self.key_pose, self.pose):
            self._add_key(ranges)
        return self.pose.copy()

    def _moved(self, a: np.ndarray, b: np.ndarray) -> bool:
        d = relative(a, b)
        return bool(np.hypot(d[0], d[1]) >= self.params.key_distance
                    or abs(d[2]) >= self.params.key_angle)

    def _match(self, predicted: np.ndarray, ranges: np.ndarray) -> np.ndarray:
        beams = usable_beams(self.angles, ranges, self.max_range, self.max_urange)
        beams = _within(beams, self.params.max_extent)
        if len(beams.ranges) == 0:
            self.untrusted += 1
            return predicted
        local = relative(self.key_pose, predicted)[None]
        optimum, score, _ = self.matcher.match(self.map, local, beams)
        if score[0] < self.params.min_score_ratio * len(beams.ranges):
            self.untrusted += 1
            return predicted
        self.trusted += 1
        return compose(self.key_pose, optimum[0])

    def _add_key(self, ranges: np.ndarray) -> None:
        beams, hit = mapping_beams(self.angles, ranges, self.max_range, self.max_urange)
        self.keys.append((self.pose.copy(), beams, hit))
        self.key_pose = self.pose.copy()
        self.map.clear()
        for pose, b, h in self.keys:
            local = relative(self.key_pose, pose)[None]
            self.map.register(local, b.cos, b.sin, b.ranges, h)


def _within(beams, extent: float):
    """Beams shorter than the local map's half size (the rest cannot be looked up)."""
    keep = beams.ranges < extent
    if keep.all():
        return beams
    return type(beams)(beams.cos[keep], beams.sin[keep], beams.ranges[keep])


def scan_odometry(readings, angles: np.ndarray, params: ScanOdometryParams, max_range: float,
                  max_urange: float) -> tuple[np.ndarray, ScanOdometry]:
    """Corrected odometry poses (M, 3) of the iterable ``readings`` (``ranges``, ``odom``)."""
    front = ScanOdometry(params, angles, max_range, max_urange)
    poses = np.array([front.process(r.odom, r.ranges) for r in readings])
    return poses, front
