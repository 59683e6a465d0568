#include "lidar_tracking/bench/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace lidar_tracking
{
namespace bench
{
double quantile(std::vector<double> samples, double q)
{
  if (samples.empty())
    return std::numeric_limits<double>::quiet_NaN();
  std::sort(samples.begin(), samples.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(samples.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, samples.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return samples[lo] + frac * (samples[hi] - samples[lo]);
}

Summary summarize(const std::vector<double>& samples)
{
  Summary s;
  s.n = samples.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (samples.empty())
  {
    s.median = s.p95 = s.mean = s.min = s.max = nan;
    return s;
  }
  s.median = quantile(samples, 0.5);
  s.p95 = quantile(samples, 0.95);
  s.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / static_cast<double>(samples.size());
  const auto mm = std::minmax_element(samples.begin(), samples.end());
  s.min = *mm.first;
  s.max = *mm.second;
  return s;
}
}  // namespace bench
}  // namespace lidar_tracking
