# Mimics TurtleBot3's turtlebot3_navigation/param/costmap_common_params_burger.yaml (noetic):
# the same parameter names and values, in our own file. Pre-plugin (pre-Hydro) style: no
# `plugins` list, the layers' parameters at the costmap level. Loaded into both costmaps.
obstacle_range: 3.0
raytrace_range: 3.5

footprint: [[-0.105, -0.105], [-0.105, 0.105], [0.041, 0.105], [0.041, -0.105]]

inflation_radius: 1.0
cost_scaling_factor: 3.0

map_type: costmap
observation_sources: scan
scan: {sensor_frame: base_scan, data_type: LaserScan, topic: scan, marking: true, clearing: true}
