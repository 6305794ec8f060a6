# Patrol waypoints for maze.world (map frame = world frame, the robot spawns at 0, 0, yaw 0).
# Used by: rosrun omni_navigation navigation_sm _waypoints:=$(rospack find omni_navigation)/../worlds/maze.waypoints.yaml
# Eight points spread over the maze, in patrol order: the south-west corridor, up the central
# column, across the top corridor, the north-east corner, the U-shaped room, the two east rooms
# (the report's own reachable points (2, 3) and (5, 3), (5, 0)).
# Every point keeps >= 0.68 m from every wall and is reachable from the spawn for a 0.4 m-wide
# robot; the routes between consecutive points avoid the maze's four narrow passages
# (0.83..0.90 m wide, see shared/reference/worlds/README.md), except that the planner may choose
# the 0.88 m gap at (1.0, 4.0) between the central column and the east side.
# Checked by tests/unit/test_navigation_sm.py (exact point-to-wall-box distances from the SDF
# and a 0.05 m flood fill from the spawn).
frame_id: map
waypoints:
  - {name: sw_corridor,   x: -2.8, y: 0.0, yaw_deg: 180}
  - {name: centre,        x: -0.1, y: 2.6, yaw_deg: 90}
  - {name: centre_top,    x: -0.1, y: 7.6, yaw_deg: 0}
  - {name: north_east,    x: 4.9,  y: 7.7, yaw_deg: -90}
  - {name: u_room,        x: 2.6,  y: 5.7, yaw_deg: 90}
  - {name: east_middle_w, x: 2.0,  y: 3.0, yaw_deg: 0}
  - {name: east_middle_e, x: 5.0,  y: 3.0, yaw_deg: -90}
  - {name: south_east,    x: 5.0,  y: 0.0, yaw_deg: 180}
