# Waypoints of tests/integration/navigation_sm_fake.test (fake move_base; no world).
# Index 2 is "unreachable": fake_move_base aborts goals with x > 8 m.
frame_id: map
waypoints:
  - {name: first,       x: 1.0, y: 0.0, yaw_deg: 0}
  - {name: second,      x: 2.0, y: 1.0, yaw_deg: 90}
  - {name: unreachable, x: 9.0, y: 9.0, yaw_deg: 0}
  - {name: home,        x: 0.0, y: 0.0, yaw_deg: 180}
