/**
 * PrefilterNodelet: the pipeline's entry. Validates and converts the incoming PointCloud2 (a
 * malformed cloud is reported and skipped, never fatal), then applies range limits, crop box,
 * ego-vehicle removal and optional thinning. Publishes the pipeline's point type by pointer.
 */
#include <nodelet/nodelet.h>
#include <pcl_ros/point_cloud.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include <memory>

#include "lidar_tracking/core/prefilter.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"
#include "lidar_tracking/ros/cloud_conversion.h"

namespace lidar_tracking
{
class PrefilterNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    applyMemoryParam(pnh);
    pnh.param("enabled", enabled_, true);
    cfg_.min_range = paramFloat(pnh, "min_range", cfg_.min_range);
    cfg_.max_range = paramFloat(pnh, "max_range", cfg_.max_range);
    pnh.param("crop_enabled", cfg_.crop_enabled, cfg_.crop_enabled);
    readBox(pnh, "crop", cfg_.crop);
    pnh.param("ego_enabled", cfg_.ego_enabled, cfg_.ego_enabled);
    readBox(pnh, "ego", cfg_.ego);
    std::string thinning = "none";
    pnh.param("thinning", thinning, thinning);
    if (!parseThinning(thinning, cfg_.thinning))
    {
      NODELET_ERROR("thinning '%s' is not one of none, voxel, uniform; using none", thinning.c_str());
      cfg_.thinning = Thinning::None;
    }
    cfg_.voxel_size = paramFloat(pnh, "voxel_size", cfg_.voxel_size);
    pnh.param("uniform_n", cfg_.uniform_n, cfg_.uniform_n);
    const std::string problem = validate(cfg_);
    if (!problem.empty())
    {
      NODELET_ERROR("invalid parameters (%s); falling back to the defaults", problem.c_str());
      cfg_ = PrefilterConfig();
    }
    int queue = 10;
    pnh.param("queue_size", queue, queue);
    // The ego box is given in base_frame; the static base_frame -> cloud frame transform is
    // looked up once it exists. Until then (or with no tf at all) the cloud frame is taken to
    // sit sensor_height above base_frame, unrotated, with a throttled warning.
    pnh.param("base_frame", base_frame_, base_frame_);
    fallback_height_ = paramFloat(pnh, "sensor_height", fallback_height_);
    cfg_.cloud_to_ego = Eigen::Translation3f(0, 0, fallback_height_) * Eigen::Isometry3f::Identity();
    if (!base_frame_.empty() && cfg_.ego_enabled)
    {
      tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    }

    diagnostics_ = std::make_unique<StageDiagnostics>(nh, pnh, getName());
    pub_ = nh.advertise<Cloud>("points_filtered", queue);
    sub_ = nh.subscribe("points_in", queue, &PrefilterNodelet::callback, this);
    NODELET_INFO("prefilter: %s -> %s (range %.1f..%.1f m, thinning %s)", sub_.getTopic().c_str(),
                 pub_.getTopic().c_str(), cfg_.min_range, cfg_.max_range, thinning.c_str());
  }

  static void readBox(ros::NodeHandle& pnh, const std::string& prefix, AxisBox& box)
  {
    box.min_x = paramFloat(pnh, prefix + "_min_x", box.min_x);
    box.min_y = paramFloat(pnh, prefix + "_min_y", box.min_y);
    box.min_z = paramFloat(pnh, prefix + "_min_z", box.min_z);
    box.max_x = paramFloat(pnh, prefix + "_max_x", box.max_x);
    box.max_y = paramFloat(pnh, prefix + "_max_y", box.max_y);
    box.max_z = paramFloat(pnh, prefix + "_max_z", box.max_z);
  }

  void callback(const sensor_msgs::PointCloud2ConstPtr& msg)
  {
    diagnostics_->tick();
    const Stopwatch watch;
    try
    {
      Cloud converted;
      const ConversionReport report = fromPointCloud2(*msg, converted);
      if (!report.ok)
      {
        NODELET_ERROR_THROTTLE(1.0, "dropping malformed cloud (frame '%s', stamp %.3f): %s", msg->header.frame_id.c_str(),
                               msg->header.stamp.toSec(), report.error.c_str());
        diagnostics_->dropped(report.error);
        return;
      }
      if (report.non_finite > 0)
        NODELET_WARN_THROTTLE(5.0, "removed %zu points with NaN/Inf coordinates", report.non_finite);
      if (report.points_in == 0)
        NODELET_WARN_THROTTLE(5.0, "received a cloud with zero points");
      CloudPtr out(new Cloud);
      if (enabled_ && tf_buffer_ && ego_frame_ != converted.header.frame_id)
        lookupEgoTransform(converted.header.frame_id);
      if (enabled_)
        prefilter(converted, cfg_, *out);
      else
        out->swap(converted);  // swap keeps the header with the points
      pub_.publish(CloudConstPtr(out));
      diagnostics_->processed(watch.ms());
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "failed to process cloud: %s", e.what());
      diagnostics_->dropped(e.what());
    }
  }

  /// The static base_frame -> cloud frame transform, once; the fallback until it exists.
  void lookupEgoTransform(const std::string& cloud_frame)
  {
    try
    {
      // Static transform: the latest one is the one (Time(0)); it does not move with the stamp.
      const auto tf = tf_buffer_->lookupTransform(base_frame_, cloud_frame, ros::Time(0));
      cfg_.cloud_to_ego = tf2::transformToEigen(tf).cast<float>();
      ego_frame_ = cloud_frame;
      NODELET_INFO("ego box: %s -> %s found", base_frame_.c_str(), cloud_frame.c_str());
    }
    catch (const tf2::TransformException& e)
    {
      cfg_.cloud_to_ego = Eigen::Translation3f(0, 0, fallback_height_) * Eigen::Isometry3f::Identity();
      NODELET_WARN_THROTTLE(10.0, "ego box: no transform %s -> %s yet (%s); assuming the sensor %.2f m above %s",
                            base_frame_.c_str(), cloud_frame.c_str(), e.what(), fallback_height_, base_frame_.c_str());
    }
  }

  bool enabled_ = true;
  std::string base_frame_ = "base_link", ego_frame_;
  float fallback_height_ = 1.73f;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  PrefilterConfig cfg_;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  ros::Subscriber sub_;
  ros::Publisher pub_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::PrefilterNodelet, nodelet::Nodelet)
