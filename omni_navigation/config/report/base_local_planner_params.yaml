# The report's base_local_planner_params.yaml (section 5.3.3 A; reference/original_repo.md),
# values verbatim: TrajectoryPlannerROS configured as a differential drive (holonomic_robot
# false), slow (0.18 m/s). The report's move_base ran DWAPlannerROS; this file is loaded too,
# and navigation.launch local_planner:=trajectory makes move_base use it.
TrajectoryPlannerROS:

# Robot Configuration Parameters
  max_vel_x: 0.18
  min_vel_x: 0.08

  max_vel_theta: 1.0
  min_vel_theta: -1.0
  min_in_place_vel_theta: 1.0

  acc_lim_x: 1.0
  acc_lim_y: 0.0
  acc_lim_theta: 0.6

# Goal Tolerance Parameters
  xy_goal_tolerance: 0.10
  yaw_goal_tolerance: 0.05

# Differential-drive robot configuration
  holonomic_robot: false

# Forward Simulation Parameters
  sim_time: 0.8
  vx_samples: 18
  vtheta_samples: 20
  sim_granularity: 0.05
