/**
 * @file lidar.h
 * @brief Spinning multi-beam lidar model (HDL-64E-like and Argoverse-like presets).
 *
 * A sweep is treated as instantaneous at its stamp: every ray is cast from the sensor pose at
 * that instant into the world frozen at that instant, so there is no rolling-shutter skew to
 * undo and the ground-truth boxes at the stamp contain the object points exactly.
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lidar_tracking/sim/rng.h"
#include "lidar_tracking/sim/world.h"

namespace lidar_tracking
{
namespace sim
{
/// @brief One laser block: its beams share an origin.
struct LidarHead
{
  double z_offset = 0;               ///< height of the head's origin in the lidar frame, m
  std::vector<double> elevations_deg;///< beam elevations; ring = ring_offset + rank by elevation
  int ring_offset = 0;
};

/// @brief Lidar parameters.
struct LidarParams
{
  std::string name = "hdl64";
  std::vector<LidarHead> heads;
  double mount_height = 1.73;        ///< base_link (on the ground) to the lidar frame, m
  double azimuth_step_deg = 0.1728;  ///< per-column step
  double rate_hz = 10.0;
  double min_range = 0.9, max_range = 120.0;  ///< m
  double range_noise = 0.02;         ///< sigma of the range error, m
  double dropout = 0.005;            ///< probability that a return is lost
  double noise_fraction = 0.0003;    ///< probability that a ray gives a spurious return (label 0)
  double intensity_noise = 0.03;     ///< sigma added to the intensity
};

/// @brief Preset by name: "hdl64" or "argoverse". Throws std::invalid_argument otherwise.
LidarParams lidarPreset(const std::string& name);

/// @brief One return in the lidar frame.
struct LidarPoint
{
  float x, y, z, intensity;
  uint16_t ring;
  uint32_t label;
};

/// @brief Pose of a sensor in the world: position and heading (sensors are level).
struct SensorPose
{
  double x = 0, y = 0, z = 0, yaw = 0;
};

/**
 * @brief Simulate one sweep.
 * @param shapes world shapes at the sweep's instant (World::shapesAt)
 * @param pose   lidar frame pose in the world
 * @param rng    noise source (advanced deterministically)
 */
void simulateSweep(const LidarParams& params, const World& world, const std::vector<Shape>& shapes,
                   const SensorPose& pose, Rng& rng, std::vector<LidarPoint>* points);
}  // namespace sim
}  // namespace lidar_tracking
