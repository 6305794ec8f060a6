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

  <!-- move_base with the profile's files, in the namespaces of the report's launch; respawned
       when it dies (navigation_sm sends the lost goal again once it is back) -->
  <node pkg="omni_navigation" type="move_base" name="move_base" output="screen" respawn="true"
        respawn_delay="1">
    <rosparam file="$(find omni_navigation)/config/$(arg profile)/costmap_common_params.yaml"
              command="load" ns="global_costmap"/>
    <rosparam file="$(find omni_navigation)/config/$(arg profile)/costmap_common_params.yaml"
              command="load" ns="local_costmap"/>
    <rosparam file="$(find omni_navigation)/config/$(arg profile)/local_costmap_params.yaml"
              command="load"/>
    <rosparam file="$(find omni_navigation)/config/$(arg profile)/global_costmap_params.yaml"
              command="load"/>
    <rosparam file="$(find omni_navigation)/config/$(arg profile)/move_base_params.yaml"
              command="load"/>
    <rosparam file="$(find omni_navigation)/config/$(arg profile)/dwa_local_planner_params.yaml"
              command="load"/>
    <!-- the report's launch loaded no TrajectoryPlannerROS file: its rotate recovery ran with
         ROS's defaults unless that planner runs -->
    <rosparam if="$(eval local_planner == 'trajectory' or profile != 'report')" command="load"
              file="$(find omni_navigation)/config/$(arg profile)/base_local_planner_params.yaml"/>
    <!-- after the files, so that it wins over a profile's move_base_params.yaml -->
    <param if="$(eval local_planner == 'dwa')" name="base_local_planner"
           value="dwa_local_planner/DWAPlannerROS"/>
    <param if="$(eval local_planner == 'trajectory')" name="base_local_planner"
           value="base_local_planner/TrajectoryPlannerROS"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find omni_description)/rviz/navigation.rviz"/>
</launch>
