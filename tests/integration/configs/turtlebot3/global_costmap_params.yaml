# Mimics TurtleBot3's turtlebot3_navigation/param/global_costmap_params.yaml (noetic): the same
# names and values, in our own file; loaded into move_base's namespace.
global_costmap:
  global_frame: map
  robot_base_frame: base_footprint

  update_frequency: 10.0
  publish_frequency: 10.0
  transform_tolerance: 0.5

  static_map: true
