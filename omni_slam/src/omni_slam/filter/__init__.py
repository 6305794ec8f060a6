"""The Rao-Blackwellised particle filter (GMapping's ``gridfastslam``, ``scanmatcher`` and
``motionmodel``): particles, their maps, the motion model and the scan matcher. No ROS."""
