<?xml version="1.0"?>
<package format="2">
  <name>omni_odometry</name>
  <version>0.1.0</version>
  <description>Wheel-encoder and IMU odometry for the omni robot, and a ground-truth mode.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>omni_kinematics</exec_depend>
  <exec_depend>omni_description</exec_depend>
</package>
