<?xml version="1.0"?>
<!-- amcl as a launch file for the real stack names it (the report's amcl.launch layout). -->
<launch>
  <arg name="amcl_params" default="$(find omni_navigation)/config/omni/amcl_params.yaml"/>
  <arg name="initial_pose_x" default="0.0"/>
  <arg name="initial_pose_y" default="0.0"/>
  <arg name="initial_pose_a" default="0.0"/>
  <arg name="scan_topic" default="scan"/>
  <node pkg="amcl" type="amcl" name="amcl" output="screen">
    <rosparam command="load" file="$(arg amcl_params)"/>
    <param name="initial_pose_x" value="$(arg initial_pose_x)"/>
    <param name="initial_pose_y" value="$(arg initial_pose_y)"/>
    <param name="initial_pose_a" value="$(arg initial_pose_a)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
