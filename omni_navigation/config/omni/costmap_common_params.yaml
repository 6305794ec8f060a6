# Costmaps, "omni" profile (default): loaded into both move_base/global_costmap and
# move_base/local_costmap (as the report's file was). Plugin-style layer parameters live in the
# global/local files; what is common to both is here.
#
# Footprint: the robot's, from omni_description/config/geometry.yaml (where it is explained; a
# unit test keeps the two equal): an octagon around the body and the wheels, inscribed radius
# 0.16 m, circumscribed 0.194 m. (The report's robot_radius 0.09 m cut through the wheels, so
# its plans grazed the walls.)
footprint: [[0.16, 0.11], [0.11, 0.16], [-0.11, 0.16], [-0.16, 0.11],
            [-0.16, -0.11], [-0.11, -0.16], [0.11, -0.16], [0.16, -0.11]]
footprint_padding: 0.0   # the margin is in the polygon already
robot_base_frame: base_footprint
transform_tolerance: 0.5 # AMCL post-dates map->odom by 0.5 s and the lidar runs at 5 Hz
