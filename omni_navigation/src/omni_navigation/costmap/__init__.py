"""costmap_2d in Python: a layered cost grid (static, obstacle, inflation layers)."""
from .config import build_costmap
from .costs import FREE_SPACE, INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION
from .grid import Costmap2D
from .inflation_layer import InflationLayer, InflationLayerParams, inflation_cost
from .layered import Layer, LayeredCostmap
from .obstacle_layer import Observation, ObservationSource, ObstacleLayer, ObstacleLayerParams
from .params import CostmapParams
from .static_layer import StaticLayer, StaticLayerParams

__all__ = ["CostmapParams", "build_costmap", "FREE_SPACE", "INSCRIBED_INFLATED_OBSTACLE",
           "LETHAL_OBSTACLE", "NO_INFORMATION", "Costmap2D", "InflationLayer",
           "InflationLayerParams", "inflation_cost", "Layer", "LayeredCostmap", "Observation",
           "ObservationSource", "ObstacleLayer", "ObstacleLayerParams", "StaticLayer",
           "StaticLayerParams"]
