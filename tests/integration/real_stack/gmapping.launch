<?xml version="1.0"?>
<!-- SLAM as a launch file for the real stack names it (the report's omni_robot_slam_gmapping
     layout): ROS's package gmapping, its node slam_gmapping, the parameter file loaded into the
     node's namespace. Save the map with `rosrun map_server map_saver -f map`. -->
<launch>
  <arg name="gmapping_params" default="$(find omni_slam)/config/gmapping_omni.yaml"/>
  <arg name="scan_topic" default="scan"/>
  <node pkg="gmapping" type="slam_gmapping" name="slam_gmapping" output="screen">
    <rosparam command="load" file="$(arg gmapping_params)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
