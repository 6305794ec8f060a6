"""AMCL, costmap_2d layers, global planner, DWA, move_base, GoalAction and the waypoint state
machine.
"""
