<!-- The lidar_tracking pipeline: every stage a nodelet in one manager, clouds passed by pointer. -->
<launch>
  <arg name="manager" default="lidar_tracking_manager" doc="name of the nodelet manager"/>
  <arg name="start_manager" default="true" doc="false: load into an existing manager named $(arg manager)"/>
  <arg name="ns" default="lidar_tracking" doc="namespace of the pipeline's topics"/>
  <arg name="input_topic" default="/points" doc="sensor_msgs/PointCloud2 input"/>
  <arg name="fixed_frame" default="odom" doc="frame the tracks live in (empty: sensor frame, no ego compensation)"/>
  <arg name="base_frame" default="base_link" doc="ego vehicle frame, for velocities relative to the ego"/>
  <arg name="map_topic" default="/map/drivable_area" doc="nav_msgs/OccupancyGrid drivable area, for the ROI stage and the tracker's off-road vehicle check"/>
  <arg name="enable_prefilter" default="true"/>
  <arg name="enable_ground" default="true"/>
  <arg name="enable_roi" default="false" doc="off by default: only useful when the data come with a map"/>
  <arg name="sensor_height" default="1.73" doc="lidar height above the ground under it (m)"/>
  <arg name="ground_method" default="zone_pca" doc="zone_pca (local planes, default) or plane_ransac (the original single plane)"/>
  <arg name="motion_model" default="imm" doc="static | cv | ca | ctrv | imm (static + CTRV mix)"/>
  <arg name="enable_mask_filter" default="false" doc="keep only points inside camera instance masks (between ROI and clustering)"/>
  <arg name="mask_source" default="mask" doc="mask (instance-id images) or boxes (2D detections) for the mask filter"/>
  <arg name="enable_overlay" default="true" doc="camera overlay images (lazy: no work while nobody watches them)"/>
  <arg name="overlay_cloud" default="points_filtered" doc="pipeline cloud drawn on the overlays"/>
  <arg name="cluster_method" default="euclidean_grid" doc="euclidean_grid (default) or dbscan"/>
  <arg name="keep_unknown" default="true" doc="publish clusters that fit no class as CLASS_UNKNOWN"/>
  <arg name="params_file" default="" doc="optional YAML of per-stage parameters (keys like clustering/tolerance), loaded last"/>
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

    <node if="$(arg enable_mask_filter)" pkg="nodelet" type="nodelet" name="image_mask_filter"
          args="load lidar_tracking/ImageMaskFilterNodelet $(arg manager)" output="screen">
      <remap from="points_in" to="points_roi"/>
      <param name="source" value="$(arg mask_source)"/>
      <param name="fixed_frame" value="$(arg fixed_frame)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="clustering" args="load lidar_tracking/ClusteringNodelet $(arg manager)" output="screen">
      <remap if="$(arg enable_mask_filter)" from="points_roi" to="points_masked"/>
      <param name="method" value="$(arg cluster_method)"/>
      <param name="keep_unknown" value="$(arg keep_unknown)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="tracker" args="load lidar_tracking/TrackerNodelet $(arg manager)" output="screen">
      <remap from="drivable_area" to="$(arg map_topic)"/>
      <param name="fixed_frame" value="$(arg fixed_frame)"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <param name="motion_model" value="$(arg motion_model)"/>
    </node>

    <node if="$(arg enable_overlay)" pkg="nodelet" type="nodelet" name="camera_overlay"
          args="load lidar_tracking/CameraOverlayNodelet $(arg manager)" output="screen">
      <remap from="points" to="$(arg overlay_cloud)"/>
      <param name="fixed_frame" value="$(arg fixed_frame)"/>
    </node>
    <rosparam if="$(eval params_file != '')" command="load" file="$(arg params_file)"/>
  </group>
</launch>
