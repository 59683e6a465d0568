/**
 * @file camera_projection.h
 * @brief Lidar-to-image projection with a calibrated pinhole camera (OpenCV model, distortion
 * included) and the drawing of the camera overlay: points coloured by depth, 3D boxes with id
 * and speed.
 *
 * Frames: "camera" is the optical frame of sensor_msgs/CameraInfo (z forward, x right, y down).
 * Pixel coordinates follow OpenCV: integer coordinates are pixel centres, so a point lands on
 * pixel (round(u), round(v)).
 */
#pragma once

#include <sensor_msgs/CameraInfo.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
/// @brief Intrinsics of one camera, from its CameraInfo.
class CameraModel
{
public:
  /**
   * @brief Takes K, D and the image size of @p info (the raw image's model: image_raw + K + D).
   * Distortion models: `plumb_bob`, `rational_polynomial` (any D length OpenCV accepts), or an
   * empty model / all-zero D for none.
   * @return false with @p error set for a zero image size, a singular K or an unknown model.
   */
  bool fromCameraInfo(const sensor_msgs::CameraInfo& info, std::string* error);

  /// Pinhole camera without distortion (tests, simulator-like cameras).
  void setPinhole(int width, int height, double fx, double fy, double cx, double cy);
  /// Sets distortion coefficients in OpenCV order (k1 k2 p1 p2 [k3 [k4 k5 k6]]).
  void setDistortion(const std::vector<double>& coefficients);

  int width() const { return width_; }
  int height() const { return height_; }
  bool valid() const { return width_ > 0 && height_ > 0; }

  /**
   * @brief Projects camera-frame points. A point is culled (false in @p visible) when it lies
   * closer than @p min_depth along the optical axis (behind the camera), so far off axis that
   * the radial distortion polynomial has turned back (strong distortion would otherwise fold it
   * into the image; without distortion the limit is about 87 degrees), or, when
   * @p inside_image_only, when its pixel is outside the image.
   */
  void project(const std::vector<cv::Point3d>& camera_points, double min_depth, std::vector<cv::Point2d>& pixels,
               std::vector<bool>& visible, bool inside_image_only = true) const;

  /// One point; false when culled.
  bool project(const Eigen::Vector3d& camera_point, double min_depth, cv::Point2d& pixel,
               bool inside_image_only = true) const;

private:
  void updateBounds();

  static constexpr double kMaxRadius = 20.0;  ///< tan of ~87 degrees
  int width_ = 0, height_ = 0;
  cv::Matx33d K_ = cv::Matx33d::eye();
  std::vector<double> D_;
  double max_radius_ = kMaxRadius;  ///< largest x/z, y/z radius before the distortion folds
};

/// A lidar point that landed in the image.
struct ProjectedPoint
{
  cv::Point2d pixel;
  float depth = 0.f;   ///< along the optical axis (m)
  uint32_t index = 0;  ///< index in the input cloud
};

/// Projects every point of @p cloud (in its own frame) into the camera; culled points are left out.
std::vector<ProjectedPoint> projectCloud(const CameraModel& model, const Eigen::Isometry3d& camera_from_cloud,
                                         const Cloud& cloud, double min_depth);

/// @brief BGR colour of a depth: red at @p near, through yellow, green and cyan, to blue at @p far.
cv::Vec3b depthColour(double depth, double near, double far);

/// Draws the points as filled discs of @p radius pixels (0 = one pixel), far ones first.
void drawPoints(cv::Mat& bgr, std::vector<ProjectedPoint> points, double near, double far, int radius);

/// @brief One 3D box to draw: centre pose in the camera frame, size and its caption.
struct OverlayBox
{
  Eigen::Isometry3d camera_from_box = Eigen::Isometry3d::Identity();  ///< box centre and axes
  Eigen::Vector3d size = Eigen::Vector3d::Zero();                     ///< length (x), width (y), height (z)
  uint32_t id = 0;
  double speed = 0.0;  ///< m/s, shown in the caption
};

/**
 * @brief The box's 12 edges as image polylines: each edge is clipped to the part in front of
 * @p min_depth and sampled, so that distortion bends it as the camera does.
 * @return empty when no part of the box is in front of the camera.
 */
std::vector<std::vector<cv::Point2d>> projectBoxEdges(const CameraModel& model, const OverlayBox& box, double min_depth);

/**
 * @brief The image rectangle the box covers: bounds of its clipped, projected edges, clipped to
 * the image. @return false when the box does not reach into the image.
 */
bool boxImageRect(const CameraModel& model, const OverlayBox& box, double min_depth, cv::Rect2d& rect);

/**
 * @brief Draws the box edges in the colour of its id, with "#id speed m/s" above it when the box
 * is at least @p caption_min_height pixels tall in the image (far boxes stay uncaptioned, so
 * captions do not pile up at the horizon). @return false when the box is not visible.
 */
bool drawBox(cv::Mat& bgr, const CameraModel& model, const OverlayBox& box, double min_depth,
             double caption_min_height = 0.0);
/// A camera's calibration as its camera_info topic last gave it (both camera nodelets keep one).
struct CameraCalibration
{
  CameraModel model;
  bool have_model = false;  ///< the last camera_info was usable
  std::string info_frame;   ///< frame of the last usable camera_info

  /// Takes @p info; on an unusable one returns false with @p error set and has no model until
  /// a usable one arrives.
  bool update(const sensor_msgs::CameraInfo& info, std::string* error)
  {
    have_model = model.fromCameraInfo(info, error);
    if (have_model)
      info_frame = info.header.frame_id;
    return have_model;
  }
};
}  // namespace lidar_tracking
