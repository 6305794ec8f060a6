# TrajectoryPlannerROS, "omni" profile (navigation.launch local_planner:=trajectory; rotate
# recovery reads its turning limits here too, whichever local planner runs, as in ROS).
# The report's file set a differential drive at 0.18 m/s; this one is the omni base's.
TrajectoryPlannerROS:
  # Velocities: as the DWA profile (omni_ik's wheel limit allows 0.5 m/s while turning at
  # 1.5 rad/s). TrajectoryPlannerROS drives forward only (vx >= min_vel_x) and turns; the
  # holonomic strafes are its fallbacks.
  max_vel_x: 0.5
  min_vel_x: 0.05
  max_vel_theta: 1.5
  min_vel_theta: -1.5
  min_in_place_vel_theta: 0.4   # ROS default: the sim's motors turn the base at 0.4 rad/s
  escape_vel: -0.1
  acc_lim_x: 2.0             # the sim's wheel motors reach the command within ~0.1 s
  acc_lim_y: 2.0
  acc_lim_theta: 3.0
  holonomic_robot: true      # report false: the omni base strafes
  y_vels: [-0.3, -0.1, 0.1, 0.3]
  # Goal tolerance: as the DWA profile (0.08 m, not latched, then a turn in place to 0.1 rad)
  xy_goal_tolerance: 0.08
  yaw_goal_tolerance: 0.1
  latch_xy_goal_tolerance: false
  # Forward simulation: 1.2 s at 0.5 m/s looks 0.6 m ahead (as DWA); trajectory rollout
  # (dwa: false, ROS's default) samples what the accelerations reach in sim_time
  sim_time: 1.2
  sim_granularity: 0.025
  angular_sim_granularity: 0.1
  vx_samples: 8
  vtheta_samples: 20
  dwa: false
  # Scoring per cell (meter_scoring false), weighted as the DWA profile's 32 and 24 per metre
  # at 0.05 m cells, so both planners price a trajectory alike (the critics are shared); the
  # biases' range is [0, 5], so per-metre weights that high cannot be written here
  meter_scoring: false
  path_distance_bias: 1.6
  goal_distance_bias: 1.2
  occdist_scale: 0.08
  heading_lookahead: 0.325
  oscillation_reset_dist: 0.05
  publish_cost_grid_pc: false
