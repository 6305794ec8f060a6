# The report's own eight waypoints, verbatim (navigation_sm.py, chapter 5.3.5: wp = [[2, 3, 0],
# [5, 0, 90], [7, 3, -30], [5, 3, 150], [5, 3, 45], [7.5, -3, 90], [5.5, -2.5, -90], [0, -2.5, 90]]),
# x, y [m], yaw [deg], map frame. Kept for comparison; they fit neither world
# (shared/reference/worlds/README.md, checked again by tests/unit/test_navigation_sm.py):
# - maze.world: 3 (7, 3), 6 (7.5, -3), 7 (5.5, -2.5) and 8 (0, -2.5) lie OUTSIDE the outer walls
#   and cannot be reached; only 1, 2, 4 and 5 can (4 and 5 are the same point, 5, 3).
# - kitchen1.world: all lie inside the walls, but 1, 3, 4, 5 (y = 3) are 0.086 m from the north
#   wall and 6 (7.5, -3) is 0.124 m from Wall_28: the robot centre cannot get there. Only 2, 7
#   and 8 are reachable.
# (Numbers 1..8 are the report's order; the list index in this file is 0..7.)
# With navigation_sm's retries, each unreachable point is tried 1 + ~max_retries times and then
# skipped with move_base's reason in the log (the report's loop retried it for ever).
frame_id: map
waypoints:
  - {x: 2,   y: 3,    yaw_deg: 0}
  - {x: 5,   y: 0,    yaw_deg: 90}
  - {x: 7,   y: 3,    yaw_deg: -30}
  - {x: 5,   y: 3,    yaw_deg: 150}
  - {x: 5,   y: 3,    yaw_deg: 45}
  - {x: 7.5, y: -3,   yaw_deg: 90}
  - {x: 5.5, y: -2.5, yaw_deg: -90}
  - {x: 0,   y: -2.5, yaw_deg: 90}
