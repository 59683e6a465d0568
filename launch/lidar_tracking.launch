<!-- The lidar_tracking pipeline: every stage a nodelet in one manager, clouds passed by pointer. -->
<launch>
  <arg name="manager" default="lidar_tracking_manager" doc="name of the nodelet manager"/>
  <arg name="start_manager" default="true" doc="false: load into an existing manager named $(arg manager)"/>
  <arg name="ns" default="lidar_tracking" doc="namespace of the pipeline's topics"/>
  <arg name="input_topic" default="/points" doc="sensor_msgs/PointCloud2 input"/>
  <arg name="fixed_frame" default="odom" doc="frame the tracks live in (empty: sensor frame, no ego compensation)"/>
  <arg name="base_frame" default="base_link" doc="ego vehicle frame, for velocities relative to the ego"/>
  <arg name="map_topic" default="/map/drivable_area" doc="nav_msgs/OccupancyGrid drivable area for the ROI stage"/>
  <arg name="enable_prefilter" default="true"/>
  <arg name="enable_ground" default="true"/>
  <arg name="enable_roi" default="false" doc="off by default: only useful when the data come with a map"/>
  <arg name="sensor_height" default="1.73" doc="lidar height above the ground under it (m)"/>
  <arg name="ground_method" default="zone_pca" doc="zone_pca (local planes, default) or plane_ransac (the original single plane)"/>
  <arg name="motion_model" default="imm" doc="static | cv | ca | ctrv | imm (static + CTRV mix)"/>
  <arg name="num_worker_threads" default="4"/>

  <group ns="$(arg ns)">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen">
      <param name="num_worker_threads" value="$(arg num_worker_threads)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="prefilter" args="load lidar_tracking/PrefilterNodelet $(arg manager)" output="screen">
      <remap from="points_in" to="$(arg input_topic)"/>
      <param name="enabled" value="$(arg enable_prefilter)"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <param name="sensor_height" value="$(arg sensor_height)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="ground_removal" args="load lidar_tracking/GroundRemovalNodelet $(arg manager)" output="screen">
      <param name="enabled" value="$(arg enable_ground)"/>
      <param name="method" value="$(arg ground_method)"/>
      <param name="sensor_height" value="$(arg sensor_height)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="roi_filter" args="load lidar_tracking/RoiFilterNodelet $(arg manager)" output="screen">
      <remap from="drivable_area" to="$(arg map_topic)"/>
      <param name="enabled" value="$(arg enable_roi)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="clustering" args="load lidar_tracking/ClusteringNodelet $(arg manager)" output="screen"/>

    <node pkg="nodelet" type="nodelet" name="tracker" args="load lidar_tracking/TrackerNodelet $(arg manager)" output="screen">
      <param name="fixed_frame" value="$(arg fixed_frame)"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <param name="motion_model" value="$(arg motion_model)"/>
    </node>
  </group>
</launch>
