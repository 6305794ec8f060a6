<launch>
  <!-- AMCL localization on a known map (omni_navigation/nodes/amcl, drop-in for ROS amcl).
       profile: omni (default, the omni motion model and tuned laser model) or report (the
       report's values). The map comes from the static_map service, or from map_topic when
       use_map_topic is true. amcl is respawned when it dies and starts from the pose it
       last saved in ~initial_pose_* (ROS amcl's save_pose_rate). frame_prefix: a robot of a
       fleet ('robot1': odom_frame_id robot1/odom, base_frame_id robot1/base_footprint; map
       shared); '' (default): the profile's frames. -->
  <arg name="profile" default="omni"/>
  <arg name="initial_pose_x" default="0.0"/>
  <arg name="initial_pose_y" default="0.0"/>
  <arg name="initial_pose_a" default="0.0"/>
  <arg name="use_map_topic" default="false"/>
  <arg name="map_topic" default="map"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="seed" default="-1"/>
  <arg name="frame_prefix" default=""/>

  <node pkg="omni_navigation" type="amcl" name="amcl" output="screen" respawn="true"
        respawn_delay="1">
    <rosparam file="$(find omni_navigation)/config/$(arg profile)/amcl_params.yaml" command="load"/>
    <param name="initial_pose_x" value="$(arg initial_pose_x)"/>
    <param name="initial_pose_y" value="$(arg initial_pose_y)"/>
    <param name="initial_pose_a" value="$(arg initial_pose_a)"/>
    <param name="use_map_topic" value="$(arg use_map_topic)"/>
    <param name="seed" value="$(arg seed)"/>
    <param if="$(eval frame_prefix != '')" name="odom_frame_id" value="$(arg frame_prefix)/odom"/>
    <param if="$(eval frame_prefix != '')" name="base_frame_id"
           value="$(arg frame_prefix)/base_footprint"/>
    <param if="$(eval frame_prefix != '')" name="global_frame_id" value="map"/>
    <remap from="map" to="$(arg map_topic)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
