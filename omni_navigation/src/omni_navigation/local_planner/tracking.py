"""Moving obstacles from successive sensor observations: clusters tracked by their centres.

- **Clusters.** Each new observation (obstacle points in the local costmap's frame, stamped) is
  cut into clusters: points within ``link`` [m] of each other belong together. A cluster no
  wider than ``max_size`` [m] is a body that could move (a person, another robot); a longer one
  is a wall and is not tracked.
- **Known walls.** Where a map of the walls is known (``on_static``, a test of points against
  the global costmap's static layer, :func:`static_test`), a cluster whose points mostly lie on
  the map's obstacles is a wall too. A door's jamb or a wall's end seen as a short piece changes
  its visible part as the view changes, and its centre would seem to move.
- **Tracks.** Each small cluster is matched to the track whose predicted centre is nearest,
  within ``gate`` [m] plus half of what the track's speed covers since it was last seen. An
  unmatched cluster starts a track; a track unseen for ``forget_after`` [s] is dropped.
- **Velocity.** The least-squares line through a track's last ``history`` centres. After a gap
  of more than ``refit_after`` [s] unseen, only the last centre before the gap and the new one:
  a person against a wall merges with it, and may have turned there.
- **Moving.** A track counts as moving once it has been seen ``min_hits`` times, and at
  ``min_speed`` [m/s] or faster in two updates running (a pillar's centre jitters by a few cm,
  a wall's corner may jump once as the view changes; a person walks at 0.5-1.5 m/s). It stays
  moving for ``keep_moving`` [s] after it was last that fast: a person turning round slows
  down, then walks back.
- **Size.** A cluster seen from one side shows its near half, so its centre lies towards the
  sensor; the radius a track reports is half the cluster's width, at least ``min_radius``.

No ROS here: the local planner's critic feeds it (``critics.moving``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from omni_common.se2 import transform_points

from ..costmap.costs import LETHAL_OBSTACLE


@dataclass
class Track:
    centres: list = field(default_factory=list)  # [(t, x, y)] recent centres
    radius: float = 0.0
    hits: int = 0
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    last_fast: float = -np.inf  # [s] when it last moved at min_speed or faster
    fast_run: int = 0  # updates in a row at min_speed or faster

    @property
    def last(self) -> tuple:
        return self.centres[-1]

    def predict(self, t: float) -> np.ndarray:
        t0, x, y = self.last
        return np.array([x, y]) + self.velocity * (t - t0)


@dataclass(frozen=True)
class MovingObstacle:
    """A moving body at ``stamp``: centre (2,) [m], velocity (2,) [m/s], radius [m]."""

    centre: np.ndarray
    velocity: np.ndarray
    radius: float
    stamp: float

    def at(self, t) -> np.ndarray:
        """Centres (..., 2) at times ``t`` [s] (array), moving at constant velocity."""
        dt = np.asarray(t, dtype=float)[..., None] - self.stamp
        return self.centre + self.velocity * dt


def clusters(points: np.ndarray, link: float) -> list[np.ndarray]:
    """The points (n, 2) cut into groups whose members are chained within ``link`` [m]."""
    pts = np.asarray(points, dtype=float)[:, :2]
    if len(pts) == 0:
        return []
    pairs = cKDTree(pts).query_pairs(link, output_type="ndarray")
    n = len(pts)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    count, labels = connected_components(graph, directed=False)
    order = np.argsort(labels, kind="stable")
    cuts = np.flatnonzero(np.diff(labels[order])) + 1
    return [pts[idx] for idx in np.split(order, cuts)] if count else []


def static_test(grid, pose, reach: float = 0.1):
    """A test of points (n, 2) in the tracker's frame: True where a lethal cell of ``grid`` (a
    Costmap2D, e.g. the static layer's map) lies within ``reach`` [m] (a square of cells).
    ``pose`` is the tracker's frame in the grid's frame."""
    r = int(np.ceil(reach / grid.resolution))
    offsets = np.arange(-r, r + 1) * grid.resolution
    dx, dy = (a.ravel() for a in np.meshgrid(offsets, offsets))

    def on_static(points: np.ndarray) -> np.ndarray:
        p = transform_points(np.asarray(pose, dtype=float), np.asarray(points)[:, :2])
        costs = grid.cost_at(p[:, 0, None] + dx, p[:, 1, None] + dy, outside=0)
        return np.any(costs == LETHAL_OBSTACLE, axis=1)
    return on_static


def small_bodies(points: np.ndarray, link: float, max_size: float, min_points: int,
                 on_static=None):
    """(centres (m, 2), widths (m,)) of the clusters no wider than ``max_size`` [m] (and, with
    ``on_static``, with at most half their points on known walls)."""
    centres, widths = [], []
    for c in clusters(points, link):
        if len(c) < min_points:
            continue
        lo, hi = c.min(axis=0), c.max(axis=0)
        width = float(np.hypot(*(hi - lo)))
        if width > max_size or (on_static is not None and np.mean(on_static(c)) > 0.5):
            continue
        centres.append((lo + hi) / 2.0)
        widths.append(width)
    return np.reshape(centres, (-1, 2)), np.asarray(widths, dtype=float)


def fit_velocity(centres: list) -> np.ndarray:
    """Least-squares velocity (2,) [m/s] of [(t, x, y)] (zero below two distinct times)."""
    a = np.asarray(centres, dtype=float)
    t = a[:, 0] - a[:, 0].mean()
    denom = float(t @ t)
    if len(a) < 2 or denom < 1e-9:
        return np.zeros(2)
    return (t @ (a[:, 1:] - a[:, 1:].mean(axis=0))) / denom


class ObstacleTracker:
    """Tracks of the small clusters of successive observations (see the module doc)."""

    def __init__(self, link: float = 0.2, max_size: float = 0.8, min_points: int = 3,
                 gate: float = 0.35, forget_after: float = 1.0, history: int = 3,
                 min_hits: int = 3, min_speed: float = 0.25, max_speed: float = 2.5,
                 min_radius: float = 0.15, keep_moving: float = 1.5,
                 refit_after: float = 0.3):
        self.link, self.max_size, self.min_points = link, max_size, min_points
        self.gate, self.forget_after, self.history = gate, forget_after, history
        self.min_hits, self.min_speed, self.max_speed = min_hits, min_speed, max_speed
        self.min_radius, self.keep_moving = min_radius, keep_moving
        self.refit_after = refit_after
        self.tracks: list[Track] = []
        self.stamp: float | None = None

    def reset(self) -> None:
        self.tracks = []
        self.stamp = None

    def update(self, points: np.ndarray, stamp: float, on_static=None) -> None:
        """One observation's obstacle points (n, 2+) [m] taken at ``stamp`` [s], with the test
        of points on known walls if there is one (:func:`static_test`); an observation no
        newer than the last one is ignored, an older one resets the tracks (time went back:
        a new simulation)."""
        if self.stamp is not None and stamp <= self.stamp:
            if stamp < self.stamp - self.forget_after:
                self.reset()
            else:
                return
        self.stamp = stamp
        self.tracks = [tr for tr in self.tracks if stamp - tr.last[0] <= self.forget_after]
        centres, widths = small_bodies(points, self.link, self.max_size, self.min_points,
                                       on_static)
        matches = self._associate(centres, stamp)
        for i in sorted(set(range(len(centres))) - set(matches.values())):
            self.tracks.append(Track([(stamp, *centres[i])], max(widths[i] / 2.0,
                                                                   self.min_radius), 1))
        for j, i in matches.items():
            tr = self.tracks[j]
            kept = tr.centres if stamp - tr.last[0] <= self.refit_after else tr.centres[-1:]
            tr.centres = (kept + [(stamp, *centres[i])])[-self.history:]
            tr.radius = max(widths[i] / 2.0, self.min_radius)
            tr.hits += 1
            v = fit_velocity(tr.centres)
            speed = float(np.hypot(*v))
            tr.velocity = v if speed <= self.max_speed else v * (self.max_speed / speed)
            tr.fast_run = tr.fast_run + 1 if speed >= self.min_speed else 0
            if tr.fast_run >= 2 and tr.hits >= self.min_hits:
                tr.last_fast = stamp

    def _associate(self, centres: np.ndarray, stamp: float) -> dict:
        """Greedy nearest matching of clusters to the tracks' predicted centres, within their
        gates: {track index: cluster index}."""
        matches = {}
        if not self.tracks or not len(centres):
            return matches
        pred = np.array([tr.predict(stamp) for tr in self.tracks])
        d = np.hypot(*(pred[:, None, :] - centres[None]).transpose(2, 0, 1))
        gates = np.array([self.gate + 0.5 * float(np.hypot(*tr.velocity)) *
                          (stamp - tr.last[0]) for tr in self.tracks])
        d[d > gates[:, None]] = np.inf
        taken = set()
        for flat in np.argsort(d, axis=None):
            j, i = divmod(int(flat), len(centres))
            if not np.isfinite(d[j, i]):
                break
            if j in matches or i in taken:
                continue
            matches[j] = i
            taken.add(i)
        return matches

    def moving(self) -> list[MovingObstacle]:
        """The tracks that count as moving, as of their last sighting."""
        out = []
        for tr in self.tracks:
            if tr.last[0] - tr.last_fast <= self.keep_moving:
                t, x, y = tr.last
                out.append(MovingObstacle(np.array([x, y]), tr.velocity.copy(), tr.radius, t))
        return out
