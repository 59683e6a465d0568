/**
 * @file drivable_area_conversion.cpp
 * @brief See drivable_area_conversion.h.
 */
#include "lidar_tracking/ros/drivable_area_conversion.h"

#include <tf2_eigen/tf2_eigen.h>

namespace lidar_tracking
{
std::shared_ptr<const DrivableArea> drivableAreaFromGrid(const nav_msgs::OccupancyGrid& grid, float margin_m,
                                                         int free_threshold, std::string& frame, std::string& error)
{
  Eigen::Isometry3d origin;
  tf2::fromMsg(grid.info.origin, origin);
  auto area = std::make_shared<DrivableArea>();
  if (!area->set(grid.info.width, grid.info.height, grid.info.resolution, origin, grid.data, margin_m, free_threshold,
                 error))
    return nullptr;
  frame = grid.header.frame_id;
  if (!frame.empty() && frame[0] == '/')
    frame.erase(0, 1);
  return area;
}
}  // namespace lidar_tracking
