<?xml version="1.0"?>
<!--
  Several robots in one simulation: one omni_sim holding robots:=N omni robots (N 1..4) that see
  each other in their lidars, one map_server (/map), and per robot launch/robot.launch in
  robotK/ (robot_state_publisher, omni_ik, omni_odometry, amcl, move_base, navigation_sm) with
  frames robotK/odom, robotK/base_footprint, ...; map shared. On sim time, one /clock.
    roslaunch launch/fleet.launch                       two robots, maze, maps/maze.yaml
    roslaunch launch/fleet.launch robots:=4 real_time_factor:=0.5
    roslaunch launch/fleet.launch robot2_x:=3 robot2_y:=0.4 robot2_yaw:=3.1416
  Goals: the move_base action robotK/move_base, robotK/move_base_simple/goal, or "waypoint" on
  robotK/state_control (navigation_sm's patrol). Default poses: free places of the maze's
  corridors, robot1 at the single robot's spawn (0, 0, 0). A relative map:= or world:= is
  relative to the directory roslaunch was started from ($PWD).
  clock_rate: /clock's rate, 20 Hz here (omni_sim's default, for one robot, is 50 Hz): every
  node of every robot receives each tick, and three robots needed 7 % less CPU at 20 Hz
  (docs/report_findings.md).
-->
<launch>
  <arg name="robots" default="2"/>
  <arg name="world" default="$(find omni_sim)/../worlds/maze.world"/>
  <arg name="map" default="$(find omni_slam)/../maps/maze.yaml"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="scan_rate" default="5.0"/>
  <arg name="clock_rate" default="20.0"/>
  <arg name="seed" default="0"/>
  <arg name="odom_mode" default="encoders_imu"/>
  <arg name="local_planner" default="dwa"/>
  <arg name="navigation_sm" default="true"/>
  <arg name="robot1_x" default="0.0"/>
  <arg name="robot1_y" default="0.0"/>
  <arg name="robot1_yaw" default="0.0"/>
  <arg name="robot2_x" default="5.0"/>
  <arg name="robot2_y" default="0.0"/>
  <arg name="robot2_yaw" default="1.5708"/>
  <arg name="robot3_x" default="2.0"/>
  <arg name="robot3_y" default="3.0"/>
  <arg name="robot3_yaw" default="0.0"/>
  <arg name="robot4_x" default="-2.5"/>
  <arg name="robot4_y" default="5.0"/>
  <arg name="robot4_yaw" default="0.0"/>
  <arg name="world_path" value="$(eval arg('world') if not arg('world') or str(arg('world')).startswith('/') else optenv('PWD', '.') + '/' + str(arg('world')))"/>
  <arg name="map_path" value="$(eval arg('map') if not arg('map') or str(arg('map')).startswith('/') else optenv('PWD', '.') + '/' + str(arg('map')))"/>
  <!-- omni_sim's ~robots: the first N of the four; robots outside 1..4 stop the launch naming
       the accepted range -->
  <arg name="robot_list" value="$(eval str([dict(name='robot1', x=float(arg('robot1_x')), y=float(arg('robot1_y')), yaw=float(arg('robot1_yaw'))), dict(name='robot2', x=float(arg('robot2_x')), y=float(arg('robot2_y')), yaw=float(arg('robot2_yaw'))), dict(name='robot3', x=float(arg('robot3_x')), y=float(arg('robot3_y')), yaw=float(arg('robot3_yaw'))), dict(name='robot4', x=float(arg('robot4_x')), y=float(arg('robot4_y')), yaw=float(arg('robot4_yaw')))][:int(arg('robots'))] if 1 &lt;= int(arg('robots')) &lt;= 4 else arg('robots_must_be_1_to_4')))"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description"
         command="xacro $(find omni_description)/urdf/omni_car.urdf.xacro"/>

  <node pkg="omni_sim" type="omni_sim" name="omni_sim" output="screen" required="true">
    <param name="world" value="$(arg world_path)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="scan_rate" value="$(arg scan_rate)"/>
    <param name="clock_rate" value="$(arg clock_rate)"/>
    <param name="seed" value="$(arg seed)"/>
    <rosparam param="robots" subst_value="true">$(arg robot_list)</rosparam>
  </node>

  <node pkg="omni_slam" type="map_server" name="map_server" args="$(arg map_path)"
        required="true" output="screen"/>

  <include file="$(find omni_sim)/../launch/robot.launch">
    <arg name="ns" value="robot1"/>
    <arg name="x" value="$(arg robot1_x)"/>
    <arg name="y" value="$(arg robot1_y)"/>
    <arg name="yaw" value="$(arg robot1_yaw)"/>
    <arg name="odom_mode" value="$(arg odom_mode)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
    <arg name="navigation_sm" value="$(arg navigation_sm)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <include if="$(eval int(arg('robots')) >= 2)" file="$(find omni_sim)/../launch/robot.launch">
    <arg name="ns" value="robot2"/>
    <arg name="x" value="$(arg robot2_x)"/>
    <arg name="y" value="$(arg robot2_y)"/>
    <arg name="yaw" value="$(arg robot2_yaw)"/>
    <arg name="odom_mode" value="$(arg odom_mode)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
    <arg name="navigation_sm" value="$(arg navigation_sm)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 1)"/>
  </include>
  <include if="$(eval int(arg('robots')) >= 3)" file="$(find omni_sim)/../launch/robot.launch">
    <arg name="ns" value="robot3"/>
    <arg name="x" value="$(arg robot3_x)"/>
    <arg name="y" value="$(arg robot3_y)"/>
    <arg name="yaw" value="$(arg robot3_yaw)"/>
    <arg name="odom_mode" value="$(arg odom_mode)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
    <arg name="navigation_sm" value="$(arg navigation_sm)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 2)"/>
  </include>
  <include if="$(eval int(arg('robots')) >= 4)" file="$(find omni_sim)/../launch/robot.launch">
    <arg name="ns" value="robot4"/>
    <arg name="x" value="$(arg robot4_x)"/>
    <arg name="y" value="$(arg robot4_y)"/>
    <arg name="yaw" value="$(arg robot4_yaw)"/>
    <arg name="odom_mode" value="$(arg odom_mode)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
    <arg name="navigation_sm" value="$(arg navigation_sm)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 3)"/>
  </include>
</launch>
