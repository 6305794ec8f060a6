# move_base, "omni" profile.
base_global_planner: global_planner/GlobalPlanner  # A* (navfn has Dijkstra only)
base_local_planner: dwa_local_planner/DWAPlannerROS  # navigation.launch's local_planner arg wins
shutdown_costmaps: false
controller_frequency: 10.0   # as the report: DWA takes ~10 ms, the lidar is 5 Hz; 10 Hz is
                             # plenty for 0.5 m/s and leaves CPU for the sim and AMCL
planner_frequency: 1.0       # report 5: replanning the whole map 5x a second buys nothing in a
                             # static maze; once a second follows AMCL's corrections
planner_patience: 5.0
controller_patience: 10.0    # report 15: fail faster when DWA finds nothing
conservative_reset_dist: 3.0
recovery_behavior_enabled: true
clearing_rotation_allowed: true   # an omni robot turns on the spot
oscillation_timeout: 15.0    # report 10: a rotation at the goal is not an oscillation
oscillation_distance: 0.2
# The default recovery list (conservative_reset, rotate_recovery, aggressive_reset,
# rotate_recovery). clear_costmap_recovery clears the layers named "obstacles" by default, a
# name no layer here has (as in ROS, where such a reset clears nothing): name ours.
conservative_reset: {layer_names: [obstacle_layer]}
aggressive_reset: {layer_names: [obstacle_layer]}

GlobalPlanner:
  use_dijkstra: false        # A*: the same optimal cost (tests/unit), fewer expansions
  neutral_cost: 50
  cost_factor: 3.0           # global_planner's default (navfn: 0.8): with 0.8 the plan cut
                             # corners and the wheels came within 6 cm of a wall; with 3.0 a
                             # cell near a wall costs up to 14x a free one, so plans keep to the
                             # middle of corridors
  lethal_cost: 253
  allow_unknown: true
  default_tolerance: 0.0     # a goal in a wall is refused with its reason, not moved
  orientation_mode: 0
