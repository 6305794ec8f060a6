<?xml version="1.0"?>
<package format="2">
  <name>omni_slam</name>
  <version>0.1.0</version>
  <description>Rao-Blackwellised particle-filter SLAM (a GMapping port), map_saver, map_server and offline replay.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>omni_kinematics</exec_depend>
  <exec_depend>dynamic_reconfigure</exec_depend>
  <exec_depend>omni_eval</exec_depend>  <!-- nodes/slam_eval, slam_eval's earlier name -->
</package>
