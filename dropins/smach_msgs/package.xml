<?xml version="1.0"?>
<package format="2">
  <name>smach_msgs</name>
  <version>2.5.0</version>
  <description>The messages of SMACH's introspection (smach_msgs' definitions, field for field):
    SmachContainerStatus, SmachContainerStructure, SmachContainerInitialStatusCmd. The
    workspace's set-up generates their Python classes with genpy.</description>
  <maintainer email="dev@omni.invalid">omni workspace developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
