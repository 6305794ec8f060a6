"""Wheel-encoder and IMU odometry for the omni robot, and a ground-truth mode."""
