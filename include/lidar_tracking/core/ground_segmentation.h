/**
 * @file ground_segmentation.h
 * @brief Splits a sweep into ground and non-ground points.
 */
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
enum class GroundMethod
{
  PlaneRansac,  ///< the original design: one RANSAC plane through the low points
  ZonePca       ///< local planes over concentric zones of rings and sectors (default)
};

/// Parses "plane_ransac" or "zone_pca"; returns false for an unknown name.
bool parseGroundMethod(const std::string& name, GroundMethod& out);

struct GroundConfig
{
  GroundMethod method = GroundMethod::ZonePca;
  float sensor_height = 1.73f;        ///< sensor above the ground under it (m)
  // plane_ransac
  float candidate_height = 1.5f;      ///< only points lower than this above the ground are fitted (m)
  float distance_threshold = 0.2f;    ///< inlier distance to the plane (m)
  int iterations = 100;               ///< RANSAC hypotheses
  float max_slope_deg = 15.0f;        ///< reject planes tilted more than this from horizontal
  uint32_t seed = 1;                  ///< RANSAC random seed (deterministic output)

  // zone_pca: the sweep is cut into concentric zones, each into rings and sectors; every bin
  // gets a plane fitted by PCA to its lowest points, accepted when it is upright, flat enough
  // and continuous in height with the ground already found closer to the sensor.
  float min_range = 2.0f;                                   ///< points closer are left non-ground
  float max_range = 120.0f;                                 ///< points farther are left non-ground
  std::vector<float> zone_edges{ 2.0f, 9.0f, 22.0f, 45.0f, 120.0f };  ///< zone boundaries (m)
  std::vector<int> zone_rings{ 3, 5, 5, 4 };                ///< rings per zone
  std::vector<int> zone_sectors{ 24, 48, 72, 48 };          ///< sectors per zone
  int min_bin_points = 5;              ///< bins with fewer points borrow the neighbouring ground
  int seed_points = 20;                ///< lowest points averaged for the seed height
  float seed_margin = 0.3f;            ///< seeds: points up to this above the lowest-points mean (m)
  float plane_distance = 0.15f;        ///< points within this of a bin's plane are ground (m)
  int plane_iterations = 3;            ///< PCA refits per bin
  /// A bin with more points fits its seeds and planes to an evenly strided sample of about this
  /// many (every point is still labelled against the plane); 0 = fit to all points.
  int max_fit_points = 256;
  float min_normal_z = 0.85f;          ///< uprightness: plane normal's z component (about 32 deg)
  float max_step = 0.35f;              ///< height jump allowed between neighbouring ground bins (m)
  /// Ground rise per metre allowed across missing bins; also the steepest bin plane that counts
  /// as continuous when, extended back to the nearer ground, it meets it within the allowance.
  float max_slope = 0.25f;
  float max_flatness = 0.01f;          ///< smallest eigenvalue (m^2) above which a bin is rough
  /// A bin without a plane of its own (too few points, or a car or a wall filling it) takes as
  /// ground the points under the nearer ground's height; with follow_descent, where that ground
  /// was falling away (its plane's grade -5 % or steeper, and it lies at least descent_min_drop
  /// under the sensor's own ground), under that height continued down the grade (at most
  /// max_slope) to each point's range. Rising ground is not extrapolated.
  bool follow_descent = true;
  float descent_min_drop = 0.0f;  ///< follow_descent: how far under the sensor's ground (m)
};

/// Returns the first problem with @p cfg as a sentence, or an empty string when it is valid.
std::string validate(const GroundConfig& cfg);

/**
 * @brief Ground segmentation with working memory kept between sweeps.
 *
 * The zone_pca method needs a few per-point and per-bin buffers (bin index, points sorted by
 * bin, the bin layout of the configuration); keeping them in this object saves their
 * allocation and page faults on every sweep. One object per pipeline (a nodelet member): it is
 * not shared and not thread-safe. The result is the same as segmentGround()'s.
 */
class GroundSegmenter
{
public:
  GroundSegmenter();
  ~GroundSegmenter();
  GroundSegmenter(GroundSegmenter&&) noexcept;
  GroundSegmenter& operator=(GroundSegmenter&&) noexcept;

  /// Marks every point of @p cloud as ground (1) or not (0) in @p is_ground (sensor frame, z up).
  void segment(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground);

  struct Workspace;  ///< defined in ground_zone_pca.cpp

private:
  std::unique_ptr<Workspace> ws_;
};

/**
 * @brief Marks every point of @p cloud as ground (1) or not (0) in @p is_ground.
 * The cloud is in the sensor frame, z up. Same as a fresh GroundSegmenter's segment().
 */
void segmentGround(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground);

namespace detail
{
/// Mean of the @p k lowest values of @p z[0, n) (of all n when n <= k), exact; @p buf is
/// scratch space. zone_pca's seed height; declared here for its test.
float meanOfLowest(const float* z, int n, int k, std::vector<float>& buf);
}  // namespace detail

/// Copies the points of @p in into @p ground / @p nonground by the mask (headers copied).
void splitByMask(const Cloud& in, const std::vector<uint8_t>& is_ground, Cloud& ground, Cloud& nonground);

/// Copies only the non-ground points of @p in into @p nonground (header copied): the ground
/// stage's work when nobody subscribes to the ground cloud.
void extractNonGround(const Cloud& in, const std::vector<uint8_t>& is_ground, Cloud& nonground);
}  // namespace lidar_tracking
