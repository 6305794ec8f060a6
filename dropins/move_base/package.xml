<?xml version="1.0"?>
<package format="2">
  <name>move_base</name>
  <version>0.1.0</version>
  <description>move_base under ROS's name: the workspace's move_base node (omni_navigation), with its costmaps and planners. No algorithm code here: thin launchers.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>omni_navigation</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>actionlib</exec_depend>
</package>
