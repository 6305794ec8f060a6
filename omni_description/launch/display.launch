<?xml version="1.0"?>
<!-- The omni_car model alone: robot_state_publisher, joint_state_publisher (all joints at
     zero, or sliders with gui:=true if joint_state_publisher_gui is installed), rviz. -->
<launch>
  <arg name="rviz" default="true"/>
  <param name="robot_description"
         command="xacro $(find omni_description)/urdf/omni_car.urdf.xacro"/>
  <node pkg="joint_state_publisher" type="joint_state_publisher" name="joint_state_publisher"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find omni_description)/rviz/display.rviz"/>
</launch>
