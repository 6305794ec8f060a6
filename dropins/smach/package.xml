<?xml version="1.0"?>
<package format="2">
  <name>smach</name>
  <version>2.5.0</version>
  <description>SMACH, a task-level state machine library, written for this workspace from smach's
    documented API: states, userdata, StateMachine, Sequence, Concurrence, Iterator. Pure Python,
    no ROS inside (smach_ros injects logging and the shutdown check).</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
