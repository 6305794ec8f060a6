<?xml version="1.0"?>
<package format="2">
  <name>omni_common</name>
  <version>0.1.0</version>
  <description>What every package of the workspace shares: SE(2) helpers, the parameter reader and its validation, node start-up, the shared message conversions, one resampler and one Bresenham kernel.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>dynamic_reconfigure</exec_depend>
</package>
