<?xml version="1.0"?>
<package format="2">
  <name>omni_navigation</name>
  <version>0.1.0</version>
  <description>AMCL, costmap_2d layers, global planner, DWA, move_base, GoalAction and the waypoint state machine.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>map_msgs</exec_depend>
  <exec_depend>omni_kinematics</exec_depend>
  <exec_depend>omni_slam</exec_depend>
  <exec_depend>omni_sim</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>dynamic_reconfigure</exec_depend>
  <exec_depend>smach</exec_depend>
  <exec_depend>smach_ros</exec_depend>
  <exec_depend>smach_msgs</exec_depend>
</package>
