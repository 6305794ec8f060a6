"""What the development suite makes from a log with a corrected trajectory: odometry and relations.

The corrected CARMEN logs carry the true laser pose of every scan and no raw odometry. The suite
(``bench/slam_suite.py``) needs both a wheel odometry to give the SLAM and ground-truth relations
to score it (:mod:`omni_eval.trajectory_metrics`), so both are made here from the true poses,
fixed by a seed.

**Odometry** (:class:`WheelNoise`, :func:`corrupt_odometry`): the true increment between two
readings, (dx, dy, dth) in the frame of the older one with length d = |(dx, dy)|, becomes

    dx' = (1 + scale) dx + n_x,   dy' = (1 + scale) dy + n_y,    n_x, n_y ~ N(0, trans_noise^2 d)
    dth' = (1 + turn_scale) dth + heading_bias d + n_th,
                                 n_th ~ N(0, turn_noise^2 |dth| + drift_noise^2 d)

and the odometry is the chain of those increments from the first true pose: a systematic
scale error of the wheel radius (``scale``), of the wheel base (``turn_scale``), a heading that
drifts with the distance driven (``heading_bias``, unequal wheel radii), and random walks whose
variance grows per metre and per radian, so the noise does not depend on how often the log was
sampled. ``MILD`` is a calibrated base, ``HARD`` an uncalibrated one (see their comments).

**Relations** (:func:`make_relations`), made as those published with the Intel log are: pairs of
readings close in time (every reading with the next one) and pairs far apart in time that see the
same place: readings i < j with at least ``loop_path`` [m] driven between them, at most
``loop_distance`` [m] apart, whose scans overlap (at least ``min_overlap`` of j's endpoints within
``overlap_radius`` [m] of one of i's, both at the true poses). Each later reading j keeps at most
one such partner (drawn from the seeded generator among the overlapping ones), and at most as many
loop pairs are kept as there are close ones (a seeded draw), so every log weighs local accuracy and
loop closure alike. A relation is ``t1 t2 x y z roll pitch yaw`` with the true pose at t2 in the
frame of the true pose at t1 (z, roll, pitch 0), the format of ``intel.relations``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.params import Params, param
from omni_common.se2 import beam_endpoints, compose, relative, wrap_angle


@dataclass(frozen=True)
class WheelNoise(Params):
    """A seeded wheel-odometry error model (see the module docstring)."""

    scale: float = param(0.0, ge=-0.5, le=0.5)            # translation scale error [-]
    turn_scale: float = param(0.0, ge=-0.5, le=0.5)       # rotation scale error [-]
    heading_bias: float = param(0.0, ge=-0.1, le=0.1, unit="rad/m")  # heading drift per metre
    trans_noise: float = param(0.0, ge=0.0, le=1.0, unit="m/sqrt(m)")
    turn_noise: float = param(0.0, ge=0.0, le=1.0, unit="rad/sqrt(rad)")
    drift_noise: float = param(0.0, ge=0.0, le=1.0, unit="rad/sqrt(m)")


# A calibrated base: wheel radius and base known to 0.5 %, heading drift 0.05 deg/m
# (about 1 deg a minute at 0.3 m/s), 1 cm per sqrt(m), 0.5 deg per sqrt(rad), 0.1 deg per sqrt(m).
MILD = WheelNoise(scale=0.005, turn_scale=0.005, heading_bias=np.radians(0.05),
                  trans_noise=0.01, turn_noise=np.radians(0.5), drift_noise=np.radians(0.1))
# An uncalibrated base: 3 % scale errors, heading drift 0.25 deg/m (4.5 deg a minute at
# 0.3 m/s), 3 cm per sqrt(m), 2 deg per sqrt(rad), 0.5 deg per sqrt(m).
HARD = WheelNoise(scale=0.03, turn_scale=-0.03, heading_bias=np.radians(0.25),
                  trans_noise=0.03, turn_noise=np.radians(2.0), drift_noise=np.radians(0.5))
LEVELS = {"mild": MILD, "hard": HARD}


def corrupt_odometry(truth: np.ndarray, noise: WheelNoise,
                     rng: np.random.Generator) -> np.ndarray:
    """Odometry poses (M, 3) from true poses (M, 3): corrupted increments chained from truth[0]."""
    truth = np.asarray(truth, dtype=np.float64)
    if len(truth) < 2:
        return truth.copy()
    inc = relative(truth[:-1], truth[1:])
    d = np.hypot(inc[:, 0], inc[:, 1])
    turn = np.abs(inc[:, 2])
    out = np.empty_like(inc)
    out[:, :2] = (1.0 + noise.scale) * inc[:, :2]
    out[:, :2] += rng.standard_normal((len(inc), 2)) * (noise.trans_noise * np.sqrt(d))[:, None]
    th_std = np.sqrt(noise.turn_noise ** 2 * turn + noise.drift_noise ** 2 * d)
    out[:, 2] = ((1.0 + noise.turn_scale) * inc[:, 2] + noise.heading_bias * d
                 + rng.standard_normal(len(inc)) * th_std)
    poses = np.empty_like(truth)
    poses[0] = truth[0]
    for k in range(len(inc)):
        poses[k + 1] = compose(poses[k], out[k])
    return poses


@dataclass(frozen=True)
class RelationRule(Params):
    """Which pairs of readings become relations (see the module docstring)."""

    loop_path: float = param(20.0, gt=0.0, unit="m")       # driven between a loop pair, at least
    loop_distance: float = param(2.0, gt=0.0, unit="m")    # apart, at most
    min_overlap: float = param(0.5, gt=0.0, le=1.0)        # share of j's endpoints near i's
    overlap_radius: float = param(0.2, gt=0.0, unit="m")
    overlap_range: float = param(20.0, gt=0.0, unit="m")   # endpoints used for the overlap
    candidates: int = param(8, ge=1)                       # partners tried per later reading


def make_relations(stamps: np.ndarray, truth: np.ndarray, angles: np.ndarray, ranges: list,
                   rng: np.random.Generator, rule: RelationRule | None = None) -> np.ndarray:
    """Relations (K, 8) ``t1 t2 x y z roll pitch yaw`` from the true laser poses of a log."""
    rule = rule or RelationRule()
    truth = np.asarray(truth, dtype=np.float64)
    n = len(truth)
    close = [(k, k + 1) for k in range(n - 1)]
    loops = _loop_pairs(truth, angles, ranges, rng, rule)
    if len(loops) > len(close):
        loops = [loops[i] for i in np.sort(rng.choice(len(loops), len(close), replace=False))]
    pairs = np.array(close + loops, dtype=np.int64).reshape(-1, 2)
    rel = relative(truth[pairs[:, 0]], truth[pairs[:, 1]])
    out = np.zeros((len(pairs), 8))
    out[:, 0], out[:, 1] = stamps[pairs[:, 0]], stamps[pairs[:, 1]]
    out[:, 2], out[:, 3], out[:, 7] = rel[:, 0], rel[:, 1], wrap_angle(rel[:, 2])
    return out


def _loop_pairs(truth, angles, ranges, rng, rule: RelationRule) -> list:
    from scipy.spatial import cKDTree
    path = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(truth[:, :2], axis=0).T))])
    points = [_endpoints(truth[k], angles, ranges[k], rule.overlap_range)
              for k in range(len(truth))]
    trees: dict = {}
    near = cKDTree(truth[:, :2]).query_ball_point(truth[:, :2], rule.loop_distance)
    pairs = []
    for j in range(len(truth)):
        cands = [i for i in near[j] if path[j] - path[i] >= rule.loop_path]
        if not cands or len(points[j]) == 0:
            continue
        cands = rng.permutation(cands)[:rule.candidates]
        good = []
        for i in cands:
            if len(points[i]) == 0:
                continue
            if i not in trees:
                trees[i] = cKDTree(points[i])
            d, _ = trees[i].query(points[j], distance_upper_bound=rule.overlap_radius)
            if np.mean(np.isfinite(d)) >= rule.min_overlap:
                good.append(int(i))
        if good:
            pairs.append((good[int(rng.integers(len(good)))], j))
    return pairs


def _endpoints(pose, angles, ranges, max_range: float) -> np.ndarray:
    r = np.asarray(ranges, dtype=np.float64)
    ok = np.isfinite(r) & (r > 0.0) & (r < max_range)
    return beam_endpoints(pose, np.asarray(angles)[ok], r[ok])
