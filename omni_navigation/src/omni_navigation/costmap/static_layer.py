"""costmap_2d's StaticLayer: the costs of a static occupancy map (map_server's /map).

Incremental as costmap_2d's with ``subscribe_to_updates``: a map_msgs/OccupancyGridUpdate
(:meth:`StaticLayer.update_region`) rewrites its window only, and only that window goes into the
layered costmap's update bounds (the inflation layer widens them by its radius), as
costmap_2d's incomingUpdate. Ours beyond costmap_2d (whose incomingMap re-reads every cell and
marks the whole map): a whole map of the size, resolution and origin of the current one is
compared with it cell for cell first, and only the window of the cells that differ is re-read
and marked (none when it is the same map, e.g. slam_gmapping's next map after its
``map_updates`` window); ``set_map(..., incremental=False)`` is costmap_2d's way. The master
grid is resized only when the map's size, resolution or origin differ from it (costmap_2d's
incomingMap), so the other layers keep what they hold.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.grid_diff import changed_window, check_fits
from omni_common.params import Params, param
from omni_common.se2 import inverse_transform_points

from .costs import NO_INFORMATION, costs_from_occupancy
from .grid import Costmap2D
from .layered import EMPTY_BOUNDS, Layer, expand_bounds


@dataclass(frozen=True)
class StaticLayerParams(Params):
    enabled: bool = param(True, doc='the layer is used')
    map_topic: str = param("map", nonempty=True, doc='the map it copies')
    first_map_only: bool = param(False, doc='ignore the maps after the first one')
    subscribe_to_updates: bool = param(False, doc='also read <map_topic>_updates')
    track_unknown_space: bool = param(True, doc='unknown map cells stay unknown, not free')
    use_maximum: bool = param(False, doc='combine with the master grid by maximum, not overwrite')
    unknown_cost_value: int = param(-1, doc='the map value read as unknown')
    lethal_cost_threshold: int = param(100, ge=0, le=100,
                                       doc='map values from here on are lethal')
    trinary_costmap: bool = param(True, doc='only free, lethal and unknown (no costs between)')


class StaticLayer(Layer):
    """Copies a map into the master grid (resizing a non-rolling master to the map)."""

    sizes_master = True

    def __init__(self, params: StaticLayerParams | None = None):
        super().__init__()
        self.params = (params or StaticLayerParams()).validate()
        self.enabled = self.params.enabled
        self.map: Costmap2D | None = None
        self.map_to_global = (0.0, 0.0, 0.0)  # pose of the map frame in the costmap's frame
        self._updated = False  # the whole map changed
        self._dirty = None  # world bounds of partial updates (map_updates, a changed window)
        # the occupancy the map's costs were read from, and with which parameters (None: the
        # costs are not those of a map received, e.g. after clear_area)
        self.occupancy: np.ndarray | None = None
        self._read_with = None

    @property
    def keeps_unknown(self) -> bool:
        return self.params.track_unknown_space

    def set_map(self, occupancy: np.ndarray, resolution: float, origin_x: float,
                origin_y: float, incremental: bool = True) -> str:
        """A new map: int8 OccupancyGrid data (rows = y), resolution [m], origin [m]. Returns
        what it changed: "resized", "whole", "window" or "none" (the same map again).
        ``incremental`` False: every cell re-read and marked, as costmap_2d."""
        if incremental and self._same_geometry(occupancy.shape, resolution, origin_x,
                                               origin_y):
            window = changed_window(self.occupancy, occupancy)
            if window is None:
                return "none"
            x0, y0, x1, y1 = window
            self.update_region(x0, y0, occupancy[y0:y1, x0:x1])
            return "window"
        h, w = occupancy.shape
        self.map = Costmap2D(w, h, resolution, origin_x, origin_y, NO_INFORMATION)
        self.map.data[:] = self._costs(occupancy)
        self._remember(occupancy.copy())
        m = self.layered.master
        resized = not self.layered.rolling_window and (
            (m.size_x, m.size_y, m.resolution, m.origin_x, m.origin_y)
            != (w, h, float(resolution), float(origin_x), float(origin_y)))
        if resized:
            self.layered.resize_map(w, h, resolution, origin_x, origin_y)
        self._updated = True
        return "resized" if resized else "whole"

    def _same_geometry(self, shape, resolution, origin_x, origin_y) -> bool:
        """The current map was read from a map of this size, resolution and origin with the
        current parameters (so only cells that differ need reading)."""
        mp = self.map
        return (self.occupancy is not None and self._read_with is self.params
                and self.occupancy.shape == tuple(shape)
                and (mp.resolution, mp.origin_x, mp.origin_y)
                == (float(resolution), float(origin_x), float(origin_y)))

    def _costs(self, occupancy: np.ndarray) -> np.ndarray:
        p = self.params
        return costs_from_occupancy(occupancy, p.lethal_cost_threshold, p.unknown_cost_value,
                                    p.track_unknown_space, p.trinary_costmap)

    def _remember(self, occupancy: np.ndarray | None) -> None:
        self.occupancy, self._read_with = occupancy, self.params

    def update_region(self, x: int, y: int, occupancy: np.ndarray) -> None:
        """map_msgs/OccupancyGridUpdate: new occupancy (rows = y) for the cells from (x, y)
        [cells] of the current map. ValueError when the window does not fit the map."""
        if self.map is None:
            raise ValueError("a map update before any map")
        h, w = occupancy.shape
        check_fits(x, y, occupancy.shape, self.map.data.shape, "map update")
        if h == 0 or w == 0:
            return
        known = self.occupancy is not None and self._read_with is self.params
        if known and np.array_equal(self.occupancy[y:y + h, x:x + w], occupancy):
            return  # already applied (the whole map of the same time came first)
        self.map.data[y:y + h, x:x + w] = self._costs(occupancy)
        if known:
            self.occupancy[y:y + h, x:x + w] = occupancy
        # the cells' centres, so that the layered costmap's cell window is this one exactly
        x0, y0 = self.map.map_to_world(x, y)
        x1, y1 = self.map.map_to_world(x + w - 1, y + h - 1)
        self._dirty = expand_bounds(self._dirty or EMPTY_BOUNDS, float(x0), float(y0),
                                    float(x1), float(y1))

    def clear_area(self, x: float, y: float, size: float, invert: bool = False) -> None:
        """clear_costmap_recovery on this layer: the map cells outside (``invert``: inside)
        the size x size [m] square around (x, y) (costmap frame) become unknown."""
        if self.map is None:
            return
        to_global = self.map_to_global if self.layered.rolling_window else (0.0, 0.0, 0.0)
        mx, my = inverse_transform_points(to_global, (x, y))
        self.map.clear_square(float(mx), float(my), size, invert)
        self._remember(None)  # the next map is read whole again, as costmap_2d
        self._updated = True

    def update_bounds(self, robot_x, robot_y, robot_yaw, bounds):
        if self.map is None:
            return bounds
        if self.layered.rolling_window:
            m = self.layered.master
            return expand_bounds(bounds, m.origin_x, m.origin_y,
                                 m.origin_x + m.size_x * m.resolution,
                                 m.origin_y + m.size_y * m.resolution)
        if self._dirty is not None:
            bounds = expand_bounds(bounds, *self._dirty)
            self._dirty = None
        if not self._updated:
            return bounds
        self._updated = False
        mp = self.map
        return expand_bounds(bounds, mp.origin_x, mp.origin_y,
                             mp.origin_x + mp.size_x * mp.resolution,
                             mp.origin_y + mp.size_y * mp.resolution)

    def update_costs(self, master, x0, y0, x1, y1):
        if self.map is None:
            return
        window = self._window_costs(master, x0, y0, x1, y1)
        target = master.data[y0:y1, x0:x1]
        if self.params.use_maximum:
            known = window != NO_INFORMATION
            take = known & ((target == NO_INFORMATION) | (target < window))
            target[take] = window[take]
        else:
            target[:] = window

    def _window_costs(self, master, x0, y0, x1, y1) -> np.ndarray:
        if not self.layered.rolling_window:
            return self.map.data[y0:y1, x0:x1]
        mx, my = np.meshgrid(np.arange(x0, x1), np.arange(y0, y1))
        wx, wy = master.map_to_world(mx, my)
        tx, ty, tth = self.map_to_global
        dx, dy = wx - tx, wy - ty
        c, s = np.cos(tth), np.sin(tth)
        return self.map.cost_at(c * dx + s * dy, -s * dx + c * dy, outside=NO_INFORMATION)

    def reset(self):
        self._updated = self.map is not None
