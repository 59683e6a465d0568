#include "lidar_tracking/core/ground_grid.h"
#include "lidar_tracking/core/floor_to_int.h"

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
                     GroundHeightGrid& grid, int stride)
{
  if (!(resolution > 0.0f) || !(max_range > 0.0f))
    throw std::invalid_argument("ground grid: resolution and max_range must be > 0");
  if (stride < 1)
    throw std::invalid_argument("ground grid: stride must be >= 1");
  if (is_ground.size() != cloud.size())
    throw std::invalid_argument("ground grid: mask and cloud differ in size");
  grid.resolution = resolution;
  // One pass over the sweep: the ground points within max_range (in x and y) are summed into a
  // scratch grid over the whole [-max_range, max_range] square, kept per thread, and the
  // occupied cells' bounding rectangle is noted; the grid is that rectangle. Cells are aligned to
  // multiples of the resolution, so that a cell is the same from sweep to sweep.
  const float inv = 1.0f / resolution;
  const int half = static_cast<int>(std::ceil(max_range * inv)) + 1;
  const int full = 2 * half;
  struct Sum
  {
    float z;
    uint32_t n;
  };
  // All zero between calls: only the rectangle used is cleared afterwards.
  thread_local std::vector<Sum> sum;
  const std::size_t scratch = static_cast<std::size_t>(full) * full;
  if (sum.size() != scratch)
    sum.assign(scratch, Sum{ 0.0f, 0 });
  int x_lo = full, x_hi = -1, y_lo = full, y_hi = -1;
  const std::size_t n = cloud.size(), step = static_cast<std::size_t>(stride);
  for (std::size_t i = 0; i < n; i += step)
  {
    if (!is_ground[i])
      continue;
    const auto& p = cloud.points[i];
    if (!(std::fabs(p.x) <= max_range && std::fabs(p.y) <= max_range && std::isfinite(p.z)))
      continue;
    const int ix = floorToInt(p.x * inv) + half, iy = floorToInt(p.y * inv) + half;
    Sum& c = sum[static_cast<std::size_t>(iy) * full + ix];
    c.z += p.z;
    ++c.n;
    x_lo = std::min(x_lo, ix), x_hi = std::max(x_hi, ix);
    y_lo = std::min(y_lo, iy), y_hi = std::max(y_hi, iy);
  }
  if (x_hi < 0)
  {
    grid.width = grid.height = 0;
    grid.z.clear();
    return;
  }
  grid.origin_x = static_cast<float>(x_lo - half) * resolution;
  grid.origin_y = static_cast<float>(y_lo - half) * resolution;
  grid.width = x_hi - x_lo + 1;
  grid.height = y_hi - y_lo + 1;
  grid.z.resize(static_cast<std::size_t>(grid.width) * grid.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int iy = 0; iy < grid.height; ++iy)
  {
    Sum* row = &sum[static_cast<std::size_t>(iy + y_lo) * full + x_lo];
    float* out = &grid.z[static_cast<std::size_t>(iy) * grid.width];
    for (int ix = 0; ix < grid.width; ++ix)
      out[ix] = row[ix].n ? row[ix].z / static_cast<float>(row[ix].n) : nan;
    std::fill(row, row + grid.width, Sum{ 0.0f, 0 });
  }
}
}  // namespace lidar_tracking
