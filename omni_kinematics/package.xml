<?xml version="1.0"?>
<package format="2">
  <name>omni_kinematics</name>
  <version>0.1.0</version>
  <description>n-wheel omni kinematics, the cmd_vel to wheel-velocity node and keyboard teleop.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>omni_description</exec_depend>
</package>
