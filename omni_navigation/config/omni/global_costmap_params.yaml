# Global costmap, "omni" profile: the map from map_server, the lidar's obstacles, inflation.
global_costmap:
  global_frame: map
  update_frequency: 5.0     # the lidar runs at 5 Hz: more updates see no new data
  publish_frequency: 1.0    # for rviz only; a full 20 x 20 m grid is 160,000 cells
  plugins:
    - {name: static_layer, type: "costmap_2d::StaticLayer"}
    - {name: obstacle_layer, type: "costmap_2d::ObstacleLayer"}
    - {name: inflation_layer, type: "costmap_2d::InflationLayer"}
  static_layer:
    map_topic: map
    track_unknown_space: true
  obstacle_layer:
    observation_sources: scan
    # 360 beams, 0.12-5.0 m; inf = no return within 5 m: clears free space (inf_is_valid)
    scan: {sensor_frame: sensor_lidar, data_type: LaserScan, topic: scan, marking: true,
           clearing: true, obstacle_range: 3.0, raytrace_range: 4.0, inf_is_valid: true}
  inflation_layer:
    # The narrowest maze passage is 0.83 m: at its centre a wall cell is ~0.39 m away; with
    # radius 0.6 and factor 5 the centre costs 252 exp(-5 (0.39 - 0.16)) = 80 and the cells
    # 0.1 m off-centre ~145, so the planner keeps to the middle of corridors and doorways.
    inflation_radius: 0.6
    cost_scaling_factor: 5.0
