<?xml version="1.0"?>
<package format="2">
  <name>map_server</name>
  <version>0.1.0</version>
  <description>map_server under ROS's name: map_server and map_saver, the workspace's omni_slam nodes (file-compatible with ROS's map_server). No algorithm code here: thin launchers.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>omni_slam</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
</package>
