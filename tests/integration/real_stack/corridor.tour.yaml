# A short mapping tour of the south-east corridor of maze.world (x 1.04..5.84 m, y -0.86..1.63 m;
# world frame) for tests/integration/real_stack.test: the robot spawns at (1.8, 0.4), drives to
# the east end and comes back, the 360-degree lidar seeing the corridor's four walls. Segments
# keep >= 0.5 m from every wall.
frame_id: world
waypoints:
  - {x: 5.2, y: 0.4}
  - {x: 5.2, y: 0.9}
  - {x: 1.8, y: 0.4}
