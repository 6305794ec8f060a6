# move_base while exploring (launch/mapping.launch driver:=explore): loaded after the omni
# profile's files; only what exploring needs differently.
global_costmap:
  # As explore_lite setups: the costmap tracks unknown space, so its obstacle layer leaves
  # what no scan has seen unknown (without it the layer writes free space over the whole
  # grid) and the plan through the growing SLAM map knows what it has not seen. The static
  # layer already follows /map (track_unknown_space: true) and resizes with it; the planner
  # already allows unknown cells (GlobalPlanner allow_unknown: true).
  track_unknown_space: true
  static_layer:
    # slam_gmapping's map_updates (ours: ROS's slam_gmapping has none; costmap_2d's default
    # false): only the window of the cells a map changed is re-read and re-inflated
    subscribe_to_updates: true
local_costmap:
  # Unknown space is what neither the SLAM map nor a scan since the cell came into the rolling
  # window has seen: the UnknownSpeed critic slows the robot down near it, and no trajectory
  # ends in it (ObstacleFootprint). The map's static layer keeps cells the SLAM knows known
  # (the global plan runs through them, and the path critics need them passable); the
  # obstacle layer clears what the lidar sees before the SLAM map (every 2 s) has it.
  track_unknown_space: true
  plugins:
    - {name: static_layer, type: "costmap_2d::StaticLayer"}
    - {name: obstacle_layer, type: "costmap_2d::ObstacleLayer"}
    - {name: inflation_layer, type: "costmap_2d::InflationLayer"}
  static_layer:
    map_topic: map
    track_unknown_space: true
    subscribe_to_updates: true  # as the global costmap's
DWAPlannerROS:
  critics: [Oscillation, ObstacleFootprint, UnknownSpeed, PathDist, GoalDist, PathAlign,
            GoalAlign, Twirling]
  # 0.15 m/s at unknown space: 0.03 m between two scans (5 Hz) and stopped within 0.006 m at
  # acc_lim 2 m/s^2; full speed (0.4 m/s) from 0.5 m away (0.08 m per scan, 0.04 m to stop)
  max_vel_unknown: 0.15
  unknown_slowdown_dist: 0.5
  # The SLAM matches best when the heading holds (the omni base needs no turning; goals keep
  # the heading): twirling 5 (omni profile 0.5) makes a turn of 1 rad/s cost as much as ~3 cells
  # of path distance. At 0.4 m/s (omni profile 0.5), as the slam_maze test's tour.
  twirling_scale: 5.0
  max_vel_x: 0.4
  min_vel_x: -0.4
  max_vel_y: 0.4
  min_vel_y: -0.4
  max_vel_trans: 0.4
# the lidar sees all around: no turning on the spot to clear the costmap either
clearing_rotation_allowed: false
