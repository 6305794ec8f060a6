"""costmap_2d's InflationLayer: costs decaying exponentially with the distance to obstacles.

cost(d) = 254 at an obstacle cell (d = 0), 253 within the inscribed radius, else
252 exp(-cost_scaling_factor (d - inscribed_radius)), for cells within inflation_radius of a
lethal cell; d [m] is the distance between cell centres (exact Euclidean distance transform).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from omni_common.params import Params, param

from .costs import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION
from .layered import Layer


@dataclass(frozen=True)
class InflationLayerParams(Params):
    enabled: bool = param(True, doc='the layer is used')
    inflation_radius: float = param(0.55, ge=0.0, unit="m",
                                    doc='costs reach this far from an obstacle')
    cost_scaling_factor: float = param(10.0, ge=0.0, unit="1/m",
                                       doc='decay rate of the cost with the distance')
    inflate_unknown: bool = param(False, doc='unknown cells are inflated too')


def inflation_cost(distance_m, inscribed_radius: float, cost_scaling_factor: float):
    """costmap_2d's computeCost for distances [m] (array or scalar) -> uint8 costs."""
    d = np.asarray(distance_m, dtype=float)
    decay = (INSCRIBED_INFLATED_OBSTACLE - 1) * np.exp(-cost_scaling_factor *
                                                       (d - inscribed_radius))
    cost = np.where(d <= inscribed_radius, INSCRIBED_INFLATED_OBSTACLE,
                    np.floor(np.clip(decay, 0, 252)))
    cost = np.where(d == 0.0, LETHAL_OBSTACLE, cost)
    return cost.astype(np.uint8)


class InflationLayer(Layer):
    def __init__(self, params: InflationLayerParams | None = None):
        super().__init__()
        self.params = (params or InflationLayerParams()).validate()
        self.enabled = self.params.enabled

    def cost_for_distance(self, distance_m):
        return inflation_cost(distance_m, self.layered.inscribed_radius,
                              self.params.cost_scaling_factor)

    def update_bounds(self, robot_x, robot_y, robot_yaw, bounds):
        if not bounds[0] <= bounds[2]:
            return bounds
        r = self.params.inflation_radius
        return (bounds[0] - r, bounds[1] - r, bounds[2] + r, bounds[3] + r)

    def update_costs(self, master, x0, y0, x1, y1):
        res = master.resolution
        rc = int(np.ceil(self.params.inflation_radius / res))  # cell_inflation_radius
        ex0, ey0 = max(0, x0 - rc), max(0, y0 - rc)
        ex1, ey1 = min(master.size_x, x1 + rc), min(master.size_y, y1 + rc)
        lethal = master.data[ey0:ey1, ex0:ex1] == LETHAL_OBSTACLE
        if not lethal.any():
            return
        dist = distance_transform_edt(~lethal)[y0 - ey0:y1 - ey0, x0 - ex0:x1 - ex0]
        cost = self.cost_for_distance(dist * res)
        cost[dist > rc] = 0
        old = master.data[y0:y1, x0:x1]
        if self.params.inflate_unknown:
            unknown_take = cost > 0
        else:
            unknown_take = cost >= INSCRIBED_INFLATED_OBSTACLE
        unknown = old == NO_INFORMATION
        master.data[y0:y1, x0:x1] = np.where(unknown, np.where(unknown_take, cost, old),
                                             np.maximum(old, cost))
