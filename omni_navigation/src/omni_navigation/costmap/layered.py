"""costmap_2d's plugin interface (Layer) and the LayeredCostmap that combines the layers.

Each update cycle: (rolling window) move every grid with the robot; ask every layer for the
window it changed (``update_bounds``); reset the master grid in that window; let every layer
write into it in order (``update_costs``). Bounds are world rectangles (min_x, min_y, max_x,
max_y) [m] in the costmap's global frame.
"""
from __future__ import annotations

import numpy as np

from .costs import FREE_SPACE, NO_INFORMATION
from .footprint import circumscribed_radius, inscribed_radius
from .grid import Costmap2D

EMPTY_BOUNDS = (np.inf, np.inf, -np.inf, -np.inf)


def expand_bounds(bounds, min_x, min_y, max_x, max_y):
    return (min(bounds[0], min_x), min(bounds[1], min_y),
            max(bounds[2], max_x), max(bounds[3], max_y))


class Layer:
    """One source of costs. Subclasses override the hooks they need."""

    name = "layer"
    plugin = ""  # the pluginlib type it was loaded as (``costmap.layers``)
    sizes_master = False  # its map sets the master grid's size (costmap_2d's size lock)

    def __init__(self):
        self.enabled = True
        self.layered: LayeredCostmap | None = None

    def initialize(self, layered: "LayeredCostmap", name: str) -> None:
        self.layered, self.name = layered, name
        self.on_initialize()

    def on_initialize(self) -> None:
        """Called once the layer knows its LayeredCostmap."""

    def match_size(self) -> None:
        """The master grid was resized: resize own grids to match."""

    def update_origin(self, origin_x: float, origin_y: float) -> None:
        """The rolling window moved."""

    def update_bounds(self, robot_x: float, robot_y: float, robot_yaw: float, bounds):
        """Return ``bounds`` expanded by the area this layer changed since the last update."""
        return bounds

    def update_costs(self, master: Costmap2D, x0: int, y0: int, x1: int, y1: int) -> None:
        """Write this layer's costs into ``master.data[y0:y1, x0:x1]``."""

    def reset(self) -> None:
        """Forget everything observed (clear_costmaps)."""

    def on_footprint_changed(self) -> None:
        """The robot footprint (and so the inscribed radius) changed."""

    @property
    def keeps_unknown(self) -> bool:
        """The master grid starts unknown for this layer (a static layer tracking unknown)."""
        return False

    def cost_for_distance(self, distance_m):
        """The inflation cost at ``distance_m`` [m] from an obstacle (None: not inflating)."""
        return None

    def reconfigure(self, params) -> None:
        """New parameters (dynamic_reconfigure): used from the next update, over the whole map."""
        self.params = params
        self.enabled = params.enabled
        if self.layered is not None:
            self.layered.update_everywhere = True


class LayeredCostmap:
    """The master grid plus the ordered layers that fill it."""

    def __init__(self, resolution: float, size_x: int, size_y: int, origin_x: float = 0.0,
                 origin_y: float = 0.0, rolling_window: bool = False,
                 track_unknown: bool = False):
        default = NO_INFORMATION if track_unknown else FREE_SPACE
        self.master = Costmap2D(size_x, size_y, resolution, origin_x, origin_y, default)
        self.rolling_window = rolling_window
        self.layers: list[Layer] = []
        self.footprint = np.zeros((0, 2))
        self.inscribed_radius = 0.0  # [m]
        self.circumscribed_radius = 0.0  # [m]
        self.last_bounds = (0, 0, 0, 0)  # cell window of the last update
        self.update_everywhere = False  # the next update covers the whole grid (a layer changed)

    def add_layer(self, layer: Layer, name: str) -> None:
        layer.initialize(self, name)
        self.layers.append(layer)

    def layer(self, name: str) -> Layer:
        for layer in self.layers:
            if layer.name == name:
                return layer
        raise KeyError(name)

    def set_footprint(self, pts: np.ndarray) -> None:
        self.footprint = np.asarray(pts, dtype=float)
        self.inscribed_radius = inscribed_radius(self.footprint)
        self.circumscribed_radius = circumscribed_radius(self.footprint)
        for layer in self.layers:
            layer.on_footprint_changed()

    def resize_map(self, size_x: int, size_y: int, resolution: float, origin_x: float,
                   origin_y: float) -> None:
        self.master.resize(size_x, size_y, resolution, origin_x, origin_y)
        for layer in self.layers:
            layer.match_size()

    def update_map(self, robot_x: float, robot_y: float, robot_yaw: float) -> None:
        m = self.master
        if self.rolling_window:
            ox = robot_x - m.size_x * m.resolution / 2.0
            oy = robot_y - m.size_y * m.resolution / 2.0
            m.update_origin(ox, oy)
            for layer in self.layers:
                layer.update_origin(m.origin_x, m.origin_y)
        bounds = EMPTY_BOUNDS
        for layer in self.layers:
            if layer.enabled:
                bounds = layer.update_bounds(robot_x, robot_y, robot_yaw, bounds)
        if self.rolling_window or self.update_everywhere:
            x0, y0, x1, y1 = 0, 0, m.size_x, m.size_y
            self.update_everywhere = False
        else:
            x0, y0, x1, y1 = self.cell_window(bounds)
        self.last_bounds = (x0, y0, x1, y1)
        if x1 <= x0 or y1 <= y0:
            return
        m.data[y0:y1, x0:x1] = m.default_value
        for layer in self.layers:
            if layer.enabled:
                layer.update_costs(m, x0, y0, x1, y1)

    def cell_window(self, bounds):
        """Cell window [x0, x1) x [y0, y1) covering world bounds, clipped to the grid."""
        m = self.master
        if not bounds[0] <= bounds[2]:
            return 0, 0, 0, 0
        g = m.geometry
        x0, y0 = (int(np.floor(v)) for v in g.world_to_grid(bounds[0], bounds[1]))
        x1, y1 = (int(np.floor(v)) + 1 for v in g.world_to_grid(bounds[2], bounds[3]))
        return (max(0, x0), max(0, y0), min(m.size_x, x1), min(m.size_y, y1))

    def circumscribed_cost(self) -> int:
        """The first inflating layer's cost at the circumscribed radius (0: none inflates)."""
        for layer in self.layers:
            cost = layer.cost_for_distance(self.circumscribed_radius)
            if cost is not None:
                return int(cost)
        return 0

    def reset(self) -> None:
        self.master.reset()
        for layer in self.layers:
            layer.reset()
