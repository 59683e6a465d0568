/**
 * @file ground_grid.h
 * @brief Heights of the local ground on a regular x-y grid, from a segmented sweep.
 *
 * The ground stage knows where the ground is; the box fitting needs it to measure an object's
 * height from the ground it stands on rather than from its lowest lidar return (a far car seen
 * through two rings of its body is 0.4 m "tall" by its points, 1.0 m above the road).
 */
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
/// Mean ground height per cell; cell (ix, iy) spans [origin + i * resolution, + resolution).
struct GroundHeightGrid
{
  float origin_x = 0.0f, origin_y = 0.0f;
  float resolution = 1.0f;
  int width = 0, height = 0;  ///< cells along x and along y
  std::vector<float> z;       ///< row-major (iy * width + ix); NaN: no ground point in the cell

  bool empty() const { return width <= 0 || height <= 0; }

  /**
   * @brief The local ground height around the x-y box [@p lo, @p hi]: the median of the cells'
   * heights within @p radius of the box (cells whose centre lies inside the grown box), NaN when
   * none of them holds ground. The ground under an object is hidden by it; the cells around it
   * are not, and the median ignores a kerb or a sidewalk on one side.
   */
  float heightNear(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float radius) const;
};

/**
 * @brief Fills @p grid with the mean height of the ground points (@p is_ground non-zero) of
 * @p cloud per @p resolution cell, over the ground points' extent within @p max_range (m, in x
 * and y) of the cloud's origin. Only every @p stride-th point of the cloud is looked at (a mean
 * height needs few points; a sweep's neighbouring points are neighbours along a ring). @p grid's
 * storage is reused. Throws std::invalid_argument for a non-positive resolution, max_range or
 * stride, or a mask of another size than the cloud.
 */
void buildGroundGrid(const Cloud& cloud, const std::vector<uint8_t>& is_ground, float resolution, float max_range,
                     GroundHeightGrid& grid, int stride = 1);
}  // namespace lidar_tracking
