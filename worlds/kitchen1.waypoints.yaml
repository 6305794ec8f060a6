# Patrol waypoints for kitchen1.world (map frame = world frame, the robot spawns at 0, 0, yaw 0).
# Eight points in patrol order around the room: the inner block (the report's reachable points
# (0, -2.5) and (5, 0), then its west part), out through the 2.0 m gap between Wall_32 and Wall_24
# into the south corridor, the V notch (the report's (5.5, -2.5)), up the east corridor (0.98 m
# at its narrowest) into the north corridor, the north-west and south-west corners; from the last
# point back to the first the robot re-enters the inner block through the same gap.
# Every point keeps >= 0.56 m from every wall and is reachable from the spawn for a 0.4 m-wide
# robot. Checked by tests/unit/test_navigation_sm.py (exact point-to-wall-box distances from the
# SDF and a 0.05 m flood fill from the spawn).
frame_id: map
waypoints:
  - {name: inner_south,   x: 0.0,  y: -2.5, yaw_deg: 90}
  - {name: inner_east,    x: 5.0,  y: 0.0,  yaw_deg: 180}
  - {name: inner_west,    x: -5.0, y: 0.0,  yaw_deg: -90}
  - {name: south_gap,     x: -2.2, y: -5.6, yaw_deg: 0}
  - {name: v_notch,       x: 5.5,  y: -2.5, yaw_deg: -90}
  - {name: north_east,    x: 3.0,  y: 2.4,  yaw_deg: 180}
  - {name: north_west,    x: -8.7, y: 2.4,  yaw_deg: -90}
  - {name: south_west,    x: -8.7, y: -5.6, yaw_deg: 0}
