"""Loop closure on the best particle's trajectory: the closer (search, checks, confirmation)
and the pose graph it optimises. No ROS."""
