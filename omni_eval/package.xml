<?xml version="1.0"?>
<package format="2">
  <name>omni_eval</name>
  <version>0.1.0</version>
  <description>Evaluation only, used by the tests, the benches and the demo, never by a runtime node: ground-truth tracking, world truth maps, map and trajectory metrics, noisy odometry and relations for the SLAM suite, the process harness, and slam_eval.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rosnode</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>omni_description</exec_depend>
  <exec_depend>omni_sim</exec_depend>
  <exec_depend>omni_navigation</exec_depend>
</package>
