# faults.test: the one waypoint navigation_sm drives to while move_base is killed (from the end
# of the south-west corridor back east towards the spawn).
frame_id: map
waypoints:
  - {name: corridor_east, x: -0.6, y: 0.0, yaw_deg: 0}
