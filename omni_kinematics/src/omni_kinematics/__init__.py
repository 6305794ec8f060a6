"""n-wheel omni kinematics, the cmd_vel to wheel-velocity node and keyboard teleop."""
