"""URDF of the four-wheel X omni robot omni_car, rviz configs, display launch."""
