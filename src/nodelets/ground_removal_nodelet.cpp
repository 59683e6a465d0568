/**
 * GroundRemovalNodelet: splits each sweep into ground and non-ground clouds.
 * The ground cloud and the ground grid (local ground heights, for the box fitting's heights) are
 * only built when somebody listens to them.
 */
#include <dynamic_reconfigure/server.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <pcl_ros/point_cloud.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <memory>

#include "lidar_tracking/GroundGrid.h"
#include "lidar_tracking/GroundRemovalConfig.h"
#include "lidar_tracking/core/ground_grid.h"
#include "lidar_tracking/core/ground_segmentation.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"
#include "lidar_tracking/ros/object_conversion.h"

namespace lidar_tracking
{
class GroundRemovalNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    applyMemoryParam(pnh);
    pnh.param("enabled", enabled_, true);
    std::string method = "zone_pca";
    pnh.param("method", method, method);
    if (!parseGroundMethod(method, cfg_.method))
      NODELET_ERROR("method '%s' is unknown (known: zone_pca, plane_ransac); using zone_pca", method.c_str());
    cfg_.sensor_height = paramFloat(pnh, "sensor_height", cfg_.sensor_height);
    cfg_.candidate_height = paramFloat(pnh, "candidate_height", cfg_.candidate_height);
    cfg_.distance_threshold = paramFloat(pnh, "distance_threshold", cfg_.distance_threshold);
    pnh.param("iterations", cfg_.iterations, cfg_.iterations);
    cfg_.max_slope_deg = paramFloat(pnh, "max_slope_deg", cfg_.max_slope_deg);
    cfg_.min_range = paramFloat(pnh, "min_range", cfg_.min_range);
    cfg_.max_range = paramFloat(pnh, "max_range", cfg_.max_range);
    std::vector<double> edges;
    if (pnh.getParam("zone_edges", edges))
      cfg_.zone_edges.assign(edges.begin(), edges.end());
    pnh.getParam("zone_rings", cfg_.zone_rings);
    pnh.getParam("zone_sectors", cfg_.zone_sectors);
    pnh.param("min_bin_points", cfg_.min_bin_points, cfg_.min_bin_points);
    pnh.param("seed_points", cfg_.seed_points, cfg_.seed_points);
    cfg_.seed_margin = paramFloat(pnh, "seed_margin", cfg_.seed_margin);
    cfg_.plane_distance = paramFloat(pnh, "plane_distance", cfg_.plane_distance);
    pnh.param("plane_iterations", cfg_.plane_iterations, cfg_.plane_iterations);
    pnh.param("max_fit_points", cfg_.max_fit_points, cfg_.max_fit_points);
    cfg_.min_normal_z = paramFloat(pnh, "min_normal_z", cfg_.min_normal_z);
    cfg_.max_step = paramFloat(pnh, "max_step", cfg_.max_step);
    cfg_.max_slope = paramFloat(pnh, "max_slope", cfg_.max_slope);
    cfg_.max_flatness = paramFloat(pnh, "max_flatness", cfg_.max_flatness);
    pnh.param("follow_descent", cfg_.follow_descent, cfg_.follow_descent);
    cfg_.descent_min_drop = paramFloat(pnh, "descent_min_drop", cfg_.descent_min_drop);
    const std::string problem = validate(cfg_);
    if (!problem.empty())
    {
      NODELET_ERROR("invalid parameters (%s); falling back to the defaults", problem.c_str());
      cfg_ = GroundConfig();
    }
    grid_resolution_ = paramFloat(pnh, "grid_resolution", grid_resolution_);
    grid_max_range_ = paramFloat(pnh, "grid_max_range", grid_max_range_);
    pnh.param("grid_stride", grid_stride_, grid_stride_);
    if (!(grid_resolution_ > 0.0f) || !(grid_max_range_ > 0.0f) || grid_stride_ < 1)
    {
      NODELET_ERROR("grid_resolution and grid_max_range must be > 0 and grid_stride >= 1; using 1.0, 120.0 and %d",
                    kDefaultGridStride);
      grid_resolution_ = 1.0f, grid_max_range_ = 120.0f, grid_stride_ = kDefaultGridStride;
    }
    int queue = 10;
    pnh.param("queue_size", queue, queue);
    // Live tuning; the server starts from the parameters just read (or the same defaults).
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<GroundRemovalConfig>>(pnh);
    reconfigure_->setCallback([this](GroundRemovalConfig& c, uint32_t) { reconfigure(c); });
    diagnostics_ = std::make_unique<StageDiagnostics>(nh, pnh, getName());
    pub_ground_ = nh.advertise<Cloud>("points_ground", queue);
    pub_nonground_ = nh.advertise<Cloud>("points_nonground", queue);
    pub_grid_ = nh.advertise<lidar_tracking::GroundGrid>("ground_grid", queue);
    sub_ = nh.subscribe<Cloud>("points_filtered", queue, &GroundRemovalNodelet::callback, this);
  }

  void reconfigure(const GroundRemovalConfig& c)
  {
    GroundConfig next = cfg_;
    if (!parseGroundMethod(c.method, next.method))
    {
      NODELET_ERROR("reconfigure: method '%s' is unknown; keeping the current parameters", c.method.c_str());
      return;
    }
    next.sensor_height = static_cast<float>(c.sensor_height);
    next.plane_distance = static_cast<float>(c.plane_distance);
    next.min_normal_z = static_cast<float>(c.min_normal_z);
    next.max_step = static_cast<float>(c.max_step);
    next.max_slope = static_cast<float>(c.max_slope);
    next.max_flatness = static_cast<float>(c.max_flatness);
    next.follow_descent = c.follow_descent;
    next.descent_min_drop = static_cast<float>(c.descent_min_drop);
    next.seed_margin = static_cast<float>(c.seed_margin);
    next.candidate_height = static_cast<float>(c.candidate_height);
    next.distance_threshold = static_cast<float>(c.distance_threshold);
    next.iterations = c.iterations;
    next.max_fit_points = c.max_fit_points;
    const std::string problem = validate(next);
    if (!problem.empty())
    {
      NODELET_ERROR("reconfigure: %s; keeping the current parameters", problem.c_str());
      return;
    }
    cfg_ = next;
  }

  void callback(const CloudConstPtr& cloud)
  {
    diagnostics_->tick();
    const Stopwatch watch;
    try
    {
      if (!enabled_)
      {
        // Nothing changes: hand the very same object on.
        pub_nonground_.publish(cloud);
        diagnostics_->processed(watch.ms());
        return;
      }
      segmenter_.segment(*cloud, cfg_, mask_);
      // The grid goes out before the non-ground cloud: the clustering stage finds it waiting.
      if (pub_grid_.getNumSubscribers() > 0)
      {
        buildGroundGrid(*cloud, mask_, grid_resolution_, grid_max_range_, grid_, grid_stride_);
        boost::shared_ptr<lidar_tracking::GroundGrid> msg(new lidar_tracking::GroundGrid);
        msg->header = pcl_conversions::fromPCL(cloud->header);
        toMsg(grid_, *msg);
        pub_grid_.publish(boost::shared_ptr<const lidar_tracking::GroundGrid>(msg));
      }
      // Lazy: the ground cloud is only built for a subscriber (rviz, a recorder).
      CloudPtr nonground(new Cloud), ground;
      if (pub_ground_.getNumSubscribers() > 0)
      {
        ground.reset(new Cloud);
        splitByMask(*cloud, mask_, *ground, *nonground);
      }
      else
        extractNonGround(*cloud, mask_, *nonground);
      pub_nonground_.publish(CloudConstPtr(nonground));
      if (ground)
        pub_ground_.publish(CloudConstPtr(ground));
      diagnostics_->processed(watch.ms());
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "failed to process cloud: %s", e.what());
      diagnostics_->dropped(e.what());
    }
  }

  bool enabled_ = true;
  GroundConfig cfg_;
  std::vector<uint8_t> mask_;  // reused between sweeps; only this nodelet's callback touches it
  GroundSegmenter segmenter_;  // its working memory, likewise
  GroundHeightGrid grid_;      // likewise
  float grid_resolution_ = 1.0f, grid_max_range_ = 120.0f;
  static constexpr int kDefaultGridStride = 3;
  int grid_stride_ = kDefaultGridStride;
  std::unique_ptr<dynamic_reconfigure::Server<GroundRemovalConfig>> reconfigure_;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  ros::Subscriber sub_;
  ros::Publisher pub_ground_, pub_nonground_, pub_grid_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::GroundRemovalNodelet, nodelet::Nodelet)
