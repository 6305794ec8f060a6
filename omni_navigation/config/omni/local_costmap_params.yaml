# Local costmap, "omni" profile: a rolling 3 x 3 m window in odom around the robot.
local_costmap:
  global_frame: odom
  update_frequency: 10.0    # every control cycle (controller_frequency 10 Hz)
  publish_frequency: 2.0
  rolling_window: true
  width: 3.0                # DWA simulates 1.2 s at 0.5 m/s = 0.6 m ahead: 1.5 m half-width
  height: 3.0               # is plenty and keeps the grid at 60 x 60 cells
  resolution: 0.05
  plugins:
    - {name: obstacle_layer, type: "costmap_2d::ObstacleLayer"}
    - {name: inflation_layer, type: "costmap_2d::InflationLayer"}
  obstacle_layer:
    observation_sources: scan
    # expected_update_rate: the lidar gives a scan every 0.2 s; silent for 1 s (4 scans lost)
    # it is out of date and move_base stops the robot until scans come again (the report set
    # none: a dead lidar went unnoticed)
    scan: {sensor_frame: sensor_lidar, data_type: LaserScan, topic: scan, marking: true,
           clearing: true, obstacle_range: 2.5, raytrace_range: 3.0, inf_is_valid: true,
           expected_update_rate: 1.0}
  inflation_layer:
    inflation_radius: 0.6   # as the global costmap, so DWA's obstacle cost agrees with the plan
    cost_scaling_factor: 5.0
