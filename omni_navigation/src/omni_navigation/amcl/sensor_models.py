"""Laser models of ROS amcl: likelihood field (plain and "prob" with beam skipping) and beam model.

Every model maps particle poses (N, 3) [m, m, rad] in the map frame and one prepared scan to the
*log* of the factor each particle's weight is multiplied by (ROS amcl multiplies the weight by
``p = 1 + sum_beams pz^3``; the ``prob`` variant by ``prod_beams pz``). Logs keep the product of
many beams from underflowing. The laser's pose in the robot base frame is part of the scan.

Hot path (likelihood field): the per-cell beam likelihood ``pz^3`` is tabulated once per map and
range_max on a grid padded by one off-map cell, so the update is one small matrix product (all
beam end points of all particles, in cell units), a rounding to integers, a clip onto the
padding and one gather; no per-particle or per-beam Python loop.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import distance_transform_edt

from omni_common.bresenham import minor_steps
from omni_common.se2 import beam_endpoints, transform_points

from .map_model import OccupancyMap

_ROUND_MAGIC = np.float32(1.5 * 2 ** 23)  # float32 spacing 1 in [2^23, 2^24)
_ROUND_MAGIC_BITS = np.int32(0x4B400000)  # its bit pattern
_CELL_LIMIT = 2.0 ** 20  # [cells] |position| clamp keeping end points within +-2^22


@dataclass(frozen=True)
class Scan:
    """A laser scan as the models use it (laser frame angles) and the laser's pose on the robot.

    ranges [m] may hold inf / nan / out-of-range values; ``prepare_scan`` cleans them.
    """

    ranges: np.ndarray
    angles: np.ndarray  # [rad] bearing of each beam in the laser frame
    range_min: float  # [m]
    range_max: float  # [m]
    laser_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m, m, rad] in the base frame


def prepare_scan(scan: Scan, max_beams: int) -> Scan:
    """Select at most ``max_beams`` beams evenly (ROS's step) and normalise their ranges.

    NaN beams are dropped; readings below range_min, beyond range_max or infinite are set to
    range_max ("no return"), which the likelihood field skips and the beam model scores as z_max.
    """
    n = len(scan.ranges)
    step = max(1, (n - 1) // max(max_beams - 1, 1))
    idx = np.arange(0, n, step)[:max_beams]
    r = np.asarray(scan.ranges, dtype=float)[idx]
    a = np.asarray(scan.angles, dtype=float)[idx]
    keep = ~np.isnan(r)
    r, a = r[keep], a[keep]
    r = np.where((r < scan.range_min) | (r > scan.range_max), scan.range_max, r)
    return Scan(r, a, scan.range_min, scan.range_max, scan.laser_pose)


def _endpoints_in_base(scan: Scan, ranges: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(2, B) beam end points in the robot base frame."""
    return beam_endpoints(scan.laser_pose, angles, ranges).T


class _FieldGrid:
    """Distance field of a map [m] (capped at max_dist) on a grid padded by one off-map cell."""

    def __init__(self, occ_map: OccupancyMap, max_dist: float):
        occupied = occ_map.occupied
        if occupied.any():
            dist = distance_transform_edt(~occupied) * occ_map.resolution
        else:
            dist = np.full(occupied.shape, max_dist)
        self.distance = np.minimum(dist, max_dist)
        self.padded = np.pad(self.distance, 1, constant_values=max_dist)
        self.map = occ_map
        self.max_dist = max_dist

    def flat_indices(self, poses: np.ndarray, end_base: np.ndarray) -> np.ndarray:
        """(N, B) flat indices into ``padded`` of every particle's beam end points.

        The end points come from one (2N, 3) x (3, B) float32 product, in cell units shifted by
        -0.5; adding 1.5 * 2^23 then rounds them to integers in the float's mantissa (floor of
        the unshifted value), read by a view as int32: cheaper than ``astype``. Positions are
        clamped to +-2^20 cells first, far beyond any map plus range, to stay in the exact range.
        """
        m = self.map
        inv = 1.0 / m.resolution
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        # +1: the padding; -0.5: round-to-nearest below gives the floor
        gx0 = np.clip((poses[:, 0] - m.origin_x) * inv + 0.5, -_CELL_LIMIT, _CELL_LIMIT)
        gy0 = np.clip((poses[:, 1] - m.origin_y) * inv + 0.5, -_CELL_LIMIT, _CELL_LIMIT)
        n = len(poses)
        rot = np.empty((2 * n, 3), dtype=np.float32)
        rot[:n, 0], rot[:n, 1], rot[:n, 2] = c, -s, gx0
        rot[n:, 0], rot[n:, 1], rot[n:, 2] = s, c, gy0
        ends = np.empty((3, end_base.shape[1]), dtype=np.float32)
        ends[:2] = end_base * inv
        ends[2] = 1.0
        g = rot @ ends
        g += _ROUND_MAGIC
        cells = g.view(np.int32)
        cells -= _ROUND_MAGIC_BITS
        ix, iy = cells[:n], cells[n:]
        np.clip(ix, 0, m.width + 1, out=ix)  # off the map: onto the padding
        np.clip(iy, 0, m.height + 1, out=iy)
        iy *= m.width + 2
        iy += ix
        return iy


@dataclass
class LikelihoodFieldModel:
    """ROS amcl's ``likelihood_field`` model (Probabilistic Robotics table 6.3, ROS's pz^3 sum).

    pz = z_hit * exp(-d^2 / (2 sigma_hit^2)) + z_rand / range_max, d = distance [m] from the beam
    end point to the nearest occupied cell centre, capped at ``max_dist`` (off-map: max_dist).
    Beams at range_max (no return) are skipped.
    """

    occ_map: OccupancyMap
    z_hit: float = 0.95
    z_rand: float = 0.05
    sigma_hit: float = 0.2  # [m]
    max_dist: float = 2.0  # [m] laser_likelihood_max_dist
    _grid: _FieldGrid = field(init=False, repr=False)
    _tables: dict = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self):
        self._grid = _FieldGrid(self.occ_map, self.max_dist)

    @property
    def distance_field(self) -> np.ndarray:
        """(height, width) distance [m] from each cell centre to the nearest occupied one."""
        return self._grid.distance

    def beam_pz(self, dist: np.ndarray, range_max: float) -> np.ndarray:
        return (self.z_hit * np.exp(-dist ** 2 / (2.0 * self.sigma_hit ** 2))
                + self.z_rand / range_max)

    def _table(self, range_max: float) -> np.ndarray:
        key = float(range_max)
        if key not in self._tables:
            self._tables[key] = (self.beam_pz(self._grid.padded, key) ** 3).astype(
                np.float32).ravel()
        return self._tables[key]

    def _end_cells(self, poses: np.ndarray, scan: Scan) -> np.ndarray | None:
        """Flat field indices (N, hits) of every particle's beam end points; None: no hit."""
        hits = scan.ranges < scan.range_max
        if not hits.any():
            return None
        ends = _endpoints_in_base(scan, scan.ranges[hits], scan.angles[hits])
        return self._grid.flat_indices(poses, ends)

    def log_likelihood(self, poses: np.ndarray, scan: Scan) -> np.ndarray:
        idx = self._end_cells(poses, scan)
        if idx is None:
            return np.zeros(len(poses))
        p = 1.0 + self._table(scan.range_max).take(idx).sum(axis=1, dtype=np.float64)
        return np.log(p)


@dataclass
class LikelihoodFieldProbModel(LikelihoodFieldModel):
    """ROS amcl's ``likelihood_field_prob``: log p = sum_beams log pz, optional beam skipping.

    With ``do_beamskip``, a beam is used only if at least ``beam_skip_threshold`` of the particles
    put its end point within ``beam_skip_distance`` of an obstacle; if more than
    ``beam_skip_error_threshold`` of the beams would be skipped, all are used.
    """

    do_beamskip: bool = False
    beam_skip_distance: float = 0.5  # [m]
    beam_skip_threshold: float = 0.3
    beam_skip_error_threshold: float = 0.9

    def _log_table(self, range_max: float) -> np.ndarray:
        key = ("log", float(range_max))
        if key not in self._tables:
            self._tables[key] = np.log(self.beam_pz(self._grid.padded, range_max)).astype(
                np.float32).ravel()
        return self._tables[key]

    def log_likelihood(self, poses: np.ndarray, scan: Scan) -> np.ndarray:
        idx = self._end_cells(poses, scan)
        if idx is None:
            return np.zeros(len(poses))
        if self.do_beamskip:
            near = (self._grid.padded < self.beam_skip_distance).ravel().take(idx)
            use = near.mean(axis=0) >= self.beam_skip_threshold
            if 1.0 - use.mean() <= self.beam_skip_error_threshold:
                idx = idx[:, use]
        return self._log_table(scan.range_max).take(idx).sum(axis=1, dtype=np.float64)


def clearance_field(blocked_padded: np.ndarray) -> np.ndarray:
    """Euclidean distance [cells] from each cell centre to the nearest blocked one (0: blocked)."""
    return distance_transform_edt(~blocked_padded)


def ray_cast(blocked_padded: np.ndarray, resolution: float, gx: np.ndarray, gy: np.ndarray,
             theta: np.ndarray, max_range: float,
             clearance: np.ndarray | None = None) -> np.ndarray:
    """Range [m] to the first blocked cell along each ray, by ROS amcl's Bresenham walk.

    ``blocked_padded`` is (H + 2, W + 2) bool with a blocked one-cell border (off the map counts as
    a hit, as in ROS); ``gx, gy`` are the rays' start points in padded-grid cell units (float),
    ``theta`` their directions [rad]. A ray walks the cells from its start cell to the cell of its
    end point at ``max_range``; the range of the first blocked cell is the distance between the
    two cells' indices times the resolution; a ray that meets nothing returns ``max_range``.

    Bresenham's k-th cell has a closed form (:mod:`omni_common.bresenham`), so a ray may jump:
    from a cell at clearance D (``clearance_field``) the next m - 1 cells, m - 1 < D / sqrt(2),
    are all free. The result is
    the walk's, cell for cell; vectorised over rays, iterating over the rays still walking.
    """
    h, w = blocked_padded.shape
    if clearance is None:
        clearance = clearance_field(blocked_padded)
    x0 = np.clip(np.floor(gx), 0, w - 1).astype(np.int64)
    y0 = np.clip(np.floor(gy), 0, h - 1).astype(np.int64)
    x1 = np.floor(gx + max_range / resolution * np.cos(theta)).astype(np.int64)
    y1 = np.floor(gy + max_range / resolution * np.sin(theta)).astype(np.int64)
    steep = np.abs(y1 - y0) > np.abs(x1 - x0)
    # Walk along the major axis (a) with the minor axis (b) following Bresenham's error term.
    a0, a1 = np.where(steep, y0, x0), np.where(steep, y1, x1)
    b0, b1 = np.where(steep, x0, y0), np.where(steep, x1, y1)
    da, db = np.abs(a1 - a0), np.abs(b1 - b0)
    sa, sb = np.where(a1 >= a0, 1, -1), np.where(b1 >= b0, 1, -1)
    out = np.full(gx.shape, float(max_range))
    flat_blocked = blocked_padded.ravel()
    flat_clear = clearance.ravel()
    active = np.arange(gx.size)
    k = np.zeros(gx.size, dtype=np.int64)  # the major-axis step each ray is at
    while active.size:
        ka = k[active]
        nb = minor_steps(ka, np.maximum(da[active], 1), db[active])
        a = a0[active] + sa[active] * ka
        b = b0[active] + sb[active] * nb
        st = steep[active]
        x, y = np.where(st, b, a), np.where(st, a, b)
        inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
        cell = np.where(inside, y * w + x, 0)
        hit = ~inside | flat_blocked[cell]
        ids = active[hit]
        out[ids] = np.hypot(x[hit] - x0[ids], y[hit] - y0[ids]) * resolution
        jump = np.floor((flat_clear[cell] - 1e-9) / np.sqrt(2.0)).astype(np.int64) + 1
        k[active] = ka + np.maximum(jump, 1)
        walking = ~hit & (k[active] <= da[active])
        active = active[walking]
    return out


@dataclass
class BeamModel:
    """ROS amcl's ``beam`` model (Probabilistic Robotics table 6.1 with ROS's pz^3 sum).

    Per beam, with z = observed - expected range (ray cast in the map from the laser's pose):
    pz = z_hit N(z; 0, sigma_hit) (unnormalised) + z_short lambda e^(-lambda obs) if z < 0
         + z_max if obs == range_max + z_rand / range_max if obs < range_max.
    Rays stop at occupied and at unknown cells (ROS: any cell that is not free).
    """

    occ_map: OccupancyMap
    z_hit: float = 0.95
    z_short: float = 0.1
    z_max: float = 0.05
    z_rand: float = 0.05
    sigma_hit: float = 0.2  # [m]
    lambda_short: float = 0.1  # [1/m]
    _blocked: np.ndarray = field(init=False, repr=False)
    _clearance: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self._blocked = np.pad(~self.occ_map.free, 1, constant_values=True)
        self._clearance = clearance_field(self._blocked)

    def expected_ranges(self, poses: np.ndarray, scan: Scan) -> np.ndarray:
        """(N, B) ray-cast ranges [m] from each particle's laser pose along each beam."""
        m = self.occ_map
        lth = scan.laser_pose[2]
        lasers = transform_points(poses, scan.laser_pose[:2])
        gx, gy = m.geometry.world_to_grid(lasers[:, 0], lasers[:, 1])
        gx, gy = gx + 1.0, gy + 1.0  # +1: the padding
        n, b = len(poses), len(scan.ranges)
        theta = (poses[:, 2:3] + lth + scan.angles[None, :]).ravel()
        ranges = ray_cast(self._blocked, m.resolution, np.repeat(gx, b), np.repeat(gy, b),
                          theta, scan.range_max, self._clearance)
        return ranges.reshape(n, b)

    def log_likelihood(self, poses: np.ndarray, scan: Scan) -> np.ndarray:
        if len(scan.ranges) == 0:
            return np.zeros(len(poses))
        obs = scan.ranges[None, :]
        z = obs - self.expected_ranges(poses, scan)
        pz = self.z_hit * np.exp(-z ** 2 / (2.0 * self.sigma_hit ** 2))
        pz += np.where(z < 0, self.z_short * self.lambda_short
                       * np.exp(-self.lambda_short * obs), 0.0)
        pz += np.where(obs >= scan.range_max, self.z_max, self.z_rand / scan.range_max)
        return np.log(1.0 + (pz ** 3).sum(axis=1))


def make_laser_model(params, occ_map: OccupancyMap):
    """The laser model named by ``params.laser_model_type`` (an AmclParams)."""
    common = dict(z_hit=params.laser_z_hit, z_rand=params.laser_z_rand,
                  sigma_hit=params.laser_sigma_hit)
    if params.laser_model_type == "beam":
        return BeamModel(occ_map, z_short=params.laser_z_short, z_max=params.laser_z_max,
                         lambda_short=params.laser_lambda_short, **common)
    if params.laser_model_type == "likelihood_field_prob":
        return LikelihoodFieldProbModel(
            occ_map, max_dist=params.laser_likelihood_max_dist, do_beamskip=params.do_beamskip,
            beam_skip_distance=params.beam_skip_distance,
            beam_skip_threshold=params.beam_skip_threshold,
            beam_skip_error_threshold=params.beam_skip_error_threshold, **common)
    return LikelihoodFieldModel(occ_map, max_dist=params.laser_likelihood_max_dist, **common)
