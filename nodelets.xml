<library path="lib/liblidar_tracking_nodelets">
  <class name="lidar_tracking/PrefilterNodelet" type="lidar_tracking::PrefilterNodelet" base_class_type="nodelet::Nodelet">
    <description>Entry of the pipeline: validates PointCloud2 input (malformed clouds are reported and skipped), applies range limits, crop box, ego-vehicle removal and optional thinning.</description>
  </class>
  <class name="lidar_tracking/GroundRemovalNodelet" type="lidar_tracking::GroundRemovalNodelet" base_class_type="nodelet::Nodelet">
    <description>Splits each sweep into ground and non-ground points.</description>
  </class>
  <class name="lidar_tracking/RoiFilterNodelet" type="lidar_tracking::RoiFilterNodelet" base_class_type="nodelet::Nodelet">
    <description>Keeps only points on the drivable area of a nav_msgs/OccupancyGrid map, moved into the map frame through tf2 at the sweep's stamp.</description>
  </class>
  <class name="lidar_tracking/ClusteringNodelet" type="lidar_tracking::ClusteringNodelet" base_class_type="nodelet::Nodelet">
    <description>Clusters non-ground points, fits oriented boxes, classifies them by size and publishes DetectedObjectArray.</description>
  </class>
  <class name="lidar_tracking/TrackerNodelet" type="lidar_tracking::TrackerNodelet" base_class_type="nodelet::Nodelet">
    <description>Tracks detections in the fixed frame (ego motion from tf2) with Kalman filters and Hungarian association; publishes TrackedObjectArray with velocity, yaw rate and covariances.</description>
  </class>
  <class name="lidar_tracking/ImageMaskFilterNodelet" type="lidar_tracking::ImageMaskFilterNodelet" base_class_type="nodelet::Nodelet">
    <description>Keeps only the points that fall inside camera instance masks or 2D detection boxes (dilated by a margin), matched to the sweep by approximate time; points move into each camera through tf2 at the mask's stamp.</description>
  </class>
  <class name="lidar_tracking/CameraOverlayNodelet" type="lidar_tracking::CameraOverlayNodelet" base_class_type="nodelet::Nodelet">
    <description>Per camera: projects the sweep's points (coloured by depth) and the confirmed tracks' 3D boxes with id and speed into the image (CameraInfo intrinsics with distortion, tf2 extrinsics at the image stamp) and publishes an overlay image; subscribes its inputs only while an overlay is watched.</description>
  </class>
  <class name="lidar_tracking/ZeroCopyProbeNodelet" type="lidar_tracking::ZeroCopyProbeNodelet" base_class_type="nodelet::Nodelet">
    <description>Test probe: checks that clouds between nodelets in one manager travel by pointer.</description>
  </class>
</library>
