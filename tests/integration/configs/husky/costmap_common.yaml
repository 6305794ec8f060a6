# Mimics Husky's husky_navigation/config/costmap_common.yaml (noetic): the same names and
# values, in our own file. Plugin style with the ranges at the costmap level (found by the
# observation source's upward search). Loaded into both costmaps.
footprint: [[-0.5, -0.33], [-0.5, 0.33], [0.5, 0.33], [0.5, -0.33]]
footprint_padding: 0.01

robot_base_frame: base_link
update_frequency: 4.0
publish_frequency: 3.0
transform_tolerance: 0.5

resolution: 0.05

obstacle_range: 5.5
raytrace_range: 6.0

static:
  map_topic: /map
  subscribe_to_updates: true

obstacles_laser:
  observation_sources: laser
  laser: {data_type: LaserScan, clearing: true, marking: true, topic: front/scan, inf_is_valid: true}

inflation:
  inflation_radius: 1.0
