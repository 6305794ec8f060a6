# Costmaps, "omni" profile (default): loaded into both move_base/global_costmap and
# move_base/local_costmap (as the report's file was). Plugin-style layer parameters live in the
# global/local files; what is common to both is here.
#
# Footprint: the body is 25 x 25 cm (+-0.125 m) and the four omni wheels sit at the corners at
# 45 deg; a wheel's outer face is 0.170 m from the centre along the diagonal and its rim spans
# +-0.0375 m across it, so the wheels reach (0.147, 0.094) / (0.094, 0.147) and ~0.174-0.19 m
# from the centre. The octagon below encloses body and wheels with ~1.5 cm to spare: inscribed
# radius 0.16 m, circumscribed 0.194 m. (The report's robot_radius 0.09 m cut through the
# wheels, so its plans grazed the walls.)
footprint: [[0.16, 0.11], [0.11, 0.16], [-0.11, 0.16], [-0.16, 0.11],
            [-0.16, -0.11], [-0.11, -0.16], [0.11, -0.16], [0.16, -0.11]]
footprint_padding: 0.0   # the margin is in the polygon already
robot_base_frame: base_footprint
transform_tolerance: 0.5 # AMCL post-dates map->odom by 0.5 s and the lidar runs at 5 Hz
