<?xml version="1.0"?>
<package format="2">
  <name>smach_ros</name>
  <version>2.5.0</version>
  <description>smach's ROS side, written for this workspace from smach_ros' documented API:
    SimpleActionState, ServiceState, MonitorState, ConditionState, ActionServerWrapper,
    IntrospectionServer / IntrospectionClient (smach_msgs topics a smach_viewer reads), and
    smach_graph, which draws a live machine with graphviz.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>smach</exec_depend>
  <exec_depend>smach_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>graphviz</exec_depend>
</package>
