# The one geometry of omni_car shared by the URDF (xacro), the simulator's contact model and the
# kinematics (R, r). Values from the original URDF (reference/original_repo.md) unless noted.
wheel_radius: 0.0375        # r [m], omni wheel outer radius (roller envelope)
wheel_width: 0.028          # [m]
wheel_joint_x: 0.11977      # |x| of the *_rim_joint origins from base_link [m]
wheel_joint_y: 0.12038      # |y| of the *_rim_joint origins from base_link [m]
wheel_joint_z: -0.0255      # z of the *_rim_joint origins from base_link [m]
# The wheel's mid-plane (where the rollers touch the ground) lies this far inboard of the joint
# origin, along the axle (towards the robot centre). Contact radius R = hypot(x, y) - inset.
wheel_inset: 0.0138         # [m]  -> R = 0.1698 - 0.0138 = 0.1560 m
body_half_size: 0.125      # the body is 25 x 25 cm, centred on base_link [m]
base_link_height: 0.063     # base_footprint -> base_link z [m] (wheel radius + 0.0255: footprint on the floor)
# Wheel angles gamma_i [deg] of the report's chapter 2 (position angle of each wheel about the
# centre, counter-clockwise from x_b); index i = 1..4 in this order.
wheels:
  - {name: front_left,  angle_deg: 45.0}
  - {name: rear_left,   angle_deg: 135.0}
  - {name: rear_right,  angle_deg: 225.0}
  - {name: front_right, angle_deg: 315.0}
# The footprint the costmaps plan with (base_footprint frame, [m]): an octagon around the body
# and the wheels. A wheel's outer face is 0.170 m from the centre along its diagonal and its rim
# spans +-0.0375 m across it, so the wheels reach (0.147, 0.094) / (0.094, 0.147), about
# 0.174-0.19 m from the centre; the octagon encloses body and wheels with ~1.5 cm to spare
# (inscribed radius 0.16 m, circumscribed 0.194 m). omni_navigation's omni profile uses it.
footprint: [[0.16, 0.11], [0.11, 0.16], [-0.11, 0.16], [-0.16, 0.11],
            [-0.16, -0.11], [-0.11, -0.16], [0.11, -0.16], [0.16, -0.11]]
