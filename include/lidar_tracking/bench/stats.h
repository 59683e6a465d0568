/**
 * @file stats.h
 * @brief Order statistics of timing samples for `make bench`.
 */
#pragma once

#include <cstddef>
#include <vector>

namespace lidar_tracking
{
namespace bench
{
/// Median, 95th percentile and extremes of a sample; NaN everywhere when it is empty.
struct Summary
{
  std::size_t n = 0;
  double median, p95, mean, min, max;
};

/**
 * @brief The @p q quantile (0..1) with linear interpolation between order statistics (numpy's
 * default), so the numbers match what `numpy.percentile` prints for the same samples.
 */
double quantile(std::vector<double> samples, double q);

Summary summarize(const std::vector<double>& samples);
}  // namespace bench
}  // namespace lidar_tracking
