/**
 * @file prefilter.h
 * @brief Range limits, crop box, ego-vehicle removal and optional thinning of a sweep.
 */
#pragma once

#include <Eigen/Geometry>

#include <string>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
/// Axis-aligned box in the cloud's frame.
struct AxisBox
{
  float min_x = 0, min_y = 0, min_z = 0, max_x = 0, max_y = 0, max_z = 0;
  bool contains(float x, float y, float z) const
  {
    return x >= min_x && x <= max_x && y >= min_y && y <= max_y && z >= min_z && z <= max_z;
  }
};

/// How to thin the cloud. Off by default: downstream stages work at full resolution.
enum class Thinning
{
  None,     ///< keep every point
  Voxel,    ///< one point (the first) per voxel of `voxel_size`
  Uniform   ///< the original design's uniform 1/N down-sampling: every N-th point
};

/// Parses "none", "voxel" or "uniform"; returns false for anything else.
bool parseThinning(const std::string& name, Thinning& out);

struct PrefilterConfig
{
  float min_range = 1.0f;    ///< drop points closer than this to the sensor (m, horizontal)
  float max_range = 120.0f;  ///< drop points farther than this (m, horizontal)
  bool crop_enabled = false; ///< keep only points inside `crop`
  AxisBox crop{ -120, -120, -5, 120, 120, 5 };
  bool ego_enabled = true;   ///< drop the ego vehicle's own returns inside `ego`
  /// The ego box in the ego frame (base_link: on the ground under the vehicle, x forward). The
  /// default is the former sensor-frame box (z -2.0 .. 0.4 m) for a lidar 1.73 m above base_link.
  AxisBox ego{ -2.5f, -1.1f, -0.27f, 1.6f, 1.1f, 2.13f };
  /// Pose of the cloud's frame in the ego box's frame (the static base_link -> lidar
  /// transform): a point p of the cloud is tested as cloud_to_ego * p. Identity: the box is
  /// in the cloud's frame.
  Eigen::Isometry3f cloud_to_ego = Eigen::Isometry3f::Identity();
  Thinning thinning = Thinning::None;
  float voxel_size = 0.1f;   ///< m, for Thinning::Voxel
  int uniform_n = 10;        ///< keep every N-th point, for Thinning::Uniform
};

/// Returns the first problem with @p cfg as a sentence, or an empty string when it is valid.
std::string validate(const PrefilterConfig& cfg);

/// Applies @p cfg to @p in, writing the kept points to @p out (header copied, unorganised).
void prefilter(const Cloud& in, const PrefilterConfig& cfg, Cloud& out);
}  // namespace lidar_tracking
