cmake_minimum_required(VERSION 3.0.2)
project(omni_tests)
find_package(catkin REQUIRED COMPONENTS rostest)
catkin_package()
