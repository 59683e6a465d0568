/**
 * RoiFilterNodelet: drops points outside the drivable area. The map arrives as a latched
 * nav_msgs/OccupancyGrid; points are moved into the map's frame through tf2 at the sweep's own
 * stamp (a sweep waits up to tf_timeout seconds for a late transform). Without a map, or when the transform
 * never comes, the sweep passes through untouched (or is dropped, by parameter).
 */
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <pcl_ros/point_cloud.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include <memory>

#include "lidar_tracking/core/drivable_area.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"
#include "lidar_tracking/nodelets/transform_wait_queue.h"
#include "lidar_tracking/ros/drivable_area_conversion.h"

namespace lidar_tracking
{
class RoiFilterNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    applyMemoryParam(pnh);
    pnh.param("enabled", enabled_, true);
    margin_ = paramFloat(pnh, "margin", 3.0f);
    pnh.param("free_threshold", free_threshold_, 50);
    pnh.param("drop_without_map", drop_without_map_, false);
    int queue = 10;
    pnh.param("queue_size", queue, queue);
    double tf_timeout = 0.5;
    pnh.param("tf_timeout", tf_timeout, tf_timeout);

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
    waiting_ = std::make_unique<TransformWaitQueue<CloudConstPtr>>(
        nh, *tf_buffer_, tf_timeout, static_cast<std::size_t>(queue),
        [](const CloudConstPtr& c) { return pcl_conversions::fromPCL(c->header.stamp); },
        [](const CloudConstPtr& c) { return c->header.frame_id; },
        [this](const CloudConstPtr& c, const ros::Time& at) { withTransform(c, at); },
        [this](const CloudConstPtr& c, const std::string& why) { transformFailed(c, why); });
    plain_sub_ = nh.subscribe<Cloud>("points_nonground", queue, &RoiFilterNodelet::cloudCallback, this);
    // A map_server-style map file (yaml + image) instead of, or before, the latched topic.
    std::string map_file, map_frame = "map";
    pnh.param("map_file", map_file, map_file);
    pnh.param("map_frame", map_frame, map_frame);
    if (!map_file.empty())
      loadMap(map_file, map_frame);
  }

  void loadMap(const std::string& path, const std::string& frame)
  {
    MapFile map;
    std::string error;
    auto area = std::make_shared<DrivableArea>();
    if (!loadMapFile(path, map, error) ||
        !area->set(map.width, map.height, map.resolution, map.origin, map.cells, margin_, free_threshold_, error))
    {
      NODELET_ERROR("ignoring map_file: %s", error.c_str());
      return;
    }
    area_ = area;
    waiting_->setTargetFrame(frame);
    NODELET_INFO("drivable-area map from %s: %ux%u cells of %.2f m in frame '%s'", path.c_str(), map.width, map.height,
                 map.resolution, frame.c_str());
  }

  void cloudCallback(const CloudConstPtr& cloud)
  {
    if (!area_)
      withoutMap(cloud);
    else
      waiting_->add(cloud);
  }

  void mapCallback(const nav_msgs::OccupancyGridConstPtr& grid)
  {
    std::string frame, error;
    auto area = drivableAreaFromGrid(*grid, margin_, free_threshold_, frame, error);
    if (!area)
    {
      NODELET_ERROR("ignoring drivable-area map: %s", error.c_str());
      return;
    }
    area_ = area;
    waiting_->setTargetFrame(frame);
    NODELET_INFO("drivable-area map: %ux%u cells of %.2f m in frame '%s'", grid->info.width, grid->info.height,
                 grid->info.resolution, waiting_->targetFrame().c_str());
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

  void transformFailed(const CloudConstPtr& cloud, const std::string& why)
  {
    diagnostics_->tick();
    if (drop_without_map_)
    {
      NODELET_WARN_THROTTLE(5.0, "no transform %s -> %s at %.3f: dropping the sweep (%s)", cloud->header.frame_id.c_str(),
                            waiting_->targetFrame().c_str(), pcl_conversions::fromPCL(cloud->header.stamp).toSec(), why.c_str());
      diagnostics_->dropped("no transform");
      return;
    }
    NODELET_WARN_THROTTLE(5.0, "no transform %s -> %s at %.3f: passing the sweep through unfiltered (%s)",
                          cloud->header.frame_id.c_str(), waiting_->targetFrame().c_str(),
                          pcl_conversions::fromPCL(cloud->header.stamp).toSec(), why.c_str());
    pub_.publish(cloud);
    diagnostics_->processed(0.0);
  }

  void withTransform(const CloudConstPtr& cloud, const ros::Time& lookup_stamp)
  {
    diagnostics_->tick();
    const Stopwatch watch;
    try
    {
      const std::shared_ptr<const DrivableArea> area = area_;
      const auto tf = tf_buffer_->lookupTransform(waiting_->targetFrame(), cloud->header.frame_id, lookup_stamp);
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
  float margin_ = 3.0f;
  int free_threshold_ = 50;
  bool drop_without_map_ = false;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<TransformWaitQueue<CloudConstPtr>> waiting_;
  ros::Subscriber map_sub_, plain_sub_;
  ros::Publisher pub_;
  std::shared_ptr<const DrivableArea> area_;  // map and clouds arrive on this nodelet's one queue
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::RoiFilterNodelet, nodelet::Nodelet)
