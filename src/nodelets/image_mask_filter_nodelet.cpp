/**
 * ImageMaskFilterNodelet: keeps only the points of a sweep that fall inside the instance masks
 * (sensor_msgs/Image, each pixel an instance id, 0 = background) or the 2D boxes of an external
 * detector, grown by dilation_px so that a detector's slightly too tight mask loses little.
 * Masks are matched to the sweep by nearest stamp within sync_tolerance (approximate time, one
 * mask per camera); a sweep waits up to mask_timeout wall seconds for its masks and transforms.
 * Points move into each camera through tf2 at the mask's stamp (via fixed_frame across the
 * stamp difference). A sweep no mask matches passes through untouched or is dropped, by
 * parameter; points no camera sees are dropped unless keep_unobserved.
 */
#include <cv_bridge/cv_bridge.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <pcl_ros/point_cloud.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include <deque>
#include <memory>

#include "lidar_tracking/DetectedObjectArray.h"
#include "lidar_tracking/nodelets/camera_list.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"
#include "lidar_tracking/ros/image_mask_filter.h"

namespace lidar_tracking
{
class ImageMaskFilterNodelet : public nodelet::Nodelet
{
private:
  /// One received mask or box set, its keep-mask built on first use.
  struct Mask
  {
    ros::Time stamp;
    std::string frame;
    sensor_msgs::ImageConstPtr image;        // source "mask"
    DetectedObjectArrayConstPtr boxes;       // source "boxes"
    cv::Mat keep;
  };

  struct Camera : CameraCalibration
  {
    CameraTopics topics;
    ros::Subscriber mask_sub, info_sub;
    std::deque<Mask> masks;
  };

  struct PendingCloud
  {
    CloudConstPtr cloud;
    ros::WallTime arrival;
  };

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::vector<std::string> errors;
    const auto list = readCameraList(pnh, "cameras", "camera_front", errors);
    for (const auto& e : errors)
      NODELET_ERROR("%s", e.c_str());
    pnh.param("source", source_, std::string("mask"));
    if (source_ != "mask" && source_ != "boxes")
    {
      NODELET_ERROR("source '%s' is unknown (mask, boxes); using mask", source_.c_str());
      source_ = "mask";
    }
    fixed_frame_ = paramFrame(pnh, "fixed_frame", "odom");
    pnh.param("sync_tolerance", sync_tolerance_, 0.05);
    pnh.param("mask_timeout", mask_timeout_, 0.3);
    pnh.param("dilation_px", dilation_px_, 4);
    pnh.param("pass_through_without_mask", pass_through_without_mask_, true);
    pnh.param("keep_unobserved", keep_unobserved_, false);
    pnh.param("min_depth", min_depth_, 0.5);
    int queue = 10;
    pnh.param("queue_size", queue, queue);
    if (!(sync_tolerance_ >= 0) || !(mask_timeout_ >= 0) || dilation_px_ < 0 || dilation_px_ > 200 ||
        !(min_depth_ > 0) || queue < 1)
    {
      NODELET_ERROR("invalid mask filter parameters (sync_tolerance, mask_timeout >= 0, 0 <= dilation_px <= 200, "
                    "min_depth > 0, queue_size >= 1); using defaults");
      sync_tolerance_ = 0.05, mask_timeout_ = 0.3, dilation_px_ = 4, min_depth_ = 0.5, queue = 10;
    }
    queue_ = static_cast<std::size_t>(queue);
    diagnostics_ = std::make_unique<StageDiagnostics>(nh, pnh, getName());
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    pub_ = nh.advertise<Cloud>("points_masked", queue);
    if (list.empty())
      NODELET_ERROR("no usable camera in 'cameras': every sweep is handled as one without a mask");
    for (const auto& topics : list)
    {
      auto cam = std::make_unique<Camera>();
      cam->topics = topics;
      Camera* c = cam.get();
      cam->info_sub = nh.subscribe<sensor_msgs::CameraInfo>(
          topics.camera_info, 2, [this, c](const sensor_msgs::CameraInfoConstPtr& m) { infoCallback(*c, m); });
      if (source_ == "mask")
        cam->mask_sub = nh.subscribe<sensor_msgs::Image>(topics.mask, queue, [this, c](const sensor_msgs::ImageConstPtr& m) {
          addMask(*c, Mask{ m->header.stamp, m->header.frame_id, m, nullptr, cv::Mat() });
        });
      else
        cam->mask_sub = nh.subscribe<DetectedObjectArray>(topics.boxes, queue, [this, c](const DetectedObjectArrayConstPtr& m) {
          addMask(*c, Mask{ m->header.stamp, m->header.frame_id, nullptr, m, cv::Mat() });
        });
      NODELET_INFO("camera '%s': %s %s + %s", topics.name.c_str(), source_.c_str(),
                   cam->mask_sub.getTopic().c_str(), cam->info_sub.getTopic().c_str());
      cameras_.push_back(std::move(cam));
    }
    cloud_sub_ = nh.subscribe<Cloud>("points_in", queue, &ImageMaskFilterNodelet::cloudCallback, this);
    timer_ = nh.createWallTimer(ros::WallDuration(0.01), [this](const ros::WallTimerEvent&) { drain(); });
  }

  void infoCallback(Camera& cam, const sensor_msgs::CameraInfoConstPtr& info)
  {
    std::string error;
    if (!cam.update(*info, &error))
      NODELET_ERROR_THROTTLE(5.0, "camera '%s': unusable camera_info: %s", cam.topics.name.c_str(), error.c_str());
  }

  void addMask(Camera& cam, Mask mask)
  {
    if (!cam.masks.empty() && mask.stamp < cam.masks.back().stamp)
    {
      NODELET_WARN("camera '%s': mask stamp went back in time: forgetting the older masks", cam.topics.name.c_str());
      cam.masks.clear();
    }
    cam.masks.push_back(std::move(mask));
    while (cam.masks.size() > queue_)
      cam.masks.pop_front();
    drain();
  }

  void cloudCallback(const CloudConstPtr& cloud)
  {
    if (pending_.size() >= queue_)
    {
      NODELET_WARN_THROTTLE(5.0, "sweeps arrive faster than their masks: the oldest goes on without waiting");
      pending_.front().arrival = ros::WallTime();  // times out now
      drain();
    }
    pending_.push_back(PendingCloud{ cloud, ros::WallTime::now() });
    drain();
  }

  static std::string frameOf(const std::string& frame)
  {
    return (!frame.empty() && frame[0] == '/') ? frame.substr(1) : frame;
  }

  bool transform(const std::string& camera_frame, const ros::Time& mask_stamp, const std::string& cloud_frame,
                 const ros::Time& cloud_stamp, Eigen::Isometry3d& out) const
  {
    try
    {
      geometry_msgs::TransformStamped tf;
      if (fixed_frame_.empty())
      {
        if (!tf_buffer_->canTransform(camera_frame, cloud_frame, mask_stamp))
          return false;
        tf = tf_buffer_->lookupTransform(camera_frame, cloud_frame, mask_stamp);
      }
      else
      {
        if (!tf_buffer_->canTransform(camera_frame, mask_stamp, cloud_frame, cloud_stamp, fixed_frame_))
          return false;
        tf = tf_buffer_->lookupTransform(camera_frame, mask_stamp, cloud_frame, cloud_stamp, fixed_frame_);
      }
      out = tf2::transformToEigen(tf);
      return true;
    }
    catch (const std::exception&)
    {
      return false;
    }
  }

  /// The keep-mask of @p mask for @p cam, built once; empty when the mask is unusable.
  const cv::Mat& keepMask(const Camera& cam, Mask& mask)
  {
    if (!mask.keep.empty())
      return mask.keep;
    if (mask.image)
    {
      cv_bridge::CvImageConstPtr ids;
      try
      {
        ids = cv_bridge::toCvShare(mask.image);
      }
      catch (const std::exception& e)
      {
        NODELET_ERROR_THROTTLE(5.0, "camera '%s': cannot read the mask: %s", cam.topics.name.c_str(), e.what());
        return mask.keep;
      }
      if (ids->image.channels() != 1 || (ids->image.depth() != CV_8U && ids->image.depth() != CV_16U))
        NODELET_ERROR_THROTTLE(5.0, "camera '%s': mask encoding '%s' is not an 8 or 16 bit instance image",
                               cam.topics.name.c_str(), mask.image->encoding.c_str());
      else if (ids->image.cols != cam.model.width() || ids->image.rows != cam.model.height())
        NODELET_ERROR_THROTTLE(5.0, "camera '%s': mask is %dx%d but camera_info says %dx%d", cam.topics.name.c_str(),
                               ids->image.cols, ids->image.rows, cam.model.width(), cam.model.height());
      else
        mask.keep = keepMaskFromInstances(ids->image, dilation_px_);
      return mask.keep;
    }
    // 2D boxes: pose.position.x / y = top-left corner, dimensions.x / y = width / height (pixels).
    std::vector<cv::Rect2d> rects;
    for (const auto& o : mask.boxes->objects)
      rects.emplace_back(o.pose.position.x, o.pose.position.y, o.dimensions.x, o.dimensions.y);
    mask.keep = keepMaskFromBoxes(cam.model.width(), cam.model.height(), rects, dilation_px_);
    return mask.keep;
  }

  void drain()
  {
    while (!pending_.empty())
    {
      const PendingCloud& p = pending_.front();
      const bool timed_out = (ros::WallTime::now() - p.arrival).toSec() >= mask_timeout_;
      const ros::Time stamp = pcl_conversions::fromPCL(p.cloud->header.stamp);
      const std::string cloud_frame = frameOf(p.cloud->header.frame_id);
      std::vector<CameraKeepMask> views;
      bool complete = true;
      for (auto& cam : cameras_)
      {
        std::vector<double> stamps;
        bool final = false;
        for (const auto& m : cam->masks)
        {
          stamps.push_back(m.stamp.toSec());
          final = final || stamps.back() > stamp.toSec() + sync_tolerance_;
        }
        const int i = nearestStamp(stamps, stamp.toSec(), sync_tolerance_);
        if (i < 0 || !cam->have_model)
        {
          complete = complete && final && cam->have_model;
          continue;
        }
        Mask& mask = cam->masks[i];
        CameraKeepMask view;
        const std::string camera_frame = frameOf(mask.frame.empty() ? cam->info_frame : mask.frame);
        if (!transform(camera_frame, mask.stamp, cloud_frame, stamp, view.camera_from_cloud))
        {
          complete = false;
          continue;
        }
        view.model = cam->model;
        view.keep = keepMask(*cam, mask);
        if (!view.keep.empty())
          views.push_back(view);
      }
      if (!complete && !timed_out)
        return;  // keep order: later sweeps wait behind this one
      const CloudConstPtr cloud = p.cloud;
      pending_.pop_front();
      process(cloud, views);
    }
  }

  void process(const CloudConstPtr& cloud, const std::vector<CameraKeepMask>& views)
  {
    diagnostics_->tick();
    if (views.empty())
    {
      if (!pass_through_without_mask_)
      {
        NODELET_WARN_THROTTLE(5.0, "no mask within %.3f s of the sweep at %.3f (or no camera_info / transform): sweep dropped",
                              sync_tolerance_, pcl_conversions::fromPCL(cloud->header.stamp).toSec());
        diagnostics_->dropped("no mask");
        return;
      }
      NODELET_WARN_THROTTLE(10.0, "no mask within %.3f s of the sweep at %.3f (or no camera_info / transform): passed through unfiltered",
                            sync_tolerance_, pcl_conversions::fromPCL(cloud->header.stamp).toSec());
      pub_.publish(cloud);  // the very same object: nothing changed
      diagnostics_->processed(0.0);
      return;
    }
    const Stopwatch watch;
    CloudPtr out(new Cloud);
    MaskFilterStats stats;
    filterByMasks(*cloud, views, keep_unobserved_, min_depth_, *out, &stats);
    NODELET_DEBUG_THROTTLE(5.0, "%zu points in, %zu seen by a camera, %zu kept", stats.points_in, stats.observed, stats.kept);
    pub_.publish(CloudConstPtr(out));
    diagnostics_->processed(watch.ms());
  }

  std::vector<std::unique_ptr<Camera>> cameras_;
  std::string source_ = "mask", fixed_frame_;
  double sync_tolerance_ = 0.05, mask_timeout_ = 0.3, min_depth_ = 0.5;
  int dilation_px_ = 4;
  bool pass_through_without_mask_ = true, keep_unobserved_ = false;
  std::size_t queue_ = 10;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber cloud_sub_;
  ros::Publisher pub_;
  ros::WallTimer timer_;
  std::deque<PendingCloud> pending_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::ImageMaskFilterNodelet, nodelet::Nodelet)
