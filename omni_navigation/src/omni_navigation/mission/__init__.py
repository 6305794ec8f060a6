"""The waypoint mission's pieces, free of ROS and of smach's machine: goal statuses, the
/state_control commands and the patrol's bookkeeping (``navigation_sm`` builds the machine on
them; the waypoint files are ``omni_common.waypoints``)."""
