"""Scan-matched odometry: every reading matched against a local map of the last few key scans.

A front end for the particle filter, so that the filter works on an odometry that is as good as
scan matching where the wheels are poor, and as good as the wheels where scan matching is blind.
For each reading:

1. **predict**: the wheel odometry's increment since the previous reading is applied to the
   previous corrected pose; its covariance comes from the odometry error model of
   slam_gmapping (``srr``, ``srt``, ``str``, ``stt``: :class:`omni_slam.filter.motion.MotionModel`),
   widened where the odometry proves worse than that model: per axis of the increment, the
   variance is the model's times the running mean of (innovation / model std)^2 (the
   innovation: the match's own offset from the prediction, the prior's pull taken out), within
   ``ODOMETRY_RATIO`` (at least 1), so a gyro bias or wheel slip that the configured srr..stt
   do not expect cannot pull the matches along;
2. **coarse search** (:mod:`omni_slam.frontend.correlative`), when that covariance is wider than
   the fine matcher's basin (a long step, a poor odometry): every pose within 3 standard deviations
   (capped at ``COARSE_MAX_XY`` / ``COARSE_MAX_TH``) is scored against the blurred local map,
   so a heading error of several degrees at a 1 m step does not trap the matcher;
3. **fine match** (:mod:`omni_slam.frontend.icp`): point-to-line Gauss-Newton from there with the
   prediction as a prior of that covariance; the match's information is its curvature divided
   by ``frontend_match_scale`` squared (how much larger its real error is than the curvature
   says), so the pose is where match and prediction agree, weighted by what each knows;
4. **degeneracy**: where the match's curvature says the scan fixes the pose across a direction
   but not along it (a featureless corridor: smallest over largest eigenvalue of its
   translational information below ``frontend_degeneracy``), the pose along that direction is
   the prediction's, and the match's information along it is dropped;
5. **trust**: a match with too few endpoints near the map (below ``frontend_min_inliers`` of
   them or below ``MIN_INLIERS``: a scan blocked by people, a view of nothing) keeps the
   prediction, with the odometry's error as the innovations have taught it (``ODOMETRY_FIT``:
   narrower than srr..stt where the odometry proved better), the covariance the filter spreads
   its particles by.

A reading becomes a key scan when the corrected pose has moved ``frontend_key_distance`` [m] or
turned ``frontend_key_angle`` [rad] since the last key; the local map holds the last
``frontend_window`` key scans' endpoints and surface normals, in coordinates relative to the
newest key scan.

The result, in the frame of the first reading's odometry pose, has the drift-but-no-jumps
character of wheel odometry, and each increment comes with the covariance of the match (the
inverse of the match's information plus the prior's, the odometry's along a degenerate
direction): the particle filter moves its particles with that noise, scaled by
``frontend_noise`` (:meth:`ScanOdometry.process`), instead of the wheel odometry's srr..stt,
which would scatter them by decimetres and degrees that scan matching already removed.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from omni_common.se2 import compose, relative, wrap_angle
from omni_slam.filter.motion import MotionModel
from omni_slam.frontend import correlative, icp
from omni_slam.frontend.params import FrontendParams

COARSE_RESOLUTION = 0.1         # [m] cells of the coarse search's likelihood grid
COARSE_MAX_XY = 0.6             # [m] half width of the coarse search, at most
COARSE_MAX_TH = np.radians(20)  # [rad] half width of the coarse search's rotations, at most
COARSE_POINTS = 180             # [-] endpoints scored by the coarse search, at most
FINE_BASIN = (0.08, np.radians(2.0))   # [m, rad] 3-sigma below which the coarse search is skipped
MIN_STD = np.array([0.002, 0.002, np.radians(0.1)])  # [m, m, rad] floor of an increment's std
ODOMETRY_LEARNING = 0.05        # [-] weight of the newest innovation in its running mean
# [-] the learnt variance / the model's, at least and at most: the learnt odometry error only
# widens srr..stt (a tight prior on poor odometry pulls the matches towards it; docs/slam.md)
ODOMETRY_RATIO = (1.0, 1e4)
# [-] ... the same running mean kept without the floor of 1, for the covariance of a step the
# scan could not correct: the particle filter spreads its particles by that covariance and its
# own matcher has a basin of a degree or so, while srr..stt's ROS defaults give 0.2 rad per metre
# (docs/slam.md, "How the replay defaults were chosen")
ODOMETRY_FIT = (1e-4, 1e4)
MIN_INLIERS = 20                # [-] endpoints near the map for a match to be trusted, at least


@dataclass(frozen=True)
class FrontEndStep:
    pose: np.ndarray        # (3,) corrected pose
    cov: np.ndarray         # (3, 3) covariance of the increment from the previous reading,
    #                         in the previous corrected pose's frame
    trusted: bool
    degenerate: bool
    # unit xy direction (odometry frame) along which the scan fixed nothing, if degenerate
    weak: np.ndarray | None = None


class ScanOdometry:
    """Incremental scan matcher; :meth:`process` returns the corrected pose of each reading.

    ``params``: the ``frontend_*`` parameters; ``odometry_model``: the wheel odometry's error
    model (srr..stt), the match's prior; ``max_urange`` [m] crops the beams used.
    """

    def __init__(self, params: FrontendParams, odometry_model: MotionModel, angles: np.ndarray,
                 max_urange: float):
        self.params = params
        self.angles = np.asarray(angles, dtype=np.float64)
        self.max_urange = float(max_urange)
        self.odometry_model = odometry_model
        self.keys: deque = deque(maxlen=params.frontend_window)  # (pose, points, normals)
        self.pose: np.ndarray | None = None
        self.odom: np.ndarray | None = None
        self.key_pose: np.ndarray | None = None
        self.pmap: icp.PointMap | None = None
        self.coarse_grid: correlative.LikelihoodGrid | None = None
        self.trusted = self.untrusted = self.degenerate = self.coarse = 0
        self.odometry_ratio = np.ones(3)  # running mean of (innovation / model std)^2
        self.odometry_fit = np.ones(3)    # ... within ODOMETRY_FIT: below 1 too

    def process(self, odom_pose, ranges: np.ndarray,
                angles: np.ndarray | None = None) -> FrontEndStep:
        """Corrected pose of a reading with odometry pose ``odom_pose`` and ``ranges``."""
        odom_pose = np.asarray(odom_pose, dtype=np.float64)
        angles = self.angles if angles is None else np.asarray(angles, dtype=np.float64)
        scan, _ = icp.endpoints(angles, ranges, self.max_urange)
        if self.pose is None:
            self.pose, self.odom = odom_pose.copy(), odom_pose.copy()
            self._add_key(scan, angles)
            return FrontEndStep(self.pose.copy(), np.diag(MIN_STD ** 2), True, False)
        inc = relative(self.odom, odom_pose)
        std = np.maximum(self.odometry_model.noise_std(inc), MIN_STD)
        predicted = compose(self.pose, inc)
        pose, cov, trusted, weak = self._correct(predicted, std, scan)
        if weak is not None:  # key frame -> odometry frame
            weak = _rotation(self.key_pose[2]) @ weak
        self.pose, self.odom = pose, odom_pose.copy()
        if self._moved(self.key_pose, self.pose):
            self._add_key(scan, angles)
        return FrontEndStep(self.pose.copy(), cov, trusted, weak is not None, weak)

    # --- one reading ---
    def _correct(self, predicted: np.ndarray, std: np.ndarray, scan: np.ndarray):
        """(pose, increment covariance, trusted, weak direction in the key frame or None) of
        one reading."""
        p = self.params
        model_std = std
        std = std * np.sqrt(self.odometry_ratio)
        if len(scan) < 3 or self.pmap is None or self.pmap.tree is None:
            return self._untrusted(predicted, model_std)
        local = relative(self.key_pose, predicted)
        rot = np.eye(3)   # the previous pose's frame -> the key frame
        rot[:2, :2] = _rotation(self.pose[2] - self.key_pose[2])
        info = rot @ np.diag(1.0 / std ** 2) @ rot.T   # the prior's information, in the key frame
        start = self._coarse(local, std, scan)
        m = icp.match(self.pmap, scan, start, local, info, scale=p.frontend_match_scale)
        if m is None or m.inliers < max(p.frontend_min_inliers * len(scan), MIN_INLIERS):
            return self._untrusted(predicted, model_std)
        hessian = m.hessian / p.frontend_match_scale ** 2
        est = m.pose.copy()
        weak = icp.degenerate_direction(hessian, p.frontend_degeneracy)
        if weak is not None:  # nothing known along it: the prediction there
            est[:2] -= weak * float(weak @ (est[:2] - local[:2]))
            proj = np.eye(3)
            proj[:2, :2] -= np.outer(weak, weak)
            hessian = proj @ hessian @ proj
            self.degenerate += 1
        self._learn_odometry(rot.T @ _match_innovation(est, local, hessian, info), std,
                             weak is None)
        self.trusted += 1
        post = np.linalg.solve(hessian + info, np.eye(3))
        est[2] = wrap_angle(est[2])
        return compose(self.key_pose, est), rot.T @ post @ rot, True, weak

    def _untrusted(self, predicted: np.ndarray, model_std: np.ndarray):
        """A reading the scan could not correct: the prediction, with the odometry's error as
        learnt (``odometry_fit`` times srr..stt's ``model_std``)."""
        self.untrusted += 1
        cov = np.diag(np.maximum(model_std * np.sqrt(self.odometry_fit), MIN_STD) ** 2)
        return predicted, cov, False, None

    def _learn_odometry(self, error: np.ndarray, std: np.ndarray, with_xy: bool) -> None:
        """Running mean of (innovation / odometry model std)^2, per axis of the increment,
        kept within ODOMETRY_RATIO."""
        ratio = (error / (std / np.sqrt(self.odometry_ratio))) ** 2
        axes = slice(0, 3) if with_xy else slice(2, 3)
        self.odometry_ratio[axes] += ODOMETRY_LEARNING * (ratio[axes] - self.odometry_ratio[axes])
        self.odometry_ratio = np.clip(self.odometry_ratio, *ODOMETRY_RATIO)
        self.odometry_fit[axes] += ODOMETRY_LEARNING * (ratio[axes] - self.odometry_fit[axes])
        self.odometry_fit = np.clip(self.odometry_fit, *ODOMETRY_FIT)

    def _coarse(self, local: np.ndarray, std: np.ndarray, scan: np.ndarray) -> np.ndarray:
        """Start of the fine match: the prediction, or the coarse search's best pose."""
        half_xy = min(3.0 * max(std[0], std[1]), COARSE_MAX_XY)
        half_th = min(3.0 * std[2], COARSE_MAX_TH)
        if half_xy <= FINE_BASIN[0] and half_th <= FINE_BASIN[1]:
            return local
        pts = scan if len(scan) <= COARSE_POINTS else scan[
            np.linspace(0, len(scan) - 1, COARSE_POINTS).astype(int)]
        reach = float(np.percentile(np.hypot(pts[:, 0], pts[:, 1]), 90))
        th_step = COARSE_RESOLUTION / max(reach, 1.0)
        best, score = correlative.search(self.coarse_grid, pts, local, half_xy, half_th, th_step)
        _, at_start = correlative.search(self.coarse_grid, pts, local, 0.0, 0.0, th_step)
        self.coarse += 1
        return local if at_start >= 0.95 * score else best

    # --- key scans ---
    def _moved(self, a: np.ndarray, b: np.ndarray) -> bool:
        d = relative(a, b)
        return bool(np.hypot(d[0], d[1]) >= self.params.frontend_key_distance
                    or abs(d[2]) >= self.params.frontend_key_angle)

    def _add_key(self, scan: np.ndarray, angles: np.ndarray) -> None:
        r = np.hypot(scan[:, 0], scan[:, 1]) if len(scan) else np.zeros(0)
        spacing = 0.1 + 3.0 * r * _resolution(angles)
        normals, valid = icp.surface_normals(scan, spacing)
        self.keys.append((self.pose.copy(), scan, normals, valid))
        self.key_pose = self.pose.copy()
        pts, nrm, allpts = [], [], []
        for pose, s, n, v in self.keys:
            rel = relative(self.key_pose, pose)
            rot = _rotation(rel[2])
            moved = s @ rot.T + rel[:2]
            allpts.append(moved)
            pts.append(moved[v])
            nrm.append(n[v] @ rot.T)
        self.pmap = icp.PointMap(np.concatenate(pts), np.concatenate(nrm))
        every = np.concatenate(allpts)
        self.coarse_grid = (correlative.likelihood_grid(every, COARSE_RESOLUTION,
                                                        COARSE_MAX_XY + 1.0)
                            if len(every) else None)


def _resolution(angles: np.ndarray) -> float:
    return float(np.median(np.abs(np.diff(angles)))) if len(angles) > 1 else 0.0


def _match_innovation(est: np.ndarray, prior: np.ndarray, hessian: np.ndarray,
                      info: np.ndarray) -> np.ndarray:
    """The match's own offset from the prediction, with the prior's pull taken out.

    ICP minimises the scan term plus the prior, so its pose ``est`` lies between the prediction
    ``prior`` and the scan's own optimum m: (H + Omega)(est - prior) = H (m - prior) to first
    order. Learning the odometry's error from est - prior would feed back: a tight prior keeps
    est at the prediction, the learnt error stays small and the prior stays tight, however
    wrong the odometry (a gyro bias followed by the front end). m - prior =
    H^+ (H + Omega)(est - prior), with H's pseudo-inverse (a degenerate direction, projected out
    of H, stays the prediction's)."""
    d = est - prior
    d[2] = wrap_angle(d[2])
    return np.linalg.pinv(hessian, rcond=1e-9, hermitian=True) @ ((hessian + info) @ d)


def _rotation(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def scan_odometry(readings, angles: np.ndarray, params: FrontendParams,
                  odometry_model: MotionModel, max_urange: float):
    """Corrected odometry poses (M, 3) of the iterable ``readings`` (``ranges``, ``odom``)."""
    front = ScanOdometry(params, odometry_model, angles, max_urange)
    steps = [front.process(r.odom, r.ranges, r.angles) for r in readings]
    return np.array([s.pose for s in steps]), front
