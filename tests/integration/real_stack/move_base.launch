<?xml version="1.0"?>
<!-- move_base as a launch file for the real stack names it (the report's move_base.launch
     layout): the common costmap file loaded into both costmaps' namespaces, then each
     costmap's own file, move_base's and the local planner's. -->
<launch>
  <arg name="config" default="$(find omni_navigation)/config/omni"/>
  <node pkg="move_base" type="move_base" name="move_base" respawn="false" output="screen">
    <param name="base_local_planner" value="dwa_local_planner/DWAPlannerROS"/>
    <rosparam file="$(arg config)/costmap_common_params.yaml" command="load" ns="global_costmap"/>
    <rosparam file="$(arg config)/costmap_common_params.yaml" command="load" ns="local_costmap"/>
    <rosparam file="$(arg config)/local_costmap_params.yaml" command="load"/>
    <rosparam file="$(arg config)/global_costmap_params.yaml" command="load"/>
    <rosparam file="$(arg config)/move_base_params.yaml" command="load"/>
    <rosparam file="$(arg config)/dwa_local_planner_params.yaml" command="load"/>
  </node>
</launch>
