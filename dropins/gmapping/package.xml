<?xml version="1.0"?>
<package format="2">
  <name>gmapping</name>
  <version>0.1.0</version>
  <description>gmapping under ROS's name: slam_gmapping, the workspace's GMapping port (omni_slam). No algorithm code here: thin launchers.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>omni_slam</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
</package>
