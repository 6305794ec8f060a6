"""Point-to-line ICP with a pose prior, and the curvature that tells where a match is degenerate.

The front end's fine stage (:mod:`omni_slam.frontend.scan_odometry`). A scan's endpoints ``p_i``
are matched
to the nearest map points ``q_i`` that have a surface normal ``n_i``; the pose T = (x, y, theta)
minimises, by Gauss-Newton with Cauchy weights w_i = 1 / (1 + (r_i / c)^2),

    sum_i w_i r_i^2 / (k s)^2  +  (T - T0)^T  Omega  (T - T0),      r_i = n_i . (T p_i - q_i)

where T0 is the odometry's prediction, Omega its information (the inverse of the odometry's
covariance), s^2 the weighted residual variance and k (``scale``) how much larger the match's
real error is than its curvature says: neighbouring endpoints' errors are not independent, so
the curvature alone is overconfident (measured against the corrected logs' true poses, the error
along each eigen-direction is 5 to 12 times the curvature's standard deviation).
Correspondences farther than ``max_distance`` are dropped; it shrinks from the first iterations
to the last (over ``SHRINK_ITERATIONS``), so a start a few decimetres off still converges.

The scan term's Hessian H = sum_i w_i J_i^T J_i / s^2 is the match's curvature. Its
translational part with the rotation marginalised out (the Schur complement of H) has two
eigenvalues; in a corridor with no features along it, the smaller one,
along the corridor, is near zero: a scan there does not say where along the corridor it was taken.
:func:`degenerate_direction` reports that direction when the eigenvalue ratio is below a
threshold, and the front end then keeps the odometry along it (only along it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from omni_common.se2 import beam_endpoints

LASER = np.zeros(3)     # the laser's own pose in its frame (endpoints in the laser frame)
NORMAL_NEIGHBOURS = 2   # [-] beams on each side used to fit a surface normal
LINEARITY = 0.1         # [-] largest eigenvalue ratio of a neighbourhood that is a line
SHRINK_ITERATIONS = 5   # [-] iterations over which the correspondence distance shrinks


@dataclass(frozen=True)
class Match:
    pose: np.ndarray        # (3,) in the map's frame
    hessian: np.ndarray     # (3, 3) curvature of the scan term alone (k = 1) [1/m^2, 1/(m rad), ..]
    inliers: int            # endpoints with a correspondence within the final distance
    used: int               # endpoints given
    rms: float              # [m] weighted residual at the optimum


def endpoints(angles: np.ndarray, ranges: np.ndarray, max_urange: float):
    """Endpoints (K, 2) in the laser frame of the beams that hit something (r < maxUrange)."""
    r = np.asarray(ranges, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(r) & (r > 0.0) & (r < max_urange)
    return beam_endpoints(LASER, np.asarray(angles)[ok], r[ok]), ok


def surface_normals(points: np.ndarray, spacing: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (K, 2) of consecutive endpoints (K, 2) of one scan, and which are valid.

    A point's neighbourhood is itself and up to ``NORMAL_NEIGHBOURS`` points on each side that
    lie within ``spacing[i]`` [m] of it; its normal is the direction of least spread, valid when
    at least 3 points are there and they lie on a line (eigenvalue ratio below LINEARITY).
    """
    k = len(points)
    h = NORMAL_NEIGHBOURS
    if k < 3:
        return np.zeros((k, 2)), np.zeros(k, dtype=bool)
    pad = np.full((k + 2 * h, 2), np.nan)
    pad[h:h + k] = points
    win = np.stack([pad[j:j + k] for j in range(2 * h + 1)], axis=1)      # (K, 2h+1, 2)
    d = np.linalg.norm(win - points[:, None, :], axis=2)
    use = np.isfinite(d) & (d <= spacing[:, None])
    cnt = use.sum(axis=1)
    w = np.where(use, 1.0, 0.0)[..., None]
    safe = np.where(use[..., None], win, 0.0)
    mean = (w * safe).sum(axis=1) / np.maximum(cnt, 1)[:, None]
    dev = np.where(use[..., None], safe - mean[:, None, :], 0.0)
    sxx, syy = (dev[..., 0] ** 2).sum(axis=1), (dev[..., 1] ** 2).sum(axis=1)
    sxy = (dev[..., 0] * dev[..., 1]).sum(axis=1)
    tr, det = sxx + syy, sxx * syy - sxy ** 2
    disc = np.sqrt(np.maximum(tr ** 2 / 4 - det, 0.0))
    lmin, lmax = tr / 2 - disc, tr / 2 + disc
    angle = 0.5 * np.arctan2(2 * sxy, sxx - syy) + np.pi / 2   # normal: across the main axis
    normals = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    valid = (cnt >= 3) & (lmax > 0) & (lmin <= LINEARITY * lmax)
    return normals, valid


class PointMap:
    """Map points with normals and a KD-tree, for :func:`match`."""

    def __init__(self, points: np.ndarray, normals: np.ndarray):
        self.points = np.asarray(points, dtype=np.float64)
        self.normals = np.asarray(normals, dtype=np.float64)
        self.tree = cKDTree(self.points) if len(self.points) else None


def match(pmap: PointMap, scan: np.ndarray, start: np.ndarray, prior: np.ndarray,
          prior_info: np.ndarray, max_distance: tuple[float, float] = (0.5, 0.2),
          cauchy: float = 0.05, iterations: int = 20, scale: float = 1.0) -> Match | None:
    """Gauss-Newton point-to-line match of ``scan`` (K, 2) from ``start`` (3,); None if empty."""
    if pmap.tree is None or len(scan) < 3:
        return None
    pose = np.asarray(start, dtype=np.float64).copy()
    far, near = max_distance
    hessian = np.zeros((3, 3))
    inliers, rms = 0, np.inf
    shrink = min(SHRINK_ITERATIONS, iterations - 1)
    for it in range(iterations):
        limit = far + (near - far) * min(1.0, it / max(shrink, 1))
        step = _gauss_newton_step(pmap, scan, pose, prior, prior_info, limit, cauchy, scale)
        if step is None:
            return None
        delta, hessian, inliers, rms = step
        pose = pose + delta
        if it >= shrink and abs(delta[0]) + abs(delta[1]) < 1e-4 and abs(delta[2]) < 1e-4:
            break
    return Match(pose, hessian, inliers, len(scan), rms)


def _gauss_newton_step(pmap, scan, pose, prior, prior_info, limit, cauchy, scale):
    c, s = np.cos(pose[2]), np.sin(pose[2])
    # a matrix product, not omni_common.se2.transform_points: equal to an ulp, not bit for bit,
    # and the replay's figures were measured with this one
    world = scan @ np.array([[c, s], [-s, c]]) + pose[:2]
    dist, idx = pmap.tree.query(world, distance_upper_bound=limit)
    ok = np.isfinite(dist)
    if ok.sum() < 3:
        return None
    p, q, n = world[ok], pmap.points[idx[ok]], pmap.normals[idx[ok]]
    local = scan[ok]
    r = np.einsum("ij,ij->i", n, p - q)
    w = 1.0 / (1.0 + (r / cauchy) ** 2)
    dpx = -s * local[:, 0] - c * local[:, 1]   # d(world)/d(theta)
    dpy = c * local[:, 0] - s * local[:, 1]
    jac = np.stack([n[:, 0], n[:, 1], n[:, 0] * dpx + n[:, 1] * dpy], axis=1)
    var = max(float(np.sum(w * r ** 2) / np.sum(w)), 1e-6)
    hs = (jac * w[:, None]).T @ jac / var
    gs = (jac * w[:, None]).T @ r / var
    err = pose - prior
    err[2] = (err[2] + np.pi) % (2 * np.pi) - np.pi
    h = hs / scale ** 2 + prior_info
    g = gs / scale ** 2 + prior_info @ err
    try:
        delta = -np.linalg.solve(h, g)
    except np.linalg.LinAlgError:
        return None
    return delta, hs, int(ok.sum()), float(np.sqrt(var))


def marginal_xy(hessian: np.ndarray) -> np.ndarray:
    """The translational information with the rotation marginalised out (Schur complement)."""
    h = np.asarray(hessian, dtype=np.float64)
    if h[2, 2] <= 0.0:
        return h[:2, :2].copy()
    return h[:2, :2] - np.outer(h[:2, 2], h[2, :2]) / h[2, 2]


def degenerate_direction(hessian: np.ndarray, ratio: float) -> np.ndarray | None:
    """Unit xy direction along which the match says (almost) nothing, or None.

    Degenerate when the smaller eigenvalue of :func:`marginal_xy` is below ``ratio`` times the
    larger one (a long corridor: ~0 along it, large across it).
    """
    vals, vecs = np.linalg.eigh(marginal_xy(hessian))
    if vals[1] <= 0.0 or vals[0] >= ratio * vals[1]:
        return None
    return vecs[:, 0]
