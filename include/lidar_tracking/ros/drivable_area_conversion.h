/**
 * @file drivable_area_conversion.h
 * @brief A DrivableArea from a nav_msgs/OccupancyGrid (the ROI stage's and the tracker's map).
 */
#pragma once

#include <nav_msgs/OccupancyGrid.h>

#include <memory>
#include <string>

#include "lidar_tracking/core/drivable_area.h"

namespace lidar_tracking
{
/**
 * @brief The drivable area of @p grid (DrivableArea::set with @p margin_m and
 * @p free_threshold); @p frame gets the grid's frame without a leading '/'. Null, with @p error
 * naming the problem, when the grid is malformed.
 */
std::shared_ptr<const DrivableArea> drivableAreaFromGrid(const nav_msgs::OccupancyGrid& grid, float margin_m,
                                                         int free_threshold, std::string& frame, std::string& error);
}  // namespace lidar_tracking
