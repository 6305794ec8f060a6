"""What every package of the workspace shares (no rospy at import, except the ROS adapters
``omni_common.node`` and ``omni_common.conversions``)."""
