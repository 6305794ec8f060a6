"""The explore node's parameters: explore_lite's names where the meaning is the same, ours
for what explore_lite does not have (path costs through move_base's costmap, information gain
by ray casting, approach bookkeeping). Units in the comments."""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, frame, param

from .region import ACCEPTED, polygon_problem


@dataclass(frozen=True)
class ExploreParams(Params):
    # --- explore_lite's names ---
    robot_base_frame: str = frame("base_footprint", doc="the robot's frame")  # explore_lite:
    #   base_link
    # explore_lite: "costmap"; the SLAM map is better
    costmap_topic: str = param("map", nonempty=True, doc='the grid whose frontiers are explored')
    visualize: bool = param(True, doc='publish ~frontiers')
    planner_frequency: float = param(1.0, gt=0.0, unit="Hz",
                                     doc='rate of the frontier search and goal choice')
    progress_timeout: float = param(30.0, gt=0.0, unit="s",
            doc='a goal not approached for this long is dropped, its frontier not tried again')
    potential_scale: float = param(3.0, ge=0.0, unit="1/m", doc='weight of the path length')
    # 1 m^2 in view is worth 0.1 m of travel, so the robot finishes what is near before it goes
    # for more far away
    gain_scale: float = param(0.3, ge=0.0, unit="1/m^2", doc='weight of the information gain')
    # explore_lite: 0.3; SLAM's map -> odom lags under load
    transform_tolerance: float = param(1.0, gt=0.0, unit="s", doc='oldest robot pose accepted')
    min_frontier_size: float = param(0.5, gt=0.0, unit="m", doc='shorter frontiers are ignored')
    # --- frontier_exploration's explore_boundary, as a parameter ---
    boundary: tuple = param((), what=ACCEPTED,
            doc='[[x, y], ...] in the map frame: nothing outside is explored ([]: no boundary)')
    # --- ours ---
    max_distance: float = param(0.0, ge=0.0, unit="m",
                                doc='straight-line limit from the start (0: no limit)')
    # move_base's global costmap, published as OccupancyGrid
    path_costmap_topic: str = param("move_base/global_costmap/costmap",
            doc="the costmap of the path search ('': the frontier grid, obstacles lethal)")
    sensor_range: float = param(4.0, gt=0.0, unit="m", doc='usable lidar range, for the gain')
    min_gain: float = param(0.3, ge=0.0, unit="m^2",
                            doc='a frontier with less unknown area in view is not worth it')
    goal_clearance: float = param(0.25, ge=0.0, unit="m",
                                  doc='goals keep this far from unknown space')
    max_failed_approaches: int = param(2, ge=1,
                                       doc='failed approaches before a frontier is dropped')
    blacklist_radius: float = param(0.5, gt=0.0, unit="m",
                                    doc='a failure drops the frontiers this near')
    goal_update_distance: float = param(0.5, ge=0.0, unit="m",
            doc='a new goal for the same frontier is sent only when it moved this far')
    switch_margin: float = param(1.0, ge=0.0,
                                 doc='another frontier must score this much better to switch')
    progress_period: float = param(10.0, gt=0.0, unit="s", doc='between progress log lines')
    map_wait: float = param(5.0, gt=0.0, unit="s", doc='wait for a fresh map after a goal ended')

    def rules(self):
        problem = polygon_problem(self.boundary)
        yield not problem, "boundary", f"{ACCEPTED} (here: {problem})"
