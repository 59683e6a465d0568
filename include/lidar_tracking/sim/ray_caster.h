/**
 * @file ray_caster.h
 * @brief Exact nearest-hit casting of vertical fans of rays ("columns") into a World.
 *
 * A spinning lidar's beams at one azimuth, and a level pinhole camera's pixels in one image
 * column, all lie in one vertical plane through the sensor. A column is cast in two passes:
 * (1) the shapes in the column's azimuth bucket are crossed with the plane once (spans, sorted
 * by distance) and each ray takes the nearest span it hits; (2) the terrain profile along the
 * plane is marched once, outward, and since a steeper-down ray crosses the ground first the
 * rays are resolved in slope order in that single pass. Crossings are refined by linear
 * interpolation, or by bisection where the profile steps (curb faces).
 */
#pragma once

#include <vector>

#include "lidar_tracking/sim/shapes.h"
#include "lidar_tracking/sim/world.h"

namespace lidar_tracking
{
namespace sim
{
/// @brief Casts columns of rays from one sensor origin into a fixed set of shapes + terrain.
class ColumnCaster
{
public:
  /**
   * @param terrain  ground to cast against
   * @param shapes   world shapes at the sensor's instant (kept by reference)
   * @param ox, oy   sensor origin (horizontal)
   * @param max_dist shapes farther than this (horizontally) are ignored
   */
  ColumnCaster(const Terrain& terrain, const std::vector<Shape>& shapes, double ox, double oy,
               double max_dist);

  /**
   * @brief Cast n rays sharing the horizontal direction (dx, dy) from height oz.
   * @param slopes tan(elevation) of each ray, ascending
   * @param t_max  horizontal distance limit of each ray (range limit)
   * @param hits   out: n hits (t = inf where nothing is hit within t_max)
   */
  void cast(double oz, double dx, double dy, const double* slopes, const double* t_max, int n,
            RayHit* hits);

  /// @brief Number of azimuth buckets (exposed for tests).
  static constexpr int kBuckets = 1024;

private:
  void marchTerrain(double oz, double dx, double dy, const double* slopes, const double* limits,
                    int n, RayHit* hits);

  const Terrain& terrain_;
  const std::vector<Shape>& shapes_;
  double ox_, oy_;
  std::vector<std::vector<uint32_t>> buckets_;
  std::vector<Span> spans_;         // scratch, reused per column
  std::vector<double> limits_, suffix_;  // scratch
};
}  // namespace sim
}  // namespace lidar_tracking
