<?xml version="1.0"?>
<!--
  The robot in the pybullet world (the Gazebo replacement), on sim time:
  omni_sim (physics, /clock, sensors, ground truth), robot_state_publisher (tf from
  /omni_car/joint_states), omni_ik (/cmd_vel -> wheel commands), omni_odometry (/odom, tf
  odom -> base_footprint), optional rviz (fixed frame odom) and teleop.
    roslaunch launch/sim.launch                       headless, maze, spawn (0, 0, 0)
    roslaunch launch/sim.launch rviz:=true teleop:=true
    roslaunch launch/sim.launch world:=worlds/kitchen1.world real_time_factor:=0
  A relative world:= is relative to the directory roslaunch was started from ($PWD), not to
  ROS_HOME where roslaunch runs the nodes.
-->
<launch>
  <arg name="world" default="$(find omni_sim)/../worlds/maze.world"/>
  <arg name="x" default="0.0"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="rviz" default="false"/>
  <arg name="teleop" default="false"/>
  <arg name="gui" default="false"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="scan_rate" default="5.0"/>
  <arg name="camera" default="false"/>
  <arg name="seed" default="0"/>
  <!-- odom_mode: ~mode of omni_odometry (encoders | encoders_imu | ground_truth), below. -->
  <arg name="odom_mode" default="encoders_imu"/>
  <arg name="world_path" value="$(eval arg('world') if not arg('world') or str(arg('world')).startswith('/') else optenv('PWD', '.') + '/' + str(arg('world')))"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description"
         command="xacro $(find omni_description)/urdf/omni_car.urdf.xacro"/>

  <node pkg="omni_sim" type="omni_sim" name="omni_sim" output="screen" required="true">
    <param name="world" value="$(arg world_path)"/>
    <param name="x" value="$(arg x)"/>
    <param name="y" value="$(arg y)"/>
    <param name="yaw" value="$(arg yaw)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="scan_rate" value="$(arg scan_rate)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <remap from="joint_states" to="/omni_car/joint_states"/>
    <param name="publish_frequency" value="10.0"/>
  </node>

  <node pkg="omni_kinematics" type="omni_ik" name="omni_ik" output="screen"/>

  <!-- /odom and tf odom -> base_footprint from the rim encoders (+ IMU) or the ground truth -->
  <node pkg="omni_odometry" type="omni_odometry" name="omni_odometry" output="screen">
    <param name="mode" value="$(arg odom_mode)"/>
  </node>

  <node if="$(arg teleop)" pkg="omni_kinematics" type="teleop_keyboard" name="teleop_keyboard"
        output="screen"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find omni_description)/rviz/sim.rviz"/>
</launch>
