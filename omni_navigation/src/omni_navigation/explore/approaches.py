"""Frontiers dropped for what earlier approaches came to: not cleared, or into open space.

An approach starts when a goal is sent for a frontier and ends when the goal succeeds, is
aborted, makes no progress for ``progress_timeout``, or the frontier is gone from the map (or
the explorer chose another one).

- *Not cleared*: an approach whose goal ended (succeeded, aborted, no progress) with its
  frontier still there on the first map after its end: the robot cannot see across it from
  where it can go. The place (the frontier cell nearest the goal) counts one failure more,
  within ``blacklist_radius``; one that ended with *no progress* counts
  ``max_failed_approaches`` at once, so its frontier is not tried again (explore_lite
  blacklists such a goal at once). *Progress* is the path to the goal getting ``step`` shorter
  than ever before in the approach, or a new goal sent for the frontier
  (:meth:`Approach.update_progress`).
- *Open space*: a frontier is *open* when nothing lies beyond it within ``sensor_range``: fewer
  than ``WALL`` occupied cells on its far side (beyond the line through its anchor, across the
  direction from its goal to the anchor) and within that range of the anchor. That is what the
  edge of the lidar's reach looks like on an open side of the world, or through an open
  doorway, but also of a room wider than that reach; a corridor longer than it is not open (its
  walls run on beside the frontier). So approaches into open space are counted along the way
  out: an approach to an open frontier counts one more than the most counted by an earlier one
  it lies *beyond* (within ``2 sensor_range`` of that one's anchor, on its far side); an open
  frontier beyond an approach that counts ``max_failed_approaches`` is dropped. Going out into
  empty space each new frontier lies beyond the last approach; in a room wider than the lidar's
  reach the frontiers lie in other directions, or are no longer open once its walls are seen.

Frontiers where ``max_failed_approaches`` failures to clear are counted are dropped too:
their cells within ``blacklist_radius`` of the place are no frontier cells any more.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .frontiers import Classes, world_window

WALL = 5  # [cells] fewer occupied cells beyond a frontier than this: nothing is there
ENDED_GOAL = ("succeeded", "aborted", "no progress")


@dataclass
class Count:
    """``count`` approaches of a kind counted within ``radius`` of (x, y); with ``across``
    (x, y), only on the far side of the line through (x, y) across that direction."""

    x: float  # [m]
    y: float  # [m]
    radius: float  # [m]
    count: int
    across: tuple | None = None


@dataclass
class Approach:
    """One goal sent for one frontier."""

    goal: np.ndarray  # (2,) [m]
    anchor: np.ndarray  # (2,) [m] the frontier cell nearest the goal
    started: float  # [s]
    best_distance: float = np.inf  # [m] closest the robot came to the goal so far
    last_progress: float = 0.0  # [s]
    ended: float | None = None  # [s]
    outcome: str = ""  # "succeeded" | "aborted" | "no progress" | "gone" | "switched"

    def update_progress(self, to_go: float, now: float, step: float) -> None:
        """The robot has ``to_go`` [m] left to the goal at ``now`` [s]: progress when that is
        ``step`` [m] less than ever before in this approach (inf: no way there now, none)."""
        if to_go < self.best_distance - step:
            self.best_distance, self.last_progress = to_go, now

    def new_goal(self, goal, anchor, now: float) -> None:
        """The frontier moved: a new goal for it, and progress (its map changed)."""
        self.goal, self.anchor = np.asarray(goal, dtype=float).copy(), anchor
        self.best_distance, self.last_progress = np.inf, now


def counts_at(counts: list[Count], wx, wy) -> np.ndarray:
    """The largest count recorded over each world point (0: none)."""
    wx, wy = np.asarray(wx, dtype=float), np.asarray(wy, dtype=float)
    out = np.zeros(np.shape(wx), dtype=int)
    for c in counts:
        near = (wx - c.x) ** 2 + (wy - c.y) ** 2 <= c.radius ** 2
        if c.across is not None:
            near &= (wx - c.x) * c.across[0] + (wy - c.y) * c.across[1] > 0.0
        out = np.where(near, np.maximum(out, c.count), out)
    return out


class ApproachBook:
    def __init__(self, max_failed_approaches: int, blacklist_radius: float,
                 sensor_range: float):
        self.max_failed = max_failed_approaches
        self.radius = blacklist_radius
        self.sensor_range = sensor_range
        self.failures: list[Count] = []  # not cleared
        self.outings: list[Count] = []  # approaches to open frontiers

    def not_cleared_mask(self, grid) -> np.ndarray:
        """(h, w) bool: cells of ``grid`` where max_failed_approaches failures to clear are
        counted."""
        counts = np.zeros(grid.data.shape, dtype=int)
        for c in self.failures:  # each in the cells round its circle only
            rows, cols = world_window(grid, c.x - c.radius, c.y - c.radius,
                                      c.x + c.radius, c.y + c.radius)
            my, mx = np.mgrid[rows, cols]
            wx, wy = grid.map_to_world(mx, my)
            counts[rows, cols] = np.maximum(counts[rows, cols], counts_at([c], wx, wy))
        return counts >= self.max_failed

    def open_exhausted(self, xy) -> bool:
        """Whether approaches into open space are used up at ``xy`` [m]."""
        return int(counts_at(self.outings, xy[0], xy[1])) >= self.max_failed

    def went_out(self, anchor, goal) -> None:
        """An approach to an open frontier at ``anchor`` [m], seen from ``goal`` [m], starts."""
        count = int(counts_at(self.outings, anchor[0], anchor[1])) + 1
        across = np.asarray(anchor, dtype=float) - np.asarray(goal, dtype=float)
        self.outings.append(Count(float(anchor[0]), float(anchor[1]),
                                  2.0 * self.sensor_range, count, tuple(across)))

    def judge(self, a: Approach, still_there: bool) -> str:
        """Record what the ended approach ``a`` came to: "not cleared", "not cleared: dropped"
        (max_failed_approaches counted there now) or "" (nothing to record)."""
        if a.outcome not in ENDED_GOAL or not still_there:
            return ""
        count = int(counts_at(self.failures, *a.anchor)) + 1
        if a.outcome == "no progress":
            count = max(count, self.max_failed)
        self.failures.append(Count(float(a.anchor[0]), float(a.anchor[1]), self.radius, count))
        return "not cleared: dropped" if count >= self.max_failed else "not cleared"


def is_open(anchor, goal, grid, classes: Classes, sensor_range: float) -> bool:
    """Whether nothing lies beyond the frontier at ``anchor`` seen from ``goal`` (module doc):
    ``classes`` are those of ``grid``'s cells."""
    across = np.asarray(anchor, dtype=float) - np.asarray(goal, dtype=float)
    if np.hypot(*across) < 1e-9:
        return False
    x0, y0, _ = grid.world_to_map(anchor[0] - sensor_range, anchor[1] - sensor_range)
    x1, y1, _ = grid.world_to_map(anchor[0] + sensor_range, anchor[1] + sensor_range)
    rows = slice(int(np.clip(y0, 0, grid.size_y)), int(np.clip(y1 + 1, 0, grid.size_y)))
    cols = slice(int(np.clip(x0, 0, grid.size_x)), int(np.clip(x1 + 1, 0, grid.size_x)))
    wy, wx = np.nonzero(classes.occupied[rows, cols])
    cx, cy = grid.map_to_world(wx + cols.start, wy + rows.start)
    dx, dy = cx - anchor[0], cy - anchor[1]
    beyond = (dx * across[0] + dy * across[1] > 0.0) & (dx * dx + dy * dy <= sensor_range ** 2)
    return int(np.count_nonzero(beyond)) < WALL
