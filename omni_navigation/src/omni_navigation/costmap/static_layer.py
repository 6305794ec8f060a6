"""costmap_2d's StaticLayer: the costs of a static occupancy map (map_server's /map)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.params import Params, param

from .costs import NO_INFORMATION, costs_from_occupancy
from .grid import Costmap2D
from .layered import Layer, expand_bounds


@dataclass(frozen=True)
class StaticLayerParams(Params):
    enabled: bool = True
    map_topic: str = param("map", nonempty=True)
    first_map_only: bool = False
    subscribe_to_updates: bool = False
    track_unknown_space: bool = True
    use_maximum: bool = False
    unknown_cost_value: int = -1
    # OccupancyGrid value [0..100] at and above which a cell is lethal
    lethal_cost_threshold: int = param(100, ge=0, le=100)
    trinary_costmap: bool = True


class StaticLayer(Layer):
    """Copies a map into the master grid (resizing a non-rolling master to the map)."""

    def __init__(self, params: StaticLayerParams | None = None):
        super().__init__()
        self.params = (params or StaticLayerParams()).validate()
        self.enabled = self.params.enabled
        self.map: Costmap2D | None = None
        self.map_to_global = (0.0, 0.0, 0.0)  # pose of the map frame in the costmap's frame
        self._updated = False  # the whole map changed
        self._dirty = None  # world bounds of a partial update (map_updates)

    def set_map(self, occupancy: np.ndarray, resolution: float, origin_x: float,
                origin_y: float) -> None:
        """A new map: int8 OccupancyGrid data (rows = y), resolution [m], origin [m]."""
        p = self.params
        costs = costs_from_occupancy(occupancy, p.lethal_cost_threshold, p.unknown_cost_value,
                                     p.track_unknown_space, p.trinary_costmap)
        h, w = costs.shape
        self.map = Costmap2D(w, h, resolution, origin_x, origin_y, NO_INFORMATION)
        self.map.data[:] = costs
        if not self.layered.rolling_window:
            self.layered.resize_map(w, h, resolution, origin_x, origin_y)
        self._updated = True

    def update_region(self, x: int, y: int, occupancy: np.ndarray) -> None:
        """map_msgs/OccupancyGridUpdate: new occupancy (rows = y) for the cells from (x, y)
        [cells] of the current map. ValueError when the window does not fit the map."""
        if self.map is None:
            raise ValueError("a map update before any map")
        h, w = occupancy.shape
        if x < 0 or y < 0 or x + w > self.map.size_x or y + h > self.map.size_y:
            raise ValueError(f"map update {w} x {h} at ({x}, {y}) does not fit the "
                             f"{self.map.size_x} x {self.map.size_y} map")
        p = self.params
        self.map.data[y:y + h, x:x + w] = costs_from_occupancy(
            occupancy, p.lethal_cost_threshold, p.unknown_cost_value, p.track_unknown_space,
            p.trinary_costmap)
        res, ox, oy = self.map.resolution, self.map.origin_x, self.map.origin_y
        self._dirty = (ox + x * res, oy + y * res, ox + (x + w) * res, oy + (y + h) * res)

    def clear_area(self, x: float, y: float, size: float, invert: bool = False) -> None:
        """clear_costmap_recovery on this layer: the map cells outside (``invert``: inside)
        the size x size [m] square around (x, y) (costmap frame) become unknown."""
        if self.map is None:
            return
        tx, ty, tth = self.map_to_global if self.layered.rolling_window else (0.0, 0.0, 0.0)
        c, s = np.cos(tth), np.sin(tth)
        mx, my = c * (x - tx) + s * (y - ty), -s * (x - tx) + c * (y - ty)
        self.map.clear_square(mx, my, size, invert)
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
