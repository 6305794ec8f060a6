"""Frontier exploration (explore_lite-like, no ROS here): frontiers on the SLAM map, goals and
path costs through the costmap, information gain by ray casting, failed approaches dropped."""
from .explorer import Decision, Explorer
from .frontiers import Frontier, classify, find_frontiers, map_grid
from .params import ExploreParams

__all__ = ["Decision", "Explorer", "ExploreParams", "Frontier", "classify", "find_frontiers",
           "map_grid"]
