/**
 * @file ground_segmentation.h
 * @brief Splits a sweep into ground and non-ground points.
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
enum class GroundMethod
{
  PlaneRansac  ///< the original design: one RANSAC plane through the low points
};

/// Parses "plane_ransac"; returns false for an unknown name.
bool parseGroundMethod(const std::string& name, GroundMethod& out);

struct GroundConfig
{
  GroundMethod method = GroundMethod::PlaneRansac;
  float sensor_height = 1.73f;        ///< sensor above the ground under it (m)
  // plane_ransac
  float candidate_height = 1.5f;      ///< only points lower than this above the ground are fitted (m)
  float distance_threshold = 0.2f;    ///< inlier distance to the plane (m)
  int iterations = 100;               ///< RANSAC hypotheses
  float max_slope_deg = 15.0f;        ///< reject planes tilted more than this from horizontal
  uint32_t seed = 1;                  ///< RANSAC random seed (deterministic output)
};

/// Returns the first problem with @p cfg as a sentence, or an empty string when it is valid.
std::string validate(const GroundConfig& cfg);

/**
 * @brief Marks every point of @p cloud as ground (1) or not (0) in @p is_ground.
 * The cloud is in the sensor frame, z up.
 */
void segmentGround(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground);

/// Copies the points of @p in into @p ground / @p nonground by the mask (headers copied).
void splitByMask(const Cloud& in, const std::vector<uint8_t>& is_ground, Cloud& ground, Cloud& nonground);
}  // namespace lidar_tracking
