<?xml version="1.0"?>
<!--
  Navigation in a known map: the simulated robot (sim.launch: omni_sim, robot_state_publisher,
  omni_ik, omni_odometry), map_server, amcl and move_base, on sim time.
    roslaunch launch/navigation.launch                         omni profile, maps/maze.yaml
    roslaunch launch/navigation.launch profile:=report rviz:=true
    roslaunch launch/navigation.launch map:=maps/mymap.yaml initial_pose_x:=2 initial_pose_y:=3
    roslaunch launch/navigation.launch local_planner:=trajectory   TrajectoryPlannerROS
  A relative map:= or world:= is relative to the directory roslaunch was started from ($PWD),
  not to ROS_HOME where roslaunch runs the nodes. A map that cannot be loaded ends the whole
  launch at once (map_server is required), with map_server's reason on the screen.
  Goals: rviz "2D Nav Goal" (/move_base_simple/goal) or the move_base action.
  profile: omni (default: holonomic DWA, the real footprint, omni AMCL model) or report (the
  report's parameter files, values verbatim; only the laser frame corrected).
  local_planner: dwa (DWAPlannerROS, as the report's launch) or trajectory
  (base_local_planner/TrajectoryPlannerROS with the profile's base_local_planner_params.yaml).
  The robot spawns at the initial pose unless x/y/yaw are given.
-->
<launch>
  <arg name="world" default="$(find omni_sim)/../worlds/maze.world"/>
  <arg name="map" default="$(find omni_slam)/../maps/maze.yaml"/>
  <arg name="profile" default="omni"/>
  <arg name="initial_pose_x" default="0.0"/>
  <arg name="initial_pose_y" default="0.0"/>
  <arg name="initial_pose_a" default="0.0"/>
  <arg name="x" default="$(arg initial_pose_x)"/>
  <arg name="y" default="$(arg initial_pose_y)"/>
  <arg name="yaw" default="$(arg initial_pose_a)"/>
  <arg name="rviz" default="false"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="odom_mode" default="encoders_imu"/>
  <!-- map_server:=false when something else publishes /map (tests) -->
  <arg name="map_server" default="true"/>
  <arg name="seed" default="0"/>
  <arg name="map_path" value="$(eval arg('map') if not arg('map') or str(arg('map')).startswith('/') else optenv('PWD', '.') + '/' + str(arg('map')))"/>
  <arg name="local_planner" default="dwa"/>

  <include file="$(find omni_sim)/../launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="odom_mode" value="$(arg odom_mode)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <node if="$(arg map_server)" pkg="omni_slam" type="map_server" name="map_server"
        args="$(arg map_path)" required="true" output="screen"/>

  <include file="$(find omni_navigation)/launch/amcl.launch">
    <arg name="profile" value="$(arg profile)"/>
    <arg name="initial_pose_x" value="$(arg initial_pose_x)"/>
    <arg name="initial_pose_y" value="$(arg initial_pose_y)"/>
    <arg name="initial_pose_a" value="$(arg initial_pose_a)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <!-- move_base with the profile's files (omni_navigation/launch/move_base.launch); respawned
       when it dies (navigation_sm sends the lost goal again once it is back) -->
  <include file="$(find omni_navigation)/launch/move_base.launch">
    <arg name="profile" value="$(arg profile)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find omni_description)/rviz/navigation.rviz"/>
</launch>
