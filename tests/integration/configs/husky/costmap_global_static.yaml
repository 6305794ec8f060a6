# Mimics Husky's husky_navigation/config/costmap_global_static.yaml (noetic): the same names and
# values, in our own file; loaded into global_costmap.
global_frame: map
rolling_window: false
track_unknown_space: true

plugins:
  - {name: static, type: "costmap_2d::StaticLayer"}
  - {name: inflation, type: "costmap_2d::InflationLayer"}
