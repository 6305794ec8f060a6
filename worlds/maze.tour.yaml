# A mapping tour of maze.world (world frame; the robot spawns at 0, 0, yaw 0), for the tour node:
#   rosrun omni_slam tour _tour:=$(rospack find omni_slam)/../worlds/maze.tour.yaml
# It passes through every corridor and room: the south-west corridor, the west room (through the
# 0.90 m gap at (-1.15, 2.9)), the north-west rooms (through the 0.83 m gap at (-1.15, 3.9) and the
# 0.87 m gap at (-1.65, 6.3)), the central column, the top corridor, the north-east column, the
# U-shaped room, the two east rooms and back through the 0.88 m gap at (1.0, 4.0) to the start.
# The heading is held (yaw 0): the 360-degree lidar sees all around; segments keep >= 0.3 m from
# every wall (tests/unit/test_omni_slam_tour.py checks it against the walls of maze.world).
frame_id: world
waypoints:
  - {x: -0.1, y: 0.0}
  - {x: -3.3, y: 0.0}
  - {x: -0.1, y: 0.0}
  - {x: -0.1, y: 2.9}
  - {x: -1.6, y: 2.9}
  - {x: -3.3, y: 2.9}
  - {x: -3.3, y: 1.4}
  - {x: -1.8, y: 1.4}
  - {x: -1.8, y: 2.9}
  - {x: -0.1, y: 2.9}
  - {x: -0.1, y: 3.9}
  - {x: -3.3, y: 3.9}
  - {x: -3.3, y: 5.6}
  - {x: -1.65, y: 5.6}
  - {x: -1.65, y: 7.7}
  - {x: -3.3, y: 7.7}
  - {x: -1.65, y: 7.7}
  - {x: -1.65, y: 3.9}
  - {x: -0.1, y: 3.9}
  - {x: -0.1, y: 7.7}
  - {x: 5.0, y: 7.7}
  - {x: 5.0, y: 4.0}
  - {x: 3.25, y: 4.0}
  - {x: 3.25, y: 5.8}
  - {x: 1.7, y: 5.8}
  - {x: 3.25, y: 5.8}
  - {x: 3.25, y: 4.0}
  - {x: 1.8, y: 3.0}
  - {x: 5.0, y: 3.0}
  - {x: 5.0, y: 0.0}
  - {x: 1.8, y: 0.0}
  - {x: 5.0, y: 0.0}
  - {x: 5.0, y: 3.0}
  - {x: 1.8, y: 4.0}
  - {x: 0.0, y: 4.0}
  - {x: 0.0, y: 0.0, yaw_deg: 0}
