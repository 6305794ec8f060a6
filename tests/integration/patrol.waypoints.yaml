# Waypoints of tests/integration/patrol.test: worlds/maze.waypoints.yaml in the same order, with
# one unreachable point inserted at index 3: the report's waypoint 3 (7, 3, -30), outside the
# maze's east wall. navigation_sm must skip it after its retries and go on.
# (tests/unit/test_navigation_sm.py checks that this file stays in step with the maze file.)
frame_id: map
waypoints:
  - {name: sw_corridor,   x: -2.8, y: 0.0, yaw_deg: 180}
  - {name: centre,        x: -0.1, y: 2.6, yaw_deg: 90}
  - {name: centre_top,    x: -0.1, y: 7.6, yaw_deg: 0}
  - {name: outside_east,  x: 7.0,  y: 3.0, yaw_deg: -30}
  - {name: north_east,    x: 4.9,  y: 7.7, yaw_deg: -90}
  - {name: u_room,        x: 2.6,  y: 5.7, yaw_deg: 90}
  - {name: east_middle_w, x: 2.0,  y: 3.0, yaw_deg: 0}
  - {name: east_middle_e, x: 5.0,  y: 3.0, yaw_deg: -90}
  - {name: south_east,    x: 5.0,  y: 0.0, yaw_deg: 180}
