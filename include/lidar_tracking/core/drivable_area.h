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
/**
 * @brief An occupancy grid read from a map_server-style map file: a YAML file with `image`
 * (relative to the YAML file's folder), `resolution` (m per cell), `origin` [x, y, yaw] (pose
 * of the lower-left pixel's corner), `negate`, `occupied_thresh` and `free_thresh`, and the
 * image it names (any format OpenCV reads; colour is converted to grey).
 *
 * Cells follow map_server's trinary interpretation: occupancy p = (255 - grey) / 255 (or
 * grey / 255 when `negate` is 1); p > occupied_thresh -> 100, p < free_thresh -> 0 (free),
 * otherwise -1 (unknown). Row 0 of the grid is the image's bottom row. With DrivableArea's
 * default free_threshold (50), only the free cells are drivable.
 */
struct MapFile
{
  uint32_t width = 0, height = 0;
  float resolution = 0.0f;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  std::vector<int8_t> cells;  ///< row-major, width * height, as OccupancyGrid data
};

/// Reads @p yaml_path and its image into @p out; false with @p error naming the problem.
bool loadMapFile(const std::string& yaml_path, MapFile& out, std::string& error);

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
  /// True when map-frame point (x, y) lies on the map at all (any cell).
  bool covers(double x, double y) const;
  /**
   * @brief The share of an x-y box's footprint (map frame: centre (@p x, @p y), heading @p yaw,
   * @p length x @p width) that lies on drivable (or margin) cells, sampled on a grid of half a
   * cell's pitch; the samples off the map do not count. Negative when no sample is on the map.
   */
  double drivableFraction(double x, double y, double yaw, double length, double width) const;

  /**
   * @brief Keeps the points of @p in that are drivable once moved into the map frame by
   * @p sensor_to_map. Writes them to @p out (header copied).
   */
  void filter(const Cloud& in, const Eigen::Isometry3d& sensor_to_map, Cloud& out) const;

private:
  /// Row-major index of the cell holding map-frame point (x, y); -1 off the map.
  long cellIndex(double x, double y) const;

  uint32_t width_ = 0, height_ = 0;
  float resolution_ = 1.0f;
  Eigen::Isometry3d map_to_grid_ = Eigen::Isometry3d::Identity();
  std::vector<uint8_t> mask_;
};
}  // namespace lidar_tracking
