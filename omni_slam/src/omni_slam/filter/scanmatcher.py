"""GMapping's scan matcher: endpoint likelihood, score, and the hill-climbing optimiser.

For a laser pose, each used beam's endpoint is looked up in a particle's endpoint map
(:mod:`omni_slam.filter.tiles`): within ``kernelSize`` cells of the endpoint's cell, a cell counts
as a correspondence if its occupancy n / visits exceeds 0.1 while that of the cell ``sqrt(2) delta``
back along the beam is below 0.1 or unknown (the surface faces the laser). ``d`` is the
distance from the endpoint to the nearest such cell's
mean endpoint. As in GMapping, ``sigma`` and ``lsigma`` divide the squared distance directly:

    score      = sum over matched beams of exp(-d^2 / sigma)
    likelihood = sum over beams of (-d^2 / lsigma if matched else -0.5 / lsigma)

The optimiser climbs the score from the odometry pose with steps of ``lstep`` [m] and ``astep``
[rad] along +-x, +-y, +-theta (world axes), halving the steps when no move improves the score,
until it has halved ``iterations`` times. As in GMapping, the score of a candidate may be
weighted by an odometry gain that penalises moving away from the start pose
(``linearOdometryReliability``, ``angularOdometryReliability``; 0 = off, GMapping's default).
Everything is compiled with numba; particles run in parallel threads (the maps are only read).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from omni_slam.filter.tiles import TILE, TILE_SHIFT, TileMaps

FREE_CELL_RATIO = np.sqrt(2.0)
NULL_LIKELIHOOD = -0.5
FULLNESS = 0.1  # occupancy n / visits above which a cell is a correspondence


@dataclass(frozen=True)
class Beams:
    """The beams of one scan used by the matcher: unit directions in the laser frame, ranges [m]."""

    cos: np.ndarray
    sin: np.ndarray
    ranges: np.ndarray


def usable_beams(angles: np.ndarray, ranges: np.ndarray, max_range: float, max_urange: float,
                 skip: int = 0) -> Beams:
    """Beams with an endpoint: finite, 0 < r <= maxRange and r < maxUrange; every (skip+1)-th.

    The skip counts beam indices from ``skip`` (GMapping's ``lskip`` counter).
    """
    angles = np.asarray(angles, dtype=np.float64)
    ranges = np.asarray(ranges, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(ranges) & (ranges > 0.0) & (ranges <= max_range) & (ranges < max_urange)
    if skip > 0:
        ok &= (np.arange(len(ranges)) % (skip + 1)) == skip
    return Beams(np.cos(angles[ok]), np.sin(angles[ok]), ranges[ok].copy())


def mapping_beams(angles: np.ndarray, ranges: np.ndarray, max_range: float,
                  max_urange: float, clear_no_return: bool = False) -> tuple[Beams, np.ndarray]:
    """Beams to register in a map, cropped to maxUrange, and which of them hit something.

    Dropped: NaN, r <= 0, r > maxRange (so no return, +inf, unless ``clear_no_return``).
    maxUrange <= r <= maxRange, and +inf with ``clear_no_return``: cropped, no hit.
    """
    angles = np.asarray(angles, dtype=np.float64)
    ranges = np.asarray(ranges, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        keep = (ranges > 0.0) & (ranges <= max_range)
        if clear_no_return:
            keep |= np.isposinf(ranges)
    r = ranges[keep]
    hit = r < max_urange
    return Beams(np.cos(angles[keep]), np.sin(angles[keep]), np.minimum(r, max_urange)), hit


@dataclass(frozen=True)
class ScanMatcher:
    sigma: float = 0.05        # [m^2]
    kernelSize: int = 1        # [cells]
    lstep: float = 0.05        # [m]
    astep: float = 0.05        # [rad]
    iterations: int = 5        # [-]
    lsigma: float = 0.075      # [m^2]
    minimumScore: float = 0.0  # [-]
    linearOdometryReliability: float = 0.0   # [1/m^2] score x exp(-k |moved|^2) (0: off)
    angularOdometryReliability: float = 0.0  # [1/rad^2] score x exp(-k turned^2) (0: off)

    def score(self, maps: TileMaps, particle: int, poses: np.ndarray, beams: Beams):
        """Score and log-likelihood of laser ``poses`` (K, 3) in one particle's map: (K,), (K,)."""
        poses = np.ascontiguousarray(np.atleast_2d(poses), dtype=np.float64)
        return _score_many(maps.tables[particle], maps.pool, *maps.geometry, poses, beams.cos,
                           beams.sin, beams.ranges, self.sigma, self.lsigma, self.kernelSize)

    def match(self, maps: TileMaps, poses: np.ndarray, beams: Beams):
        """Optimise every particle's laser pose in its own map.

        Returns (poses (P, 3), score (P,), likelihood (P,)): the optimum where its score exceeds
        ``minimumScore``, else the given pose; score and likelihood are at the returned pose.
        """
        poses = np.ascontiguousarray(poses, dtype=np.float64)
        return _match_all(maps.tables, maps.pool, *maps.geometry, poses, beams.cos, beams.sin,
                          beams.ranges, self.sigma, self.lsigma, self.kernelSize, self.lstep,
                          self.astep, self.iterations, self.minimumScore,
                          self.linearOdometryReliability, self.angularOdometryReliability)

    def likelihoods(self, maps: TileMaps, poses: np.ndarray, offsets: np.ndarray, beams: Beams):
        """Log-likelihood of ``poses[p] + offsets[k]`` for every particle p: (P, K)."""
        return _like_offsets(maps.tables, maps.pool, *maps.geometry,
                             np.ascontiguousarray(poses, dtype=np.float64),
                             np.ascontiguousarray(offsets, dtype=np.float64), beams.cos,
                             beams.sin, beams.ranges, self.sigma, self.lsigma, self.kernelSize)


@numba.njit(cache=True, inline="always")
def _cell(table, pool, ix, iy, nx, ny):
    """(n, sum offset x, sum offset y, visits) of cell (ix, iy); zeros where nothing was seen."""
    if ix < 0 or iy < 0 or ix >= nx or iy >= ny:
        return 0.0, 0.0, 0.0, 0.0
    t = table[iy >> TILE_SHIFT, ix >> TILE_SHIFT]
    if t < 0:
        return 0.0, 0.0, 0.0, 0.0
    ly, lx = iy & (TILE - 1), ix & (TILE - 1)
    return pool[t, ly, lx, 0], pool[t, ly, lx, 1], pool[t, ly, lx, 2], pool[t, ly, lx, 3]


@numba.njit(cache=True)
def _score_pose(table, pool, xmin, ymin, delta, nx, ny, x, y, th, cos_b, sin_b, ranges,
                sigma, lsigma, kernel):
    c, s = np.cos(th), np.sin(th)
    free_d = FREE_CELL_RATIO * delta
    no_hit = NULL_LIKELIHOOD / lsigma
    score = 0.0
    like = 0.0
    for i in range(ranges.shape[0]):
        dx = c * cos_b[i] - s * sin_b[i]
        dy = s * cos_b[i] + c * sin_b[i]
        hx = x + ranges[i] * dx
        hy = y + ranges[i] * dy
        gx = (hx - xmin) / delta
        gy = (hy - ymin) / delta
        ihx, ihy = int(np.floor(gx)), int(np.floor(gy))
        ofx = int(np.floor(gx - free_d * dx / delta)) - ihx
        ofy = int(np.floor(gy - free_d * dy / delta)) - ihy
        best = np.inf
        for ky in range(-kernel, kernel + 1):
            for kx in range(-kernel, kernel + 1):
                cx, cy = ihx + kx, ihy + ky
                n, ax, ay, v = _cell(table, pool, cx, cy, nx, ny)
                if not (n > FULLNESS * v) or n <= 0.0:
                    continue
                nf, _, _, vf = _cell(table, pool, cx + ofx, cy + ofy, nx, ny)
                if vf > 0.0 and not (nf < FULLNESS * vf):
                    continue
                mx = xmin + (cx + 0.5) * delta + ax / n
                my = ymin + (cy + 0.5) * delta + ay / n
                d2 = (hx - mx) ** 2 + (hy - my) ** 2
                if d2 < best:
                    best = d2
        if best < np.inf:
            score += np.exp(-best / sigma)
            like += -best / lsigma
        else:
            like += no_hit
    return score, like


@numba.njit(cache=True, inline="always")
def _odo_gain(x0, y0, th0, x, y, th, lin_rel, ang_rel):
    """GMapping's odometry gain: exp(-ang_rel dtheta^2) exp(-lin_rel |dxy|^2) (1 if rel = 0)."""
    g = 1.0
    if ang_rel > 0.0:
        dth = np.arctan2(np.sin(th0 - th), np.cos(th0 - th))
        g *= np.exp(-ang_rel * dth * dth)
    if lin_rel > 0.0:
        g *= np.exp(-lin_rel * ((x0 - x) ** 2 + (y0 - y) ** 2))
    return g


@numba.njit(cache=True)
def _optimize(table, pool, xmin, ymin, delta, nx, ny, x0, y0, th0, cos_b, sin_b, ranges,
              sigma, lsigma, kernel, lstep, astep, iterations, lin_rel, ang_rel):
    cx, cy, ct = x0, y0, th0
    cur, _ = _score_pose(table, pool, xmin, ymin, delta, nx, ny, cx, cy, ct, cos_b, sin_b,
                         ranges, sigma, lsigma, kernel)
    ld, ad = lstep, astep
    refinement = 0
    best = -1.0
    while True:
        if best >= cur:
            refinement += 1
            ld *= 0.5
            ad *= 0.5
        best = cur
        bx, by, bt = cx, cy, ct
        for move in range(6):
            px, py, pt = cx, cy, ct
            if move == 0:
                px += ld
            elif move == 1:
                px -= ld
            elif move == 2:
                py -= ld
            elif move == 3:
                py += ld
            elif move == 4:
                pt -= ad
            else:
                pt += ad
            sc, _ = _score_pose(table, pool, xmin, ymin, delta, nx, ny, px, py, pt, cos_b,
                                sin_b, ranges, sigma, lsigma, kernel)
            sc *= _odo_gain(x0, y0, th0, px, py, pt, lin_rel, ang_rel)
            if sc > cur:
                cur = sc
                bx, by, bt = px, py, pt
        cx, cy, ct = bx, by, bt
        if not (cur > best or refinement < iterations):
            break
    return cx, cy, ct, cur


@numba.njit(cache=True, parallel=True)
def _match_all(tables, pool, xmin, ymin, delta, nx, ny, poses, cos_b, sin_b, ranges, sigma,
               lsigma, kernel, lstep, astep, iterations, min_score, lin_rel, ang_rel):
    n = poses.shape[0]
    out = poses.copy()
    scores = np.zeros(n)
    likes = np.zeros(n)
    for p in numba.prange(n):
        x, y, t, sc = _optimize(tables[p], pool, xmin, ymin, delta, nx, ny, poses[p, 0],
                                poses[p, 1], poses[p, 2], cos_b, sin_b, ranges, sigma, lsigma,
                                kernel, lstep, astep, iterations, lin_rel, ang_rel)
        if sc > min_score:
            out[p, 0], out[p, 1], out[p, 2] = x, y, t
        scores[p], likes[p] = _score_pose(tables[p], pool, xmin, ymin, delta, nx, ny, out[p, 0],
                                          out[p, 1], out[p, 2], cos_b, sin_b, ranges, sigma,
                                          lsigma, kernel)
    return out, scores, likes


@numba.njit(cache=True)
def _score_many(table, pool, xmin, ymin, delta, nx, ny, poses, cos_b, sin_b, ranges, sigma,
                lsigma, kernel):
    k = poses.shape[0]
    scores = np.zeros(k)
    likes = np.zeros(k)
    for j in range(k):
        scores[j], likes[j] = _score_pose(table, pool, xmin, ymin, delta, nx, ny, poses[j, 0],
                                          poses[j, 1], poses[j, 2], cos_b, sin_b, ranges,
                                          sigma, lsigma, kernel)
    return scores, likes


@numba.njit(cache=True, parallel=True)
def _like_offsets(tables, pool, xmin, ymin, delta, nx, ny, poses, offsets, cos_b, sin_b, ranges,
                  sigma, lsigma, kernel):
    n, k = poses.shape[0], offsets.shape[0]
    likes = np.zeros((n, k))
    for p in numba.prange(n):
        for j in range(k):
            _, likes[p, j] = _score_pose(tables[p], pool, xmin, ymin, delta, nx, ny,
                                         poses[p, 0] + offsets[j, 0], poses[p, 1] + offsets[j, 1],
                                         poses[p, 2] + offsets[j, 2], cos_b, sin_b, ranges,
                                         sigma, lsigma, kernel)
    return likes
