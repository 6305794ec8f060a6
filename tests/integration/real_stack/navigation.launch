<?xml version="1.0"?>
<!-- Navigation on a saved map as a launch file for the real stack names it: map_server serves
     the map file, amcl localises on it, move_base plans and drives. The robot, its drivers and
     its odometry are already running (here: launch/sim.launch, the Gazebo stand-in).
       roslaunch navigation.launch map_file:=/tmp/map.yaml initial_pose_x:=... -->
<launch>
  <arg name="map_file"/>
  <arg name="profile" default="omni"/>
  <arg name="initial_pose_x" default="0.0"/>
  <arg name="initial_pose_y" default="0.0"/>
  <arg name="initial_pose_a" default="0.0"/>
  <node pkg="map_server" type="map_server" name="map_server" args="$(arg map_file)"/>
  <include file="$(dirname)/amcl.launch">
    <arg name="amcl_params"
         value="$(find omni_navigation)/config/$(arg profile)/amcl_params.yaml"/>
    <arg name="initial_pose_x" value="$(arg initial_pose_x)"/>
    <arg name="initial_pose_y" value="$(arg initial_pose_y)"/>
    <arg name="initial_pose_a" value="$(arg initial_pose_a)"/>
  </include>
  <include file="$(dirname)/move_base.launch">
    <arg name="config" value="$(find omni_navigation)/config/$(arg profile)"/>
  </include>
</launch>
