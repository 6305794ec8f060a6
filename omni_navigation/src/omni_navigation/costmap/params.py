"""costmap_2d's own parameters (Costmap2DROS's names and defaults), units."""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, frame, param

from .footprint import footprint_from_radius, pad_footprint, parse_footprint


@dataclass(frozen=True)
class CostmapParams(Params):
    """The costmap's own parameters (costmap_2d's Costmap2DROS)."""

    global_frame: str = frame("map", doc="the costmap's frame")
    robot_base_frame: str = frame("base_link", doc="the robot's frame")
    transform_tolerance: float = param(0.3, ge=0.0, unit="s",
                                       doc='oldest robot pose accepted')
    update_frequency: float = param(5.0, ge=0.0, unit="Hz", doc='rate of the costmap updates')
    publish_frequency: float = param(0.0, ge=0.0, unit="Hz",
                                     doc='rate of publishing the costmap (0: never)')
    rolling_window: bool = param(False, doc='the costmap moves with the robot, centred on it')
    always_send_full_costmap: bool = param(False,
            doc='publish the whole grid each time, not costmap_updates')
    # (ignored when a static layer sizes a non-rolling map)
    width: float = param(10.0, gt=0.0, unit="m", doc="the costmap's width")
    height: float = param(10.0, gt=0.0, unit="m", doc="the costmap's height")
    resolution: float = param(0.05, gt=0.0, unit="m/cell", doc='side of a cell')
    origin_x: float = param(0.0, unit="m", doc="x of the costmap's corner in global_frame")
    origin_y: float = param(0.0, unit="m", doc="y of the costmap's corner in global_frame")
    footprint: str = param("[]",
            doc='polygon [[x, y], ...] [m] in robot_base_frame; overrides robot_radius')
    robot_radius: float = param(0.46, gt=0.0, unit="m",
                                doc='radius of a round robot (without a footprint)')
    footprint_padding: float = param(0.01, unit="m", doc='added around the footprint')
    # the master's default is unknown, and the obstacle layers' default (costmap_2d)
    track_unknown_space: bool = param(False, doc='cells start unknown, not free')

    def validate(self) -> "CostmapParams":
        super().validate()
        self.footprint_polygon()
        return self

    def footprint_polygon(self):
        """The padded footprint polygon (n, 2) [m]: ``footprint`` if given, else a circle."""
        pts = parse_footprint(self.footprint)
        if len(pts) == 0:
            return footprint_from_radius(self.robot_radius + self.footprint_padding)
        return pad_footprint(pts, self.footprint_padding)
