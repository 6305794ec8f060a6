# DWAPlannerROS, "omni" profile: the holonomic base samples vx, vy and vtheta.
DWAPlannerROS:
  # Velocities: omni_ik limits the wheels to 20 rad/s = 0.75 m/s of rim speed. A wheel at
  # 45 deg needs |-sin(g) vx + cos(g) vy| + R |wz| <= |v| + 0.156 |wz| = 0.5 + 0.23 = 0.73 m/s
  # at 0.5 m/s in the worst direction while turning at 1.5 rad/s: just inside the limit.
  max_vel_x: 0.5
  min_vel_x: -0.5            # as the report: backwards is as good as forwards
  max_vel_y: 0.5             # report 0: the omni base strafes
  min_vel_y: -0.5
  max_vel_trans: 0.5         # any direction, the same limit
  min_vel_trans: 0.05        # report 0.13: slow creeping is fine on an omni base
  max_vel_theta: 1.5
  min_vel_theta: 0.3
  acc_lim_x: 2.0             # the sim's wheel motors reach the command within ~0.1 s
  acc_lim_y: 2.0
  acc_lim_theta: 3.0
  # Goal tolerance: the report's 0.05 m with a 5 Hz AMCL is hard to hold; 0.08 m, then a turn
  # in place to the goal yaw. Not latched (ROS's default): latching is for a base that cannot
  # correct its position while it turns; on this one, a latch taken on an AMCL pose that was
  # 0.08 m off ended a goal 0.16 m from it (navigation.test in a fresh-clone run) when AMCL
  # corrected itself during the turn. Unlatched, the base goes back within the tolerance.
  xy_goal_tolerance: 0.08
  yaw_goal_tolerance: 0.1
  latch_xy_goal_tolerance: false
  # Forward simulation: 1.2 s at 0.5 m/s looks 0.6 m ahead; 9 x 9 x 11 samples (~1,000 after
  # the speed limits) take ~10 ms (bench/dwa.py).
  sim_time: 1.2
  sim_granularity: 0.025
  angular_sim_granularity: 0.1
  vx_samples: 9
  vy_samples: 9
  vth_samples: 11
  controller_frequency: 10.0
  # Scoring: heading does not matter while travelling on an omni base, so no forward point
  # (which would force the robot to turn its nose along the path like a car); a small
  # twirling cost stops needless spinning; the final yaw is taken at the goal.
  path_distance_bias: 32.0
  goal_distance_bias: 24.0
  occdist_scale: 0.08        # report 0.02: with 0.02 the goal term pulled the robot round
                             # wall ends to within 6 cm; 0.08 keeps >= 0.15 m (navigation.test)
  forward_point_distance: 0.0
  twirling_scale: 0.5
  stop_time_buffer: 0.2
  scaling_speed: 0.25
  max_scaling_factor: 0.2
  # Moving bodies (people, other robots): the MovingObstacle critic (ours) tracks the small
  # clusters of the scans and keeps trajectories clear of where the moving ones will be, the
  # robot standing after sim_time up to moving_obstacle_horizon (docs/navigation.md, "Moving
  # obstacles"). While nothing moves it changes no command.
  critics: [Oscillation, ObstacleFootprint, MovingObstacle, PathDist, GoalDist, PathAlign,
            GoalAlign, Twirling]
  moving_obstacle_scale: 30.0
  moving_obstacle_clearance: 0.8
  moving_obstacle_horizon: 2.5
  oscillation_reset_dist: 0.05
  oscillation_reset_angle: 0.2
  publish_traj_pc: false      # the clouds cost CPU; enable for rviz debugging
  publish_cost_grid_pc: false
