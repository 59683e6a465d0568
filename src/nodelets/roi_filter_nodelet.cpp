/**
 * RoiFilterNodelet: drops points outside the drivable area. The map arrives as a latched
 * nav_msgs/OccupancyGrid; points are moved into the map's frame through tf2 at the sweep's own
 * stamp (a tf2 MessageFilter waits for late transforms). Without a map, or when the transform
 * never comes, the sweep passes through untouched (or is dropped, by parameter).
 */
#include <message_filters/subscriber.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <pcl_ros/point_cloud.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/message_filter.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <mutex>

#include "lidar_tracking/core/drivable_area.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"

namespace lidar_tracking
{
class RoiFilterNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.param("enabled", enabled_, true);
    margin_ = paramFloat(pnh, "margin", 1.0f);
    pnh.param("free_threshold", free_threshold_, 50);
    pnh.param("drop_without_map", drop_without_map_, false);
    int queue = 10;
    pnh.param("queue_size", queue, queue);

    diagnostics_ = std::make_unique<StageDiagnostics>(nh, pnh, getName());
    pub_ = nh.advertise<Cloud>("points_roi", queue);
    if (!enabled_)
    {
      plain_sub_ = nh.subscribe<Cloud>("points_nonground", queue, &RoiFilterNodelet::passThrough, this);
      return;
    }
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    map_sub_ = nh.subscribe("drivable_area", 1, &RoiFilterNodelet::mapCallback, this);
    cloud_sub_.subscribe(nh, "points_nonground", queue);
    // The map frame is known only once the map arrives; until then clouds bypass the filter.
    plain_sub_ = nh.subscribe<Cloud>("points_nonground", queue, &RoiFilterNodelet::withoutMap, this);
    queue_size_ = static_cast<uint32_t>(queue);
  }

  void mapCallback(const nav_msgs::OccupancyGridConstPtr& grid)
  {
    Eigen::Isometry3d origin;
    tf2::fromMsg(grid->info.origin, origin);
    auto area = std::make_shared<DrivableArea>();
    std::string error;
    if (!area->set(grid->info.width, grid->info.height, grid->info.resolution, origin, grid->data, margin_,
                   free_threshold_, error))
    {
      NODELET_ERROR("ignoring drivable-area map: %s", error.c_str());
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    area_ = area;
    std::string frame = grid->header.frame_id;
    if (!frame.empty() && frame[0] == '/')
      frame.erase(0, 1);
    if (!filter_ || frame != map_frame_)
    {
      map_frame_ = frame;
      filter_ = std::make_unique<tf2_ros::MessageFilter<Cloud>>(cloud_sub_, *tf_buffer_, map_frame_, queue_size_,
                                                                getNodeHandle());
      filter_->setTolerance(ros::Duration(0.0));
      filter_->registerCallback(&RoiFilterNodelet::withTransform, this);
      filter_->registerFailureCallback(
          [this](const CloudConstPtr& c, tf2_ros::filter_failure_reasons::FilterFailureReason r) { transformFailed(c, r); });
      plain_sub_.shutdown();
    }
    NODELET_INFO("drivable-area map: %ux%u cells of %.2f m in frame '%s'", grid->info.width, grid->info.height,
                 grid->info.resolution, map_frame_.c_str());
  }

  void passThrough(const CloudConstPtr& cloud)
  {
    diagnostics_->tick();
    pub_.publish(cloud);  // the very same object: nothing changed
    diagnostics_->processed(0.0);
  }

  void withoutMap(const CloudConstPtr& cloud)
  {
    diagnostics_->tick();
    if (drop_without_map_)
    {
      NODELET_WARN_THROTTLE(5.0, "no drivable-area map received yet: dropping the sweep (drop_without_map)");
      diagnostics_->dropped("no map");
      return;
    }
    NODELET_WARN_THROTTLE(10.0, "no drivable-area map received yet: passing sweeps through unfiltered");
    pub_.publish(cloud);
    diagnostics_->processed(0.0);
  }

  void transformFailed(const CloudConstPtr& cloud, tf2_ros::filter_failure_reasons::FilterFailureReason reason)
  {
    diagnostics_->tick();
    if (drop_without_map_)
    {
      NODELET_WARN_THROTTLE(5.0, "no transform %s -> %s at %.3f: dropping the sweep", cloud->header.frame_id.c_str(),
                            map_frame_.c_str(), pcl_conversions::fromPCL(cloud->header.stamp).toSec());
      diagnostics_->dropped("no transform");
      return;
    }
    NODELET_WARN_THROTTLE(5.0, "no transform %s -> %s at %.3f: passing the sweep through unfiltered",
                          cloud->header.frame_id.c_str(), map_frame_.c_str(),
                          pcl_conversions::fromPCL(cloud->header.stamp).toSec());
    pub_.publish(cloud);
  }

  void withTransform(const CloudConstPtr& cloud)
  {
    diagnostics_->tick();
    const Stopwatch watch;
    try
    {
      std::shared_ptr<const DrivableArea> area;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        area = area_;
      }
      const auto tf = tf_buffer_->lookupTransform(map_frame_, cloud->header.frame_id,
                                                  pcl_conversions::fromPCL(cloud->header.stamp));
      CloudPtr out(new Cloud);
      area->filter(*cloud, tf2::transformToEigen(tf), *out);
      pub_.publish(CloudConstPtr(out));
      diagnostics_->processed(watch.ms());
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "failed to filter cloud: %s", e.what());
      diagnostics_->dropped(e.what());
    }
  }

  bool enabled_ = true;
  float margin_ = 1.0f;
  int free_threshold_ = 50;
  bool drop_without_map_ = false;
  uint32_t queue_size_ = 10;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  message_filters::Subscriber<Cloud> cloud_sub_;
  std::unique_ptr<tf2_ros::MessageFilter<Cloud>> filter_;
  ros::Subscriber map_sub_, plain_sub_;
  ros::Publisher pub_;
  std::mutex mutex_;
  std::shared_ptr<const DrivableArea> area_;
  std::string map_frame_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::RoiFilterNodelet, nodelet::Nodelet)
