/**
 * CameraOverlayNodelet: for every configured camera, draws the sweep's points (coloured by
 * depth) and the confirmed tracks' 3D boxes (with id and speed) onto the camera image and
 * publishes `<camera>/overlay` (bgr8). Intrinsics (distortion included) come from the camera's
 * CameraInfo, extrinsics from tf2 at the image's stamp; the cloud and the tracks matched to an
 * image (nearest stamp within sync_tolerance) are moved to the image's instant through
 * fixed_frame. An image waits up to wait_timeout wall seconds for its cloud, tracks and
 * transforms, then is drawn with what has come. Lazy: nothing is subscribed while no overlay
 * has a subscriber.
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

#include "lidar_tracking/TrackedObjectArray.h"
#include "lidar_tracking/nodelets/camera_list.h"
#include "lidar_tracking/nodelets/param_helpers.h"
#include "lidar_tracking/nodelets/stage_diagnostics.h"
#include "lidar_tracking/ros/camera_projection.h"
#include "lidar_tracking/ros/image_mask_filter.h"

namespace lidar_tracking
{
class CameraOverlayNodelet : public nodelet::Nodelet
{
private:
  struct PendingImage
  {
    sensor_msgs::ImageConstPtr image;
    ros::WallTime arrival;
  };

  struct Camera : CameraCalibration
  {
    CameraTopics topics;
    ros::Publisher pub;
    ros::Subscriber image_sub, info_sub;
    std::deque<PendingImage> pending;
  };

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    applyMemoryParam(pnh);
    std::vector<std::string> errors;
    const auto list = readCameraList(pnh, "cameras", "camera_front", errors);
    for (const auto& e : errors)
      NODELET_ERROR("%s", e.c_str());
    fixed_frame_ = paramFrame(pnh, "fixed_frame", "odom");
    pnh.param("sync_tolerance", sync_tolerance_, 0.05);
    pnh.param("wait_timeout", wait_timeout_, 0.3);
    pnh.param("min_depth", min_depth_, 0.5);
    pnh.param("colour_near", colour_near_, 2.0);
    pnh.param("colour_far", colour_far_, 60.0);
    pnh.param("point_radius", point_radius_, 0);
    pnh.param("caption_min_height", caption_min_height_, 15.0);
    pnh.param("draw_tracks", draw_tracks_, true);
    pnh.param("queue_size", queue_, 5);
    if (!(sync_tolerance_ >= 0) || !(wait_timeout_ >= 0) || !(min_depth_ > 0) || !(colour_far_ > colour_near_) ||
        point_radius_ < 0 || queue_ < 1)
    {
      NODELET_ERROR("invalid overlay parameters (sync_tolerance, wait_timeout >= 0, min_depth > 0, "
                    "colour_far > colour_near, point_radius >= 0, queue_size >= 1); using defaults");
      sync_tolerance_ = 0.05, wait_timeout_ = 0.3, min_depth_ = 0.5, colour_near_ = 2.0, colour_far_ = 60.0;
      point_radius_ = 0, queue_ = 5;
    }
    diagnostics_ = std::make_unique<StageDiagnostics>(nh, pnh, getName());
    if (list.empty())
      NODELET_ERROR("no usable camera in 'cameras': the overlay publishes nothing");
    const ros::SubscriberStatusCallback changed = [this](const ros::SingleSubscriberPublisher&) { updateSubscriptions(); };
    for (const auto& topics : list)
    {
      auto cam = std::make_unique<Camera>();
      cam->topics = topics;
      cam->pub = nh.advertise<sensor_msgs::Image>(topics.name + "/overlay", queue_, changed, changed);
      NODELET_INFO("camera '%s': %s + %s -> %s", topics.name.c_str(), nh.resolveName(topics.image).c_str(),
                   nh.resolveName(topics.camera_info).c_str(), cam->pub.getTopic().c_str());
      cameras_.push_back(std::move(cam));
    }
  }

  /// Subscribes the inputs while some overlay is watched, and lets go of them when none is.
  void updateSubscriptions()
  {
    ros::NodeHandle& nh = getNodeHandle();
    bool any = false;
    for (auto& cam : cameras_)
    {
      const bool watched = cam->pub.getNumSubscribers() > 0;
      any = any || watched;
      if (watched && !cam->image_sub)
      {
        Camera* c = cam.get();
        cam->info_sub = nh.subscribe<sensor_msgs::CameraInfo>(
            cam->topics.camera_info, 2, [this, c](const sensor_msgs::CameraInfoConstPtr& m) { infoCallback(*c, m); });
        cam->image_sub = nh.subscribe<sensor_msgs::Image>(
            cam->topics.image, queue_, [this, c](const sensor_msgs::ImageConstPtr& m) { imageCallback(*c, m); });
      }
      else if (!watched && cam->image_sub)
      {
        cam->image_sub.shutdown();
        cam->info_sub.shutdown();
        cam->pending.clear();
      }
    }
    if (any && !cloud_sub_)
    {
      if (!tf_buffer_)
      {
        tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
        tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
      }
      cloud_sub_ = nh.subscribe<Cloud>("points", queue_, [this](const CloudConstPtr& c) { remember(clouds_, c); });
      if (draw_tracks_)
        tracks_sub_ = nh.subscribe<TrackedObjectArray>("tracks", queue_,
                                                       [this](const TrackedObjectArrayConstPtr& t) { remember(tracks_, t); });
      timer_ = nh.createWallTimer(ros::WallDuration(0.01), [this](const ros::WallTimerEvent&) { drainAll(); });
    }
    else if (!any && cloud_sub_)
    {
      cloud_sub_.shutdown();
      tracks_sub_.shutdown();
      timer_.stop();
      clouds_.clear();
      tracks_.clear();
    }
  }

  template <typename Ptr>
  void remember(std::deque<Ptr>& history, const Ptr& msg)
  {
    history.push_back(msg);
    while (history.size() > static_cast<std::size_t>(queue_) + 5)
      history.pop_front();
    drainAll();
  }

  void infoCallback(Camera& cam, const sensor_msgs::CameraInfoConstPtr& info)
  {
    std::string error;
    if (!cam.update(*info, &error))
      NODELET_ERROR_THROTTLE(5.0, "camera '%s': unusable camera_info: %s", cam.topics.name.c_str(), error.c_str());
  }

  void imageCallback(Camera& cam, const sensor_msgs::ImageConstPtr& image)
  {
    if (cam.pub.getNumSubscribers() == 0)
      return;
    if (cam.pending.size() >= static_cast<std::size_t>(queue_))
    {
      NODELET_WARN_THROTTLE(5.0, "camera '%s': images arrive faster than their clouds; dropping the oldest",
                            cam.topics.name.c_str());
      diagnostics_->tick();
      diagnostics_->dropped("queue full");
      cam.pending.pop_front();
    }
    cam.pending.push_back(PendingImage{ image, ros::WallTime::now() });
    drain(cam);
  }

  void drainAll()
  {
    for (auto& cam : cameras_)
      drain(*cam);
  }

  static std::string frameOf(const std::string& frame)
  {
    return (!frame.empty() && frame[0] == '/') ? frame.substr(1) : frame;
  }

  /// Index of the message in @p history matched to @p stamp, or -1; @p final is true when no
  /// later message can match any more (a newer one beyond the tolerance has arrived).
  template <typename Ptr, typename StampOf>
  int match(const std::deque<Ptr>& history, const ros::Time& stamp, StampOf stamp_of, bool& final) const
  {
    std::vector<double> stamps;
    final = false;
    for (const auto& m : history)
    {
      stamps.push_back(stamp_of(m).toSec());
      if (stamps.back() > stamp.toSec() + sync_tolerance_)
        final = true;
    }
    const int i = nearestStamp(stamps, stamp.toSec(), sync_tolerance_);
    if (i >= 0)
      final = true;
    return i;
  }

  /// camera <- source transform taking data stamped @p source_stamp to the image's instant.
  bool transform(const std::string& camera_frame, const ros::Time& image_stamp, const std::string& source_frame,
                 const ros::Time& source_stamp, Eigen::Isometry3d& out, std::string* error) const
  {
    try
    {
      geometry_msgs::TransformStamped tf;
      if (fixed_frame_.empty())
      {
        if (!tf_buffer_->canTransform(camera_frame, source_frame, image_stamp, error))
          return false;
        tf = tf_buffer_->lookupTransform(camera_frame, source_frame, image_stamp);
      }
      else
      {
        if (!tf_buffer_->canTransform(camera_frame, image_stamp, source_frame, source_stamp, fixed_frame_, error))
          return false;
        tf = tf_buffer_->lookupTransform(camera_frame, image_stamp, source_frame, source_stamp, fixed_frame_);
      }
      out = tf2::transformToEigen(tf);
      return true;
    }
    catch (const std::exception& e)
    {
      if (error)
        *error = e.what();
      return false;
    }
  }

  void drain(Camera& cam)
  {
    while (!cam.pending.empty())
    {
      const PendingImage& p = cam.pending.front();
      const bool timed_out = (ros::WallTime::now() - p.arrival).toSec() >= wait_timeout_;
      const ros::Time stamp = p.image->header.stamp;
      const std::string camera_frame = frameOf(p.image->header.frame_id.empty() ? cam.info_frame : p.image->header.frame_id);

      bool cloud_final = false, tracks_final = !draw_tracks_;
      const int ci = match(clouds_, stamp, [](const CloudConstPtr& c) { return pcl_conversions::fromPCL(c->header.stamp); },
                           cloud_final);
      int ti = -1;
      if (draw_tracks_)
        ti = match(tracks_, stamp, [](const TrackedObjectArrayConstPtr& t) { return t->header.stamp; }, tracks_final);

      Eigen::Isometry3d camera_from_cloud, camera_from_tracks;
      std::string cloud_error, tracks_error;
      const bool cloud_tf = ci >= 0 && transform(camera_frame, stamp, frameOf(clouds_[ci]->header.frame_id),
                                                 pcl_conversions::fromPCL(clouds_[ci]->header.stamp), camera_from_cloud,
                                                 &cloud_error);
      const bool tracks_tf = ti >= 0 && transform(camera_frame, stamp, frameOf(tracks_[ti]->header.frame_id),
                                                  tracks_[ti]->header.stamp, camera_from_tracks, &tracks_error);
      const bool complete = cam.have_model && cloud_final && tracks_final && (ci < 0 || cloud_tf) && (ti < 0 || tracks_tf);
      if (!complete && !timed_out)
        return;  // keep order: later images wait behind this one
      const sensor_msgs::ImageConstPtr image = p.image;
      cam.pending.pop_front();
      if (!cam.have_model)
      {
        NODELET_ERROR_THROTTLE(5.0, "camera '%s': no valid camera_info on %s yet: image dropped", cam.topics.name.c_str(),
                               cam.info_sub.getTopic().c_str());
        diagnostics_->tick();
        diagnostics_->dropped("no camera_info");
        continue;
      }
      if (ci < 0)
        NODELET_WARN_THROTTLE(5.0, "camera '%s': no cloud within %.3f s of the image at %.3f", cam.topics.name.c_str(),
                              sync_tolerance_, stamp.toSec());
      else if (!cloud_tf)
        NODELET_WARN_THROTTLE(5.0, "camera '%s': no transform %s -> %s for the image at %.3f: points not drawn (%s)",
                              cam.topics.name.c_str(), clouds_[ci]->header.frame_id.c_str(), camera_frame.c_str(),
                              stamp.toSec(), cloud_error.c_str());
      if (ti >= 0 && !tracks_tf)
        NODELET_WARN_THROTTLE(5.0, "camera '%s': no transform %s -> %s for the image at %.3f: tracks not drawn (%s)",
                              cam.topics.name.c_str(), tracks_[ti]->header.frame_id.c_str(), camera_frame.c_str(),
                              stamp.toSec(), tracks_error.c_str());
      render(cam, image, cloud_tf ? clouds_[ci] : CloudConstPtr(), camera_from_cloud,
             tracks_tf ? tracks_[ti] : TrackedObjectArrayConstPtr(), camera_from_tracks);
    }
  }

  void render(Camera& cam, const sensor_msgs::ImageConstPtr& image, const CloudConstPtr& cloud,
              const Eigen::Isometry3d& camera_from_cloud, const TrackedObjectArrayConstPtr& tracks,
              const Eigen::Isometry3d& camera_from_tracks)
  {
    diagnostics_->tick();
    const Stopwatch watch;
    cv_bridge::CvImagePtr out;
    try
    {
      out = cv_bridge::toCvCopy(image, "bgr8");
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(5.0, "camera '%s': cannot convert a '%s' image to bgr8: %s", cam.topics.name.c_str(),
                             image->encoding.c_str(), e.what());
      diagnostics_->dropped("bad image encoding");
      return;
    }
    if (out->image.cols != cam.model.width() || out->image.rows != cam.model.height())
    {
      NODELET_ERROR_THROTTLE(5.0, "camera '%s': image is %dx%d but camera_info says %dx%d: image dropped",
                             cam.topics.name.c_str(), out->image.cols, out->image.rows, cam.model.width(),
                             cam.model.height());
      diagnostics_->dropped("image size differs from camera_info");
      return;
    }
    if (cloud)
      drawPoints(out->image, projectCloud(cam.model, camera_from_cloud, *cloud, min_depth_), colour_near_, colour_far_,
                 point_radius_);
    if (tracks)
      for (const auto& t : tracks->objects)
      {
        if (t.state == TrackedObject::STATE_TENTATIVE)
          continue;
        OverlayBox box;
        Eigen::Isometry3d pose;
        tf2::fromMsg(t.pose, pose);
        const auto& q = t.pose.orientation;
        if (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0)  // no orientation given: use the yaw
          pose.linear() = Eigen::AngleAxisd(t.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        box.camera_from_box = camera_from_tracks * pose;
        box.size = Eigen::Vector3d(t.dimensions.x, t.dimensions.y, t.dimensions.z);
        box.id = t.id;
        box.speed = std::hypot(t.velocity.x, t.velocity.y);
        drawBox(out->image, cam.model, box, min_depth_, caption_min_height_);
      }
    out->encoding = "bgr8";
    cam.pub.publish(out->toImageMsg());
    diagnostics_->processed(watch.ms());
  }

  std::vector<std::unique_ptr<Camera>> cameras_;
  std::string fixed_frame_;
  double sync_tolerance_ = 0.05, wait_timeout_ = 0.3, min_depth_ = 0.5, colour_near_ = 2.0, colour_far_ = 60.0;
  double caption_min_height_ = 15.0;
  int point_radius_ = 0, queue_ = 5;
  bool draw_tracks_ = true;
  std::unique_ptr<StageDiagnostics> diagnostics_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber cloud_sub_, tracks_sub_;
  ros::WallTimer timer_;
  std::deque<CloudConstPtr> clouds_;
  std::deque<TrackedObjectArrayConstPtr> tracks_;
};
}  // namespace lidar_tracking

PLUGINLIB_EXPORT_CLASS(lidar_tracking::CameraOverlayNodelet, nodelet::Nodelet)
