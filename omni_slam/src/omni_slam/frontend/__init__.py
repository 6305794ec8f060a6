"""The scan-matched odometry front end: point-to-line ICP, the correlative search, and the
local map of key scans that corrects the wheel odometry before the filter sees it. No ROS."""
