# Mimics TurtleBot3's turtlebot3_navigation/param/local_costmap_params.yaml (noetic): the same
# names and values, in our own file; loaded into move_base's namespace.
local_costmap:
  global_frame: odom
  robot_base_frame: base_footprint

  update_frequency: 10.0
  publish_frequency: 10.0
  transform_tolerance: 0.5

  static_map: false
  rolling_window: true
  width: 3
  height: 3
  resolution: 0.05
