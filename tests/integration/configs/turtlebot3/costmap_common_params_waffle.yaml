# Mimics TurtleBot3's turtlebot3_navigation/param/costmap_common_params_waffle.yaml (noetic):
# the same parameter names and values, in our own file (pre-plugin style, as the burger's).
obstacle_range: 3.0
raytrace_range: 3.5

footprint: [[-0.205, -0.155], [-0.205, 0.155], [0.077, 0.155], [0.077, -0.155]]

inflation_radius: 1.0
cost_scaling_factor: 3.0

map_type: costmap
observation_sources: scan
scan: {sensor_frame: base_scan, data_type: LaserScan, topic: scan, marking: true, clearing: true}
