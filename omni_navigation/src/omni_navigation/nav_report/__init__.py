"""nav_report: what a recorded navigation run did (path, speed, clearance from the scan,
recoveries and aborts). ``analysis`` is the core (numpy, no ROS), ``bag_ros`` reads a bag
into it, ``figure`` draws it, ``cli`` is `rosrun omni_navigation nav_report BAG`."""
