/**
 * @file cloud_conversion.h
 * @brief Validating conversion of sensor_msgs/PointCloud2 into the pipeline's point cloud.
 *
 * Every malformed input is reported by name instead of crashing: a cloud from a foreign driver
 * or a damaged bag must never take the nodelet manager down.
 */
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <string>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
/// What the conversion found. `ok == false` means the cloud was rejected and `error` says why.
struct ConversionReport
{
  bool ok = false;
  std::string error;            ///< why the cloud was rejected (empty when ok)
  std::size_t points_in = 0;    ///< width * height of the message
  std::size_t points_out = 0;   ///< points kept
  std::size_t non_finite = 0;   ///< points dropped for NaN/Inf coordinates
  bool has_intensity = false;   ///< an intensity field was present
  bool has_ring = false;        ///< a ring field was present (else ring = kRingUnknown)
  bool has_label = false;       ///< a label field was present (else label = 0)
};

/**
 * @brief Checks the layout of @p msg and converts it into @p out (unorganised, height 1).
 *
 * Required: fields x, y, z of type FLOAT32 or FLOAT64, little-endian data, point_step and
 * row_step large enough for the fields, and data holding height * row_step bytes. Optional:
 * `intensity` (or `i`, `reflectance`; any numeric type), `ring` (any integer type) and `label`
 * (any integer type). Points with a NaN or Inf coordinate are dropped and counted.
 * A cloud with zero points is valid and yields an empty cloud.
 *
 * @return report.ok; on failure @p out is left empty.
 */
ConversionReport fromPointCloud2(const sensor_msgs::PointCloud2& msg, Cloud& out);

/// Builds a PointCloud2 with fields x y z intensity (float32), ring (uint16), label (uint32).
void toPointCloud2(const Cloud& cloud, sensor_msgs::PointCloud2& msg);
}  // namespace lidar_tracking
