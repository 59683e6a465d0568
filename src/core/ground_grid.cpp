#include "lidar_tracking/core/ground_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace lidar_tracking
{
float GroundHeightGrid::heightNear(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float radius) const
{
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (empty() || !(resolution > 0.0f))
    return nan;
  // Cells whose centre lies within the box grown by radius.
  const auto first = [&](float v, float origin) { return static_cast<int>(std::ceil((v - origin) / resolution - 0.5f)); };
  const auto last = [&](float v, float origin) { return static_cast<int>(std::floor((v - origin) / resolution - 0.5f)); };
  const int x0 = std::max(0, first(lo.x() - radius, origin_x)), x1 = std::min(width - 1, last(hi.x() + radius, origin_x));
  const int y0 = std::max(0, first(lo.y() - radius, origin_y)), y1 = std::min(height - 1, last(hi.y() + radius, origin_y));
  thread_local std::vector<float> found;
  found.clear();
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix)
    {
      const float h = z[static_cast<std::size_t>(iy) * width + ix];
      if (!std::isnan(h))
        found.push_back(h);
    }
  if (found.empty())
    return nan;
  const auto mid = found.begin() + found.size() / 2;
  std::nth_element(found.begin(), mid, found.end());
  if (found.size() % 2)
    return *mid;
  return 0.5f * (*mid + *std::max_element(found.begin(), mid));
}

void buildGroundGrid(const Cloud& cloud, const std::vector<uint8_t>& is_ground, float resolution, float max_range,
                     GroundHeightGrid& grid)
{
  if (!(resolution > 0.0f) || !(max_range > 0.0f))
    throw std::invalid_argument("ground grid: resolution and max_range must be > 0");
  if (is_ground.size() != cloud.size())
    throw std::invalid_argument("ground grid: mask and cloud differ in size");
  grid.resolution = resolution;
  // The points the grid holds: ground, finite, within max_range in x and y.
  const auto counted = [&](std::size_t i) {
    const auto& p = cloud.points[i];
    return is_ground[i] && std::fabs(p.x) <= max_range && std::fabs(p.y) <= max_range && std::isfinite(p.z);
  };
  float lo_x = std::numeric_limits<float>::max(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  const std::size_t n = cloud.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!counted(i))
      continue;
    const auto& p = cloud.points[i];
    lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x);
    lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
  }
  if (lo_x > hi_x)
  {
    grid.width = grid.height = 0;
    grid.z.clear();
    return;
  }
  // Cells aligned to multiples of the resolution, so that a cell is the same from sweep to sweep.
  grid.origin_x = std::floor(lo_x / resolution) * resolution;
  grid.origin_y = std::floor(lo_y / resolution) * resolution;
  grid.width = static_cast<int>((hi_x - grid.origin_x) / resolution) + 1;
  grid.height = static_cast<int>((hi_y - grid.origin_y) / resolution) + 1;
  const std::size_t cells = static_cast<std::size_t>(grid.width) * grid.height;
  thread_local std::vector<uint32_t> count;
  count.assign(cells, 0);
  grid.z.assign(cells, 0.0f);
  const float inv = 1.0f / resolution;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!counted(i))
      continue;
    const auto& p = cloud.points[i];
    const int ix = std::min(grid.width - 1, static_cast<int>((p.x - grid.origin_x) * inv));
    const int iy = std::min(grid.height - 1, static_cast<int>((p.y - grid.origin_y) * inv));
    const std::size_t c = static_cast<std::size_t>(iy) * grid.width + ix;
    grid.z[c] += p.z;
    ++count[c];
  }
  for (std::size_t c = 0; c < cells; ++c)
    grid.z[c] = count[c] ? grid.z[c] / static_cast<float>(count[c]) : std::numeric_limits<float>::quiet_NaN();
}
}  // namespace lidar_tracking
