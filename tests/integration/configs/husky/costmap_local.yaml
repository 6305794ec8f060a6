# Mimics Husky's husky_navigation/config/costmap_local.yaml (noetic): the same names and values,
# in our own file; loaded into local_costmap (Husky's move_base.launch then sets width and
# height 10.0).
global_frame: odom
rolling_window: true

plugins:
  - {name: obstacles_laser, type: "costmap_2d::ObstacleLayer"}
  - {name: inflation, type: "costmap_2d::InflationLayer"}
