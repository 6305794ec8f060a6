"""When slam_gmapping sends the whole map on ``map`` and when only what changed on ``map_updates``.

ROS's slam_gmapping publishes the whole map every ``map_update_interval``; ours does too by
default (``map_full_every`` 1). With ``publish_map_updates`` each map whose size and origin
are the last one's also gives the window of the cells that changed since the last map
(map_msgs/OccupancyGridUpdate, the convention of costmap_2d's ``costmap_updates``), which a
costmap's static layer with ``subscribe_to_updates`` applies alone. With ``map_full_every`` N,
the whole map goes out at every N-th map only (and whenever its size or origin changes, or
mapping starts again), the others as their window only.

When the best particle changes, the whole map may shift: the window is then large, as it is
what changed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.grid_diff import changed_window


@dataclass(frozen=True)
class MapOutput:
    full: bool  # publish the whole grid (map, map_metadata)
    window: tuple[int, int, int, int] | None  # (x0, y0, x1, y1) [cells] for map_updates


class MapUpdatePolicy:
    """Decides each map's output from the map before it (int8 data (h, w), origin [m])."""

    def __init__(self, full_every: int = 1, updates: bool = True):
        self.full_every = full_every
        self.updates = updates
        self.last: np.ndarray | None = None
        self.last_origin = None
        self.since_full = 0

    def reset(self) -> None:
        """Mapping starts again: the next map goes out whole."""
        self.last = self.last_origin = None

    def next(self, data: np.ndarray, origin) -> MapOutput:
        """The output of a new map (``data`` is kept, not copied: pass a grid not changed after)."""
        origin = tuple(float(v) for v in origin)
        same = (self.last is not None and self.last.shape == data.shape
                and self.last_origin == origin)
        window = changed_window(self.last, data) if same and self.updates else None
        self.last, self.last_origin = data, origin
        self.since_full += 1
        full = not same or not self.updates or self.since_full >= self.full_every
        if full:
            self.since_full = 0
        return MapOutput(full, window)
