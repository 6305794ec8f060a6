<?xml version="1.0"?>
<!--
  Mapping: the simulated robot (sim.launch: omni_sim, robot_state_publisher, omni_ik,
  omni_odometry), slam_gmapping, and a driver, on sim time.
    roslaunch launch/mapping.launch                        maze, the tour drives, headless
    roslaunch launch/mapping.launch driver:=explore rviz:=true   the robot maps by itself
    roslaunch launch/mapping.launch driver:=explore world:=$(pwd)/worlds/kitchen1.world x:=-8 y:=1
    roslaunch launch/mapping.launch driver:=teleop rviz:=true
    roslaunch launch/mapping.launch profile:=report        the report's gmapping_params.yaml
  Save the map:  rosrun map_server map_saver -f maps/maze
  A relative world:= or tour:= is relative to the directory roslaunch was started from ($PWD).
  driver: tour (the tour node follows $(arg tour) on /ground_truth/odom; SLAM never sees it; it
          is written for the maze's spawn 0, 0; an unreadable tour file ends the launch at once),
          explore (frontier exploration: move_base with the omni profile plus
          config/omni/move_base_explore.yaml, and the explore node; it logs "exploration complete"
          when done) or teleop (keyboard).
  x, y, yaw: the spawn pose in the world [m, m, rad]; the map frame starts there.
  explore_boundary: with driver:=explore, the explore node's ~boundary: [[x, y], ...] [m] in the
          map frame (e.g. "[[-1, -1], [5.5, -1], [5.5, 3], [-1, 3]]"); [] = no boundary.
  profile: omni (config/gmapping_omni.yaml) or report.
-->
<launch>
  <arg name="world" default="$(find omni_sim)/../worlds/maze.world"/>
  <arg name="tour" default="$(find omni_sim)/../worlds/maze.tour.yaml"/>
  <arg name="driver" default="tour"/>
  <arg name="x" default="0.0"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="rviz" default="false"/>
  <arg name="odom_mode" default="encoders_imu"/>
  <arg name="profile" default="omni"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="max_speed" default="0.3"/>
  <arg name="seed" default="0"/>
  <arg name="explore_boundary" default="[]"/>
  <arg name="tour_path" value="$(eval arg('tour') if not arg('tour') or str(arg('tour')).startswith('/') else optenv('PWD', '.') + '/' + str(arg('tour')))"/>

  <include file="$(find omni_sim)/../launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="odom_mode" value="$(arg odom_mode)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="teleop" value="$(eval driver == 'teleop')"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <node pkg="omni_slam" type="slam_gmapping" name="slam_gmapping" output="screen">
    <rosparam if="$(eval profile == 'omni')" command="load"
              file="$(find omni_slam)/config/gmapping_omni.yaml"/>
    <rosparam if="$(eval profile == 'report')" command="load"
              file="$(find omni_slam)/config/gmapping_params.yaml"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <node if="$(eval driver == 'tour')" pkg="omni_slam" type="tour" name="tour" output="screen"
        required="true">
    <param name="tour" value="$(arg tour_path)"/>
    <param name="max_speed" value="$(arg max_speed)"/>
    <param name="wait_for_map" value="true"/>
  </node>

  <group if="$(eval driver == 'explore')">
    <include file="$(find omni_navigation)/launch/move_base.launch">
      <arg name="extra" value="$(find omni_navigation)/config/omni/move_base_explore.yaml"/>
    </include>
    <node pkg="omni_navigation" type="explore" name="explore" output="screen">
      <param name="costmap_topic" value="map"/>
      <param name="path_costmap_topic" value="move_base/global_costmap/costmap"/>
      <rosparam param="boundary" subst_value="true">$(arg explore_boundary)</rosparam>
    </node>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find omni_slam)/rviz/mapping.rviz"/>
</launch>
