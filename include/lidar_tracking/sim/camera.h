/**
 * @file camera.h
 * @brief Level pinhole camera rendered by ray casting the same world as the lidar.
 *
 * With no pitch or roll every image column is a vertical plane through the optical centre, so
 * the camera reuses the lidar's column caster: one terrain march per column.
 */
#pragma once

#include <opencv2/core.hpp>

#include "lidar_tracking/sim/lidar.h"
#include "lidar_tracking/sim/world.h"

namespace lidar_tracking
{
namespace sim
{
/// @brief Intrinsics and mounting of the front camera.
struct CameraParams
{
  int width = 640, height = 240;
  double fx = 360, fy = 360, cx = 319.5, cy = 119.5;  ///< ~83 x 37 deg field of view
  double mount_x = 1.0, mount_y = 0.0, mount_z = 1.65; ///< base_link -> camera origin, m
  double max_range = 150.0;
};

/**
 * @brief Render the rgb8 image and the instance mask (CV_16UC1, object id or 0).
 * @param pose camera origin and heading (the optical axis) in the world
 */
void renderCamera(const CameraParams& params, const World& world, const std::vector<Shape>& shapes,
                  const SensorPose& pose, cv::Mat* rgb, cv::Mat* mask);
}  // namespace sim
}  // namespace lidar_tracking
