<?xml version="1.0"?>
<package format="2">
  <name>omni_tests</name>
  <version>0.1.0</version>
  <description>Integration tests (rostest) of the omni robot workspace.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rostest</exec_depend>
  <exec_depend>omni_sim</exec_depend>
  <exec_depend>omni_description</exec_depend>
  <exec_depend>omni_kinematics</exec_depend>
  <exec_depend>omni_odometry</exec_depend>
  <exec_depend>omni_slam</exec_depend>
  <exec_depend>omni_navigation</exec_depend>
  <exec_depend>omni_eval</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>dynamic_reconfigure</exec_depend>
  <exec_depend>map_server</exec_depend>
  <exec_depend>gmapping</exec_depend>
  <exec_depend>amcl</exec_depend>
  <exec_depend>move_base</exec_depend>
  <exec_depend>smach</exec_depend>
  <exec_depend>smach_ros</exec_depend>
  <exec_depend>smach_msgs</exec_depend>
</package>
