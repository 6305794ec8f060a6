<launch>
  <!-- move_base with a profile's parameter files, in the namespaces of the report's launch.
       profile: omni (default) or report. local_planner: dwa (DWAPlannerROS, default) or
       trajectory (TrajectoryPlannerROS). extra: one more YAML file loaded last into
       move_base's namespace ('' = none), e.g. config/omni/move_base_explore.yaml.
       Respawned when it dies (navigation_sm sends the lost goal again once it is back).
       frame_prefix: a robot of a fleet ('robot1': both costmaps' robot_base_frame
       robot1/base_footprint, the local costmap's global_frame robot1/odom, the scan sources'
       sensor_frame robot1/sensor_lidar; the global costmap stays in the shared map); ''
       (default): the profile's frames. -->
  <arg name="profile" default="omni"/>
  <arg name="local_planner" default="dwa"/>
  <arg name="extra" default=""/>
  <arg name="frame_prefix" default=""/>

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
    <rosparam if="$(eval extra != '')" file="$(arg extra)" command="load"/>
    <!-- after the files, so that it wins over a profile's move_base_params.yaml -->
    <param if="$(eval local_planner == 'dwa')" name="base_local_planner"
           value="dwa_local_planner/DWAPlannerROS"/>
    <param if="$(eval local_planner == 'trajectory')" name="base_local_planner"
           value="base_local_planner/TrajectoryPlannerROS"/>
    <param if="$(eval frame_prefix != '')" name="global_costmap/robot_base_frame"
           value="$(arg frame_prefix)/base_footprint"/>
    <param if="$(eval frame_prefix != '')" name="local_costmap/robot_base_frame"
           value="$(arg frame_prefix)/base_footprint"/>
    <param if="$(eval frame_prefix != '')" name="local_costmap/global_frame"
           value="$(arg frame_prefix)/odom"/>
    <param if="$(eval frame_prefix != '')" name="global_costmap/obstacle_layer/scan/sensor_frame"
           value="$(arg frame_prefix)/sensor_lidar"/>
    <param if="$(eval frame_prefix != '')" name="local_costmap/obstacle_layer/scan/sensor_frame"
           value="$(arg frame_prefix)/sensor_lidar"/>
  </node>
</launch>
