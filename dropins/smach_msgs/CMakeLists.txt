cmake_minimum_required(VERSION 3.0.2)
project(smach_msgs)
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)
add_message_files(FILES
  SmachContainerInitialStatusCmd.msg
  SmachContainerStatus.msg
  SmachContainerStructure.msg)
generate_messages(DEPENDENCIES std_msgs)
catkin_package(CATKIN_DEPENDS message_runtime std_msgs)
