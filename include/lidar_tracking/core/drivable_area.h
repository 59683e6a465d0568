/**
 * @file drivable_area.h
 * @brief A drivable-area grid (as in nav_msgs/OccupancyGrid) and the ROI test against it.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
class DrivableArea
{
public:
  /**
   * @param cells row-major, width * height, as OccupancyGrid data: 0..free_threshold = drivable,
   *        anything else (occupied or -1 unknown) = not drivable.
   * @param origin pose of cell (0, 0)'s corner in the map frame.
   * @param margin_m cells within this distance of a drivable cell also count as drivable.
   */
  bool set(uint32_t width, uint32_t height, float resolution, const Eigen::Isometry3d& origin,
           const std::vector<int8_t>& cells, float margin_m, int free_threshold, std::string& error);

  bool empty() const { return width_ == 0; }
  /// True when map-frame point (x, y) lies on a drivable (or margin) cell.
  bool drivable(double x, double y) const;

  /**
   * @brief Keeps the points of @p in that are drivable once moved into the map frame by
   * @p sensor_to_map. Writes them to @p out (header copied).
   */
  void filter(const Cloud& in, const Eigen::Isometry3d& sensor_to_map, Cloud& out) const;

private:
  uint32_t width_ = 0, height_ = 0;
  float resolution_ = 1.0f;
  Eigen::Isometry3d map_to_grid_ = Eigen::Isometry3d::Identity();
  std::vector<uint8_t> mask_;
};
}  // namespace lidar_tracking
