cmake_minimum_required(VERSION 3.0.2)
project(smach)
find_package(catkin REQUIRED)
# A Python library only: no nodes, no messages.
catkin_python_setup()
catkin_package()
