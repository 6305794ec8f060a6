"""The parameters of slam_gmapping, by concern: the node's own here, the filter's
(:class:`omni_slam.filter.params.FilterParams`), the front end's
(:class:`omni_slam.frontend.params.FrontendParams`) and loop closure's
(:class:`omni_slam.loops.params.LoopParams`), held together by :class:`GMappingParams`.

Every name stays flat, as the ROS ``slam_gmapping`` node has it (gmapping 1.4, ROS wiki
"gmapping"): the node reads each group's fields from ``~`` under their own names
(:mod:`omni_common.param_groups`), so a YAML file written for slam_gmapping loads unchanged.
``publish_map_updates`` and ``map_full_every`` (:mod:`omni_slam.map_updates`) are ours.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from omni_common.param_groups import Groups, from_flat, group
from omni_common.params import Params, frame, param
from omni_slam.filter.params import FilterParams
from omni_slam.frontend.params import FrontendParams
from omni_slam.loops.params import LoopParams


@dataclass(frozen=True)
class NodeParams(Params):
    """The wrapper's: frames, scan throttling, map and tf publishing."""

    base_frame: str = frame("base_link", doc="the robot's frame")
    map_frame: str = frame("map", doc="the map's frame")
    odom_frame: str = frame("odom", doc="the odometry's frame")
    throttle_scans: int = param(1, ge=1, le=1000, doc='process one scan in every n')
    map_update_interval: float = param(5.0, gt=0.0, unit="s",
                                       doc='between two map recalculations')
    transform_publish_period: float = param(0.05, ge=0.0, unit="s",
                                            doc='between map -> odom broadcasts (0: none)')
    tf_delay: float = param(0.05, ge=0.0, unit="s",
                            doc='tf lookup delay (= transform_publish_period there)')
    occ_thresh: float = param(0.25, ge=0.0, le=1.0,
                              doc='occupancy above which a cell is occupied')
    # map_updates (map_msgs/OccupancyGridUpdate): for each map of the last one's size and
    # origin (omni_slam.map_updates)
    publish_map_updates: bool = param(True,
            doc='publish map_updates, the window of the cells changed since the last map')
    map_full_every: int = param(1, ge=1, le=1000,
            doc='the whole map on map at every n-th map and when its size or origin changes, '
                'the others only on map_updates (1: every map, as slam_gmapping)')


@dataclass(frozen=True)
class GMappingParams(Groups):
    node: NodeParams = group(NodeParams)
    filter: FilterParams = group(FilterParams)
    frontend: FrontendParams = group(FrontendParams)
    loops: LoopParams = group(LoopParams)

    def resolve_ranges(self, range_max: float) -> "GMappingParams":
        """maxRange / maxUrange from a scan's ``range_max`` [m] (FilterParams.resolve_ranges)."""
        return dataclasses.replace(self, filter=self.filter.resolve_ranges(range_max))


def from_mapping(values: dict) -> GMappingParams:
    """Build the parameters from a flat dict (YAML, parameter server); unknown keys are ignored.

    Ints given for float fields are converted; a wrong type raises ValueError naming the field
    (each group by the reader every node uses: :func:`omni_common.params.from_mapping`).
    """
    return from_flat(GMappingParams, values)
