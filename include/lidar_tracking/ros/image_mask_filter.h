/**
 * @file image_mask_filter.h
 * @brief Keeps the lidar points that fall inside image instance masks or 2D detection boxes,
 * and the approximate-time matching of masks to sweeps.
 */
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstddef>
#include <vector>

#include "lidar_tracking/point_types.h"
#include "lidar_tracking/ros/camera_projection.h"

namespace lidar_tracking
{
/**
 * @brief Binary keep-mask (CV_8UC1, 255 = keep) from an instance image (CV_16UC1 or CV_8UC1,
 * each pixel an instance id, 0 = background), grown by @p dilation_px pixels in every direction
 * (a square neighbourhood), so that points just off a slightly too small mask survive.
 */
cv::Mat keepMaskFromInstances(const cv::Mat& instances, int dilation_px);

/**
 * @brief Binary keep-mask of image boxes, each grown by @p dilation_px. A box (x, y, width,
 * height) in pixel coordinates covers the pixels whose centre (integer coordinates, as in the
 * projection) lies in [x, x + width) x [y, y + height).
 */
cv::Mat keepMaskFromBoxes(int width, int height, const std::vector<cv::Rect2d>& boxes, int dilation_px);

/// One camera's view of a sweep: its model, the cloud-to-camera transform and its keep-mask.
struct CameraKeepMask
{
  CameraModel model;
  Eigen::Isometry3d camera_from_cloud = Eigen::Isometry3d::Identity();
  cv::Mat keep;  ///< CV_8UC1 of the model's size, non-zero = keep
};

/// What one filtering did.
struct MaskFilterStats
{
  std::size_t points_in = 0;
  std::size_t observed = 0;  ///< points that landed in at least one camera's image
  std::size_t kept = 0;
};

/**
 * @brief Keeps the points of @p in whose pixel is set in the keep-mask of any camera that sees
 * them. A point no camera sees (behind, outside every image) is kept only if @p keep_unobserved.
 */
void filterByMasks(const Cloud& in, const std::vector<CameraKeepMask>& cameras, bool keep_unobserved,
                   double min_depth, Cloud& out, MaskFilterStats* stats = nullptr);

/**
 * @brief Index of the stamp in @p stamps (seconds) nearest to @p t and at most @p tolerance
 * away, or -1. Ties go to the earlier entry.
 */
int nearestStamp(const std::vector<double>& stamps, double t, double tolerance);
}  // namespace lidar_tracking
