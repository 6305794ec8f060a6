"""Loop closure for the particle filter: when the particles' diversity has run out before a loop
closes, find the closure by scan matching and spread it over the trajectory.

A particle filter closes a loop only if one of its particles already carries about the right
accumulated drift when the robot comes back; on a long loop, resampling has long since made every
particle a descendant of one ancestor, so all carry the same drift, and the scan matcher then
draws the returning corridor beside the old one (a doubled wall). After each filter update,
:meth:`LoopCloser.after_update` therefore looks at the best particle:

1. **old neighbours**: the nodes of its trajectory that the robot has come back to by a detour
   and that lie within the search window of the current pose. A detour: the shortest drive
   from the node to here (through the graph of 4., a loop edge a step of no length) is at
   least ``loop_min_path`` [m] longer than the straight line between them. The scans of the
   approach to here do not count, however long ago they were taken: they saw what lies ahead
   and share the current pose's drift. With ``loop_detour``
   false, a node counts once ``loop_min_path`` of driving lies between it and here (the omni
   profile, for the maze: its many short out-and-back passages are detours of a few metres,
   and the matches against the approach's scans are agreements that hold its map together).
   The window is
   ``LOOP_GATE_SIGMA`` standard deviations of how far the current pose can have drifted from
   the nearest of them, and at most ``loop_window`` [m per m] of the driving between the two
   (``LOOP_MIN_WINDOW`` .. ``LOOP_MAX_WINDOW``). Both are the pose graph's (see 4.), not the
   chain's alone: the covariance of the current pose with the old one held fixed, through every
   path between them, the loop edges found so far included
   (:func:`omni_slam.loops.posegraph.covariance`), and the shortest drive between them when a loop
   edge is a step of no length. A loop closed or confirmed since (anywhere that ties the two
   together) thus shrinks the window, and driving far from every closure widens it. In a
   self-similar building a window much wider than the drift finds look-alike places and folds
   the map (docs/slam.md, "What the loop closer's search needed", has the cases measured);
2. **match**: the current scan against the endpoints of those old scans alone (not the recent
   ones, which agree with the drifted pose): a correlative search over the whole window
   (:mod:`omni_slam.frontend.correlative`), then point-to-line ICP (:mod:`omni_slam.frontend.icp`);
3. **accept** only a match that is confident: at least ``loop_min_inliers`` of the endpoints on
   the old map, refined by ICP without wandering from the search's pose (``LOOP_REFINE``),
   unique (no other pose of the window scores within ``LOOP_UNIQUE`` of it a metre or 5
   degrees away), within the drift gate (position and heading apart, ``LOOP_GATE_SIGMA``),
   and confirmed: the next match, within ``LOOP_CONFIRM_UPDATES`` updates, must ask for the
   same correction (within ``LOOP_CONFIRM``), so one look-alike place cannot fold the map.
   A match that agrees with the current pose (within ``LOOP_AGREE``) is confirmed in the same
   way before it counts: it costs nothing to the map, but its edge makes the window small from
   then on.
   In a featureless corridor (the match's curvature degenerate along it, as in the front end)
   the match still fixes the heading and the position across the corridor: the loop edge keeps
   only that information, the pose along the corridor stays the estimate's, and offsets along
   the corridor do not count as rivals;
4. **correct**: a pose graph (:mod:`omni_slam.loops.posegraph`) of the best particle's trajectory,
   each edge with the covariance of the odometry between its nodes, plus every loop edge found
   so far, is optimised; the trajectory takes the optimised poses, its map is rebuilt from its
   scans at those poses, and every particle becomes a copy of it
   (:meth:`omni_slam.filter.rbpf.GridSlamProcessor.adopt`). A confirmed agreement is kept as an edge
   without a correction: the filter's own scan matching keeps up with so small a drift, and
   rebuilding the map each time would cost more than it gives. Edges are kept by scan, not by
   trajectory node: an edge found while another particle was the best holds on every
   particle's trajectory (each has one node per scan).

The trajectory the pipeline reports (:meth:`LoopCloser.smoothed`) is the best particle's after
one more optimisation that also weighs how the odometry moved between its nodes: each node is
held to the particle's pose with the standard deviations ``SMOOTH_ANCHOR`` (what the particles'
scan matcher is worth on its own), consecutive nodes to the odometry's (the front end's)
relative pose with the odometry's covariance, and every loop edge is kept, the small ones
included. The particle's poses are anchored to its map but each carries its own matching error;
the front end's relative poses are precise over a step but drift; together, each corrects the
other.
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from omni_common.se2 import compose, inverse, relative, wrap_angle
from omni_slam.frontend import correlative, icp
from omni_slam.loops import posegraph
from omni_slam.loops.params import LoopParams

LOOP_MAX_WINDOW = 20.0         # [m] half width of the search, at most (its cost grows with
#                                the window's square)
LOOP_MIN_WINDOW = 0.5          # [m] ... at least
LOOP_MAX_ANGLE = np.radians(15.0)  # [rad] half width of the rotations searched, at most
LOOP_MIN_ANGLE = np.radians(3.0)   # [rad] ... at least
LOOP_NODES = 30                # old scans in the map matched against, at most
LOOP_RESOLUTION = 0.2          # [m] cells of the correlative search
LOOP_POINTS = 120              # endpoints scored by the correlative search, at most
LOOP_UNIQUE = 0.9              # a rival pose scoring above this share of the best: ambiguous
LOOP_REFINE = (2 * LOOP_RESOLUTION, np.radians(2.0))  # [m, rad] ICP's move from the search's pose
LOOP_AGREE = (0.05, np.radians(0.5))  # [m, rad] the filter itself corrects a closure this small
LOOP_INFO_SCALE = 8.0          # the match's error / its curvature's (as the front end's)
LOOP_CONFIRM = (0.1, np.radians(1.0))  # [m, rad] two closures agree on the correction within
LOOP_CONFIRM_UPDATES = 3       # a closure waits this many filter updates for its confirmation
LOOP_GATE_SIGMA = 3.0          # a correction beyond this many std of the drift: not a loop
LOOP_GATE_FLOOR = np.array([0.1, 0.1, np.radians(1.0)])  # [m, m, rad] drift std at least
SMOOTH_ANCHOR = np.array([0.05, 0.05, np.radians(0.5)])  # [m, m, rad] a node's own pose


@dataclass(frozen=True)
class BestTrajectory:
    """What the loop closer reads of the filter: the best particle's trajectory and the scans
    (built by :class:`omni_slam.pipeline.SlamPipeline`; the closer changes none of it)."""

    nodes: np.ndarray    # (K,) the trajectory's node ids, oldest first
    poses: np.ndarray    # (K, 3) their laser poses in the map frame [m, m, rad]
    scans: np.ndarray    # (K,) each node's scan: an index into ranges / angles / odometry
    cov: np.ndarray      # (K, 3, 3) odometry covariance accumulated into each node
    ranges: Sequence[np.ndarray]    # [m] every scan's ranges
    angles: Sequence[np.ndarray]    # [rad] every scan's beam angles (laser frame)
    odometry: Sequence[np.ndarray]  # every scan's odometry pose (laser, odom frame)
    update: int          # filter updates so far


class LoopCloser:
    """``params``: the ``loop_*`` parameters; ``max_urange`` [m] crops the beams matched;
    ``degeneracy``: the front end's ``frontend_degeneracy`` (a corridor's match, at least 0.05)."""

    def __init__(self, params: LoopParams, max_urange: float, degeneracy: float):
        self.params = params
        self.max_urange = float(max_urange)
        self.degeneracy = float(degeneracy)
        # (old scan index, new scan index, z (3,), information (3, 3)): by scan, not by node,
        # so that an edge found while another particle was the best still holds on the best
        # one's trajectory (every particle has one node per scan)
        self.edges: list = []
        self.checks = self.closures = self.agreements = 0
        self.largest = np.zeros(2)  # [m, rad] largest correction applied
        self.last_correction = np.zeros(2)  # [m, rad] the last one
        # the last match taken, until the next one confirms it: (edge, world correction,
        # update, whether its edge is in already)
        self.pending = None
        self.rejected: Counter = Counter()  # matches not taken, by reason

    def after_update(self, best: BestTrajectory) -> np.ndarray | None:
        """Look for a closure of the best particle's trajectory after a filter update: the
        corrected poses (K, 3) of ``best.nodes`` if one was found (for the filter to adopt),
        else None."""
        p = self.params
        poses = best.poses
        steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
        here = len(poses) - 1
        graph = self._graph(best, poses)
        driven_from = self._graph_distances(graph, steps, here)
        dist = np.hypot(*(poses[:, :2] - poses[-1, :2]).T)
        if p.loop_detour:  # old: come back to by a detour, not the approach (see the module doc)
            old = np.flatnonzero(driven_from - dist >= p.loop_min_path)
        else:              # ... or left loop_min_path of driving ago
            path = np.concatenate([[0.0], np.cumsum(steps)])
            old = np.flatnonzero(path[-1] - path >= p.loop_min_path)
        if len(old) == 0 or dist[old].min() > LOOP_MAX_WINDOW:
            return None
        dist = dist[old]
        nearest = int(old[np.argmin(dist)])
        driven = float(driven_from[nearest])
        drift = posegraph.covariance(poses, *graph, fixed=nearest, of=here)
        sigma_xy = float(np.sqrt(max(np.linalg.eigvalsh(drift[:2, :2])[-1], 0.0)))
        window = float(np.clip(min(p.loop_window * driven, LOOP_GATE_SIGMA * sigma_xy),
                               LOOP_MIN_WINDOW, LOOP_MAX_WINDOW))
        reach = window + 0.5 * self.max_urange
        near = old[dist <= reach]
        if len(near) == 0 or dist.min() > window:
            return None
        near = near[np.argsort(np.hypot(*(poses[near, :2] - poses[-1, :2]).T))[:LOOP_NODES]]
        self.checks += 1
        found = self._match(best, near, window, driven)
        if found is None:
            return None
        pose, info, weak = found
        ref = int(near[0])
        edge = (int(best.scans[ref]), int(best.scans[-1]), relative(poses[ref], pose),
                self._edge_info(info, pose))
        err = relative(poses[-1], pose)
        agrees = bool(np.hypot(err[0], err[1]) < LOOP_AGREE[0] and abs(err[2]) < LOOP_AGREE[1])
        if not agrees and self._implausible(pose, poses[-1], drift, weak):
            self.rejected["beyond the drift"] += 1
            return None
        correction = compose(pose, inverse(poses[-1]))   # world frame: pose = correction (+) now
        if not self._confirms(correction, poses[-1], best.update):
            self.pending = (edge, correction, best.update, False)
            return None
        # confirmed: the pending match's edge (unless an earlier match confirmed it) and this one
        self.edges += [edge] if self.pending[3] else [self.pending[0], edge]
        if agrees:  # the map holds: an edge, no correction; it may confirm the next match
            self.agreements += 1
            self.pending = (edge, correction, best.update, True)
            return None
        self.pending = None
        corrected = posegraph.optimize(poses, *self._graph(best, poses))
        self.closures += 1
        self.last_correction = np.array([np.hypot(err[0], err[1]), abs(err[2])])
        self.largest = np.maximum(self.largest, self.last_correction)
        return corrected

    def _confirms(self, correction: np.ndarray, pose: np.ndarray, update: int) -> bool:
        """Does the pending closure, recent enough, predict this one's corrected pose?"""
        if self.pending is None or update - self.pending[2] > LOOP_CONFIRM_UPDATES:
            return False
        expected = compose(self.pending[1], pose)
        got = compose(correction, pose)
        d = relative(expected, got)
        return bool(np.hypot(d[0], d[1]) < LOOP_CONFIRM[0] and abs(d[2]) < LOOP_CONFIRM[1])

    def _match(self, best: BestTrajectory, near, window, driven):
        """(pose (3,), information (3, 3)) of the current scan on the old map, or None."""
        p, poses = self.params, best.poses
        cur = best.scans[-1]
        scan, _ = icp.endpoints(best.angles[cur], best.ranges[cur], self.max_urange)
        if len(scan) < 20:
            self.rejected["few endpoints"] += 1
            return None
        pts, nrm = [], []
        for k in near:
            r = best.scans[k]
            e, _ = icp.endpoints(best.angles[r], best.ranges[r], self.max_urange)
            if len(e) < 3:
                continue
            rng = np.hypot(e[:, 0], e[:, 1])
            n, ok = icp.surface_normals(e, 0.1 + 3.0 * rng * _resolution(best.angles[r]))
            # as in icp: a matrix product (se2.transform_points differs by an ulp), and the
            # normals turn with the same rotation
            c, s = np.cos(poses[k, 2]), np.sin(poses[k, 2])
            rot = np.array([[c, -s], [s, c]])
            pts.append(e @ rot.T + poses[k, :2])
            nrm.append(np.where(ok[:, None], n @ rot.T, np.nan))
        if not pts:
            return None
        pts, nrm = np.concatenate(pts), np.concatenate(nrm)
        volume = self._search(pts, scan, poses[-1], window, driven)
        start = volume[1][int(np.argmax(volume[0]))]
        valid = np.isfinite(nrm[:, 0])
        m = icp.match(icp.PointMap(pts[valid], nrm[valid]), scan, start, start,
                      np.zeros((3, 3)), max_distance=(0.4, 0.15))
        if m is None or m.inliers < p.loop_min_inliers * len(scan):
            self.rejected["inliers"] += 1
            return None
        moved = relative(start, m.pose)  # ICP refines the search's pose; it must not wander off
        if np.hypot(moved[0], moved[1]) > LOOP_REFINE[0] or abs(moved[2]) > LOOP_REFINE[1]:
            self.rejected["refine"] += 1
            return None
        info = m.hessian / LOOP_INFO_SCALE ** 2
        pose = m.pose.copy()
        weak = icp.degenerate_direction(m.hessian, max(self.degeneracy, 0.05))
        if weak is not None:  # a corridor: the match says nothing along it, keep the estimate
            pose[:2] -= weak * float(weak @ (pose[:2] - poses[-1, :2]))
            proj = np.eye(3)
            proj[:2, :2] -= np.outer(weak, weak)
            info = proj @ info @ proj
        if self._ambiguous(volume, pose, weak):
            self.rejected["ambiguous"] += 1
            return None
        pose[2] = wrap_angle(pose[2])
        return pose, info, weak

    @staticmethod
    def _ambiguous(volume, best: np.ndarray, weak) -> bool:
        """Does another pose of the window score within LOOP_UNIQUE of the best, a metre or 5
        degrees away from it (along a degenerate direction, offsets do not count)?"""
        scores, cand = volume
        flat = scores.ravel()
        top = flat[np.argmin(np.hypot(*(cand[:, :2] - best[:2]).T)
                             + np.abs(wrap_angle(cand[:, 2] - best[2])))]
        off = cand[:, :2] - best[:2]
        if weak is not None:
            off = off - np.outer(off @ weak, weak)
        far = ((np.hypot(off[:, 0], off[:, 1]) > 1.0)
               | (np.abs(wrap_angle(cand[:, 2] - best[2])) > np.radians(5.0)))
        return bool(far.any() and flat[far].max() > LOOP_UNIQUE * max(top, flat.max()))

    @staticmethod
    def _implausible(pose: np.ndarray, now: np.ndarray, drift: np.ndarray, weak) -> bool:
        """Is the correction from ``now`` to ``pose`` beyond LOOP_GATE_SIGMA standard deviations
        of the drift the trajectory can have had (a look-alike place, not a loop)? Position and
        heading are gated apart, on their marginal covariances: the correlation between them
        (a heading error moving the later poses sideways) is the model's, and a slip the model
        does not know breaks it. Along a degenerate direction the correction is zero and does
        not count."""
        d = pose[:2] - now[:2]
        cov = drift[:2, :2] + np.diag(LOOP_GATE_FLOOR[:2] ** 2)
        if weak is not None:
            across = np.array([-weak[1], weak[0]])
            far = float(across @ d) ** 2 > LOOP_GATE_SIGMA ** 2 * float(across @ cov @ across)
        else:
            far = float(d @ np.linalg.solve(cov, d)) > LOOP_GATE_SIGMA ** 2
        turn = wrap_angle(pose[2] - now[2]) ** 2
        return bool(far or turn > LOOP_GATE_SIGMA ** 2 * (drift[2, 2] + LOOP_GATE_FLOOR[2] ** 2))

    @staticmethod
    def _edge_info(world_info: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """Information of a pose (world-frame x, y, theta) turned into its own frame's."""
        c, s = np.cos(pose[2]), np.sin(pose[2])
        jac = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return jac.T @ world_info @ jac

    def _search(self, pts, scan, center, window, driven):
        """(scores, poses) of the correlative search over the window, around ``center``."""
        lg = correlative.likelihood_grid(pts, LOOP_RESOLUTION, 1.0)
        sub = scan if len(scan) <= LOOP_POINTS else scan[
            np.linspace(0, len(scan) - 1, LOOP_POINTS).astype(int)]
        reach = float(np.percentile(np.hypot(sub[:, 0], sub[:, 1]), 90))
        half_th = float(np.clip(2.0 * window / max(driven, 1.0), LOOP_MIN_ANGLE, LOOP_MAX_ANGLE))
        return correlative.score_volume(lg, sub, center, window, half_th,
                                        LOOP_RESOLUTION / max(reach, 1.0))

    def _graph(self, best: BestTrajectory, poses):
        """(i, j, z, information) of the chain's pose graph: the odometry edges between
        consecutive nodes, then every loop edge whose scans are on the chain."""
        k = len(poses)
        i, j = np.arange(k - 1), np.arange(1, k)
        z = relative(poses[i], poses[j])
        info = self._chain_info(best, z)
        li, lj, lz, linfo = self._loop_edges(best)
        if li:
            i, j = np.r_[i, li], np.r_[j, lj]
            z, info = np.r_[z, lz], np.r_[info, linfo]
        return i, j, z, info

    @staticmethod
    def _graph_distances(graph, steps: np.ndarray, source: int) -> np.ndarray:
        """[m] (K,) the shortest drive from chain node ``source`` to every node when a loop edge
        is a step of no length: the driving over which drift can have built up between them.
        A loop edge found in a featureless corridor (its information projected out along it)
        does not shorten it: it says nothing of the drift along the corridor."""
        i, j, _, info = graph
        k = len(steps)
        loop = info[k:, :2, :2]
        full = np.linalg.eigvalsh(loop)[:, 0] > 1e-9 * np.maximum(np.trace(loop, axis1=1,
                                                                           axis2=2), 1e-300)
        keep = np.r_[np.ones(k, dtype=bool), full]
        lengths = np.r_[steps, np.zeros(len(i) - k)][keep] + 1e-9  # csgraph drops zeros
        g = coo_matrix((lengths, (i[keep], j[keep])), shape=(k + 1, k + 1)).tocsr()
        return dijkstra(g, directed=False, indices=source)

    @staticmethod
    def _chain_info(best: BestTrajectory, z) -> np.ndarray:
        """Information of the edges between consecutive chain nodes: the odometry covariance
        accumulated between them, in the edge error's frame (z's)."""
        c, s = np.cos(z[:, 2]), np.sin(z[:, 2])
        rot = np.zeros((len(z), 3, 3))
        rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, s, -s, c, 1.0
        cov = best.cov[1:] + np.diag([1e-6, 1e-6, 1e-8])
        return np.linalg.inv(rot @ cov @ rot.transpose(0, 2, 1))

    def _loop_edges(self, best: BestTrajectory):
        """The loop edges whose two scans are on the trajectory, as indices into it."""
        index = {int(n): idx for idx, n in enumerate(best.scans)}
        li, lj, lz, linfo = [], [], [], []
        for a, b, zz, inf in self.edges:
            if a in index and b in index:
                li.append(index[a])
                lj.append(index[b])
                lz.append(zz)
                linfo.append(inf)
        return li, lj, lz, linfo

    def smoothed(self, best: BestTrajectory) -> np.ndarray:
        """The poses (K, 3) of the best particle's trajectory, smoothed (see the module doc)."""
        poses = best.poses
        k = len(poses)
        if k < 2:
            return poses.copy()  # the view's own arrays are read-only
        odom = np.array([best.odometry[r] for r in best.scans])
        # node 0: a fixed origin; node 1 + n: chain node n
        i = np.r_[np.zeros(k, dtype=np.int64), np.arange(1, k)]
        j = np.r_[np.arange(1, k + 1), np.arange(2, k + 1)]
        z = np.r_[poses, relative(odom[:-1], odom[1:])]
        info = np.r_[np.tile(np.diag(1.0 / SMOOTH_ANCHOR ** 2), (k, 1, 1)),
                     self._chain_info(best, z[k:])]
        li, lj, lz, linfo = self._loop_edges(best)
        if li:
            i, j = np.r_[i, np.array(li) + 1], np.r_[j, np.array(lj) + 1]
            z, info = np.r_[z, lz], np.r_[info, linfo]
        start = np.r_[np.zeros((1, 3)), poses]
        return posegraph.optimize(start, i, j, z, info)[1:]

    def stats(self) -> dict:
        return {"checks": self.checks, "closures": self.closures,
                "agreements": self.agreements, "edges": len(self.edges),
                "rejected": dict(self.rejected),
                "largest_correction_m": round(float(self.largest[0]), 3),
                "largest_correction_deg": round(float(np.degrees(self.largest[1])), 2)}


def _resolution(angles: np.ndarray) -> float:
    return float(np.median(np.abs(np.diff(angles)))) if len(angles) > 1 else 0.0
