# The report's costmap_common_params.yaml (car_4wd/param), values verbatim (as listed in
# reference/original_repo.md and the report's section 5.3.1). Loaded by
# navigation.launch into both move_base/global_costmap and move_base/local_costmap, as the
# report's move_base launch did. Known defects kept on purpose (this is the `report` profile):
# robot_radius 0.09 m is half the real reach of the wheels (~0.18 m).
obstacle_range: 3.0
raytrace_range: 3.5

robot_radius: 0.09

inflation_radius: 1.0
cost_scaling_factor: 3.0

observation_sources: scan
# Corrected: the report's sensor_frame was `laser_scan`, a frame that does not exist on this
# robot (tf has `sensor_lidar`, the frame of /scan).
scan: {sensor_frame: sensor_lidar, data_type: LaserScan, topic: scan, marking: true, clearing: true}
