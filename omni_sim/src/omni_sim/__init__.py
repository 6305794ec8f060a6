"""pybullet simulator standing in for Gazebo: SDF world, robot, wheel motors, lidar, IMU,
camera, clock.
"""
