# DWAPlannerROS at ROS's stock values (dwa_local_planner's DWAPlanner.cfg and base_local_planner's
# LocalPlannerLimits), loaded over the omni profile's file by dwa_ros_defaults.test: every key
# that file sets, back at the value DWAPlannerROS runs with when the key is unset.
DWAPlannerROS:
  max_vel_trans: 0.55
  min_vel_trans: 0.1
  max_vel_x: 0.55
  min_vel_x: 0.0
  max_vel_y: 0.1
  min_vel_y: -0.1
  max_vel_theta: 1.0
  min_vel_theta: 0.4
  acc_lim_x: 2.5
  acc_lim_y: 2.5
  acc_lim_theta: 3.2
  xy_goal_tolerance: 0.1
  yaw_goal_tolerance: 0.1
  latch_xy_goal_tolerance: false
  sim_time: 1.7
  sim_granularity: 0.025
  angular_sim_granularity: 0.1
  vx_samples: 3
  vy_samples: 10
  vth_samples: 20
  controller_frequency: 10.0  # move_base's (the omni profile's), which DWA finds without it
  path_distance_bias: 32.0
  goal_distance_bias: 24.0
  occdist_scale: 0.01
  forward_point_distance: 0.325
  twirling_scale: 0.0
  stop_time_buffer: 0.2
  scaling_speed: 0.25
  max_scaling_factor: 0.2
  oscillation_reset_dist: 0.05
  oscillation_reset_angle: 0.2
  publish_traj_pc: false
  publish_cost_grid_pc: false
  # ours: the omni profile adds the MovingObstacle critic; ROS's DWA has none
  critics: [Oscillation, ObstacleFootprint, PathDist, GoalDist, PathAlign, GoalAlign, Twirling]
  moving_obstacle_scale: 30.0
  moving_obstacle_clearance: 0.8
  moving_obstacle_horizon: 2.5
