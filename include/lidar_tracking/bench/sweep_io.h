/**
 * @file sweep_io.h
 * @brief Reading KITTI Velodyne sweeps and writing .npy arrays, for `make bench`.
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
namespace bench
{
/**
 * @brief The folder holding the sweeps of @p data: `data/velodyne/<seq>/` (KITTI tracking
 * layout), else `data/velodyne/`, else @p data itself when it holds *.bin files. Empty string
 * (and @p error set) when none of them has any .bin file.
 */
std::string resolveSweepDir(const std::string& data, const std::string& seq, std::string& error);

/// The *.bin files of @p dir, sorted by name (KITTI names sort by frame).
std::vector<std::string> listSweeps(const std::string& dir);

/**
 * @brief Ring index of every point of @p cloud from its point order, as
 * scripts/lidar_tracking_eval/kitti.py's rings_from_order gives the KITTI bags: a KITTI .bin
 * lists the lasers one after another, each sweeping one full turn of azimuth, so a new ring
 * starts where the unwrapped azimuth has completed a further turn since the first point.
 */
void assignRingsFromOrder(Cloud& cloud);

/**
 * @brief Reads one KITTI .bin sweep (float32 x, y, z, reflectance per point) into @p cloud
 * (intensity = reflectance, ring from the point order as assignRingsFromOrder gives it, the
 * same rings as the KITTI bags carry, label = 0). False with @p error naming the file when it
 * cannot be read or its size is not a multiple of 16 bytes (truncated).
 */
bool loadKittiBin(const std::string& path, Cloud& cloud, std::string& error);

/// Writes a C-order float32 array of shape (rows, cols) as a NumPy .npy (format 1.0) file.
bool writeNpyFloat32(const std::string& path, const std::vector<float>& data, std::size_t rows, std::size_t cols);

/// Writes a 1-D int64 array as a NumPy .npy (format 1.0) file.
bool writeNpyInt64(const std::string& path, const std::vector<int64_t>& data);
}  // namespace bench
}  // namespace lidar_tracking
