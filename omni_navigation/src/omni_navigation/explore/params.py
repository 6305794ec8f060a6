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
    robot_base_frame: str = frame("base_footprint")  # explore_lite: base_link
    # the grid whose frontiers are explored (explore_lite: "costmap"; the SLAM map is better)
    costmap_topic: str = param("map", nonempty=True)
    visualize: bool = True  # publish ~frontiers (visualization_msgs/MarkerArray)
    planner_frequency: float = param(1.0, gt=0.0, unit="Hz")  # frontier search and goal choice
    # a goal not approached for this long is dropped, its frontier not tried again
    progress_timeout: float = param(30.0, gt=0.0, unit="s")
    potential_scale: float = param(3.0, ge=0.0, unit="1/m")  # weight of the path length
    # weight of the information gain: 1 m^2 in view is worth 0.1 m of travel, so the robot
    # finishes what is near before it goes for more far away
    gain_scale: float = param(0.3, ge=0.0, unit="1/m^2")
    # oldest robot pose accepted (explore_lite: 0.3; SLAM's map -> odom lags under load)
    transform_tolerance: float = param(1.0, gt=0.0, unit="s")
    min_frontier_size: float = param(0.5, gt=0.0, unit="m")  # shorter frontiers are ignored
    # --- frontier_exploration's explore_boundary, as a parameter ---
    # [[x, y], ...] [m] in the map frame: nothing outside is explored; () = no boundary
    boundary: tuple = ()
    # --- ours ---
    max_distance: float = param(0.0, ge=0.0, unit="m")  # from the start; 0 = no limit
    # the costmap whose costs the path search uses (move_base's global costmap, published as
    # OccupancyGrid); "" = the frontier grid itself (obstacles lethal, no inflation)
    path_costmap_topic: str = "move_base/global_costmap/costmap"
    sensor_range: float = param(4.0, gt=0.0, unit="m")  # usable lidar range, for the gain
    min_gain: float = param(0.3, ge=0.0, unit="m^2")  # less unknown area in view: not worth it
    goal_clearance: float = param(0.25, ge=0.0, unit="m")  # goals keep this far from unknown
    max_failed_approaches: int = param(2, ge=1)  # then the frontier is dropped
    blacklist_radius: float = param(0.5, gt=0.0, unit="m")  # a failure drops frontiers this near
    # a new goal for the same frontier is sent only when it moved this far
    goal_update_distance: float = param(0.5, ge=0.0, unit="m")
    switch_margin: float = param(1.0, ge=0.0)  # another frontier must score this much better
    progress_period: float = param(10.0, gt=0.0, unit="s")  # between progress log lines
    map_wait: float = param(5.0, gt=0.0, unit="s")  # for a fresh map after a goal ended

    def rules(self):
        problem = polygon_problem(self.boundary)
        yield not problem, "boundary", f"{ACCEPTED} (here: {problem})"
