<?xml version="1.0"?>
<package format="2">
  <name>omni_description</name>
  <version>0.1.0</version>
  <description>URDF of the four-wheel X omni robot omni_car, rviz configs, display launch.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>joint_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>xacro</exec_depend>
</package>
