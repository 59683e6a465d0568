/**
 * @file scenario_bag_writer.h
 * @brief Render a simulator preset into a rosbag (lidar, tf, odometry, ground truth, drivable
 * area, front camera), deterministically: same configuration, same bytes.
 */
#pragma once

#include <cstdint>
#include <string>

namespace lidar_tracking
{
/// @brief What to generate.
struct ScenarioConfig
{
  std::string preset = "urban_intersection";
  uint64_t seed = 0;
  double duration = 20.0;      ///< s of simulated time
  std::string lidar = "hdl64"; ///< "hdl64" or "argoverse"
  bool camera = true;          ///< render /camera_front/*
  double tf_rate = 50.0;       ///< Hz of /tf and /odom
  double grid_resolution = 0.5;///< m per cell of /map/drivable_area
  uint32_t start_sec = 1600000000;  ///< fixed stamp of t = 0 (no wall clock anywhere)
};

/// @brief Summary of one generated bag.
struct ScenarioStats
{
  int sweeps = 0;
  int images = 0;
  double mean_points = 0;  ///< per sweep
  double seconds = 0;      ///< wall time spent generating (not written to the bag)
};

/**
 * @brief Generate the scenario and write it to `path` (overwritten).
 * @throws std::invalid_argument on a bad configuration, rosbag::BagException on I/O errors.
 */
ScenarioStats writeScenarioBag(const ScenarioConfig& config, const std::string& path);
}  // namespace lidar_tracking
