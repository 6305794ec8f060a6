<?xml version="1.0"?>
<!--
  One robot of a fleet, in its namespace: robot_state_publisher, omni_ik, omni_odometry, amcl,
  move_base and navigation_sm, every node under ns/ with frames prefixed
  ns/ (ns/odom, ns/base_footprint, ns/sensor_lidar, ...) and map shared. It expects a simulator
  that runs this robot under the same name (omni_sim ~robots, as fleet.launch starts it) and one
  map_server on /map. fleet.launch includes it once per robot; to compose a fleet of your own:
    <include file="$(find omni_sim)/../launch/robot.launch">
      <arg name="ns" value="robot3"/> <arg name="x" value="2.0"/> <arg name="y" value="3.0"/>
    </include>
  x, y, yaw: the spawn [m, m, rad], amcl's initial pose. Profile omni only (the report profile's
  costmaps name their scan source elsewhere).
-->
<launch>
  <arg name="ns" default="robot1"/>
  <arg name="x" default="0.0"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="local_planner" default="dwa"/>
  <arg name="odom_mode" default="encoders_imu"/>
  <arg name="seed" default="0"/>
  <!-- navigation_sm on a waypoint file (frame map): it waits for "waypoint" on ns/state_control -->
  <arg name="navigation_sm" default="true"/>
  <arg name="waypoints" default="$(find omni_sim)/../worlds/maze.waypoints.yaml"/>

  <group ns="$(arg ns)">
    <!-- the one map_server's map, for amcl and the global costmap's static layer -->
    <remap from="map" to="/map"/>
    <param name="robot_description"
           command="xacro $(find omni_description)/urdf/omni_car.urdf.xacro"/>
    <!-- robot_state_publisher 1.15 (Debian's) prefixes its frames with tf_prefix (ROS 2's and
         later ROS 1 releases' name for it is frame_prefix) -->
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <remap from="joint_states" to="omni_car/joint_states"/>
      <param name="publish_frequency" value="10.0"/>
      <param name="tf_prefix" value="$(arg ns)"/>
    </node>

    <node pkg="omni_kinematics" type="omni_ik" name="omni_ik" output="screen"/>

    <node pkg="omni_odometry" type="omni_odometry" name="omni_odometry" output="screen">
      <param name="mode" value="$(arg odom_mode)"/>
      <param name="odom_frame" value="$(arg ns)/odom"/>
      <param name="base_frame" value="$(arg ns)/base_footprint"/>
    </node>

    <include file="$(find omni_navigation)/launch/amcl.launch">
      <arg name="initial_pose_x" value="$(arg x)"/>
      <arg name="initial_pose_y" value="$(arg y)"/>
      <arg name="initial_pose_a" value="$(arg yaw)"/>
      <arg name="use_map_topic" value="true"/>
      <arg name="map_topic" value="/map"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="frame_prefix" value="$(arg ns)"/>
    </include>

    <include file="$(find omni_navigation)/launch/move_base.launch">
      <arg name="local_planner" value="$(arg local_planner)"/>
      <arg name="frame_prefix" value="$(arg ns)"/>
    </include>

    <node if="$(arg navigation_sm)" pkg="omni_navigation" type="navigation_sm"
          name="navigation_sm" output="screen">
      <param name="waypoints" value="$(arg waypoints)"/>
    </node>
  </group>
</launch>
