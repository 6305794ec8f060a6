"""Files: map files (map_server's YAML + image), CARMEN logs, bag logs (``bagfile_ros``, the
one ROS adapter here) and what a log's laser says about itself."""
