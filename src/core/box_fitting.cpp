#include "lidar_tracking/core/box_fitting.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace lidar_tracking
{
namespace
{
/// Points strictly inside the polygon of a cloud's extreme points in eight directions (the
/// Akl-Toussaint heuristic) cannot be hull vertices; dropping them first leaves the hull exactly
/// as it was while the sort below sees a fraction of the points. Margin 1 mm: a point that close
/// to the polygon's edge is kept, so float rounding in the chain cannot make the result differ.
void dropInterior(std::vector<Eigen::Vector2f>& pts)
{
  if (pts.size() < 32)
    return;
  // Extremes in the directions 0, 45, ..., 315 degrees, counter-clockwise around the hull.
  const auto scores = [](const Eigen::Vector2f& p, float* out) {
    out[0] = p.x(), out[1] = p.x() + p.y(), out[2] = p.y(), out[3] = p.y() - p.x();
    for (int d = 4; d < 8; ++d)
      out[d] = -out[d - 4];
  };
  std::size_t ext[8] = { 0, 0, 0, 0, 0, 0, 0, 0 };
  float best[8], s[8];
  scores(pts[0], best);
  for (std::size_t i = 1; i < pts.size(); ++i)
  {
    scores(pts[i], s);
    for (int d = 0; d < 8; ++d)
      if (s[d] > best[d])
        best[d] = s[d], ext[d] = i;
  }
  // The polygon, relative to its first vertex, in double; edges of zero length skipped.
  const Eigen::Vector2d o = pts[ext[0]].cast<double>();
  Eigen::Vector2d v[8];
  int m = 0;
  for (int d = 0; d < 8; ++d)
  {
    const Eigen::Vector2d q = pts[ext[d]].cast<double>() - o;
    if (m == 0 || (q - v[m - 1]).norm() > 1e-6)
      v[m++] = q;
  }
  while (m > 1 && (v[m - 1] - v[0]).norm() <= 1e-6)
    --m;
  if (m < 3)
    return;
  Eigen::Vector2d edge[8], normal[8];
  double offset[8];
  for (int k = 0; k < m; ++k)
  {
    edge[k] = v[(k + 1) % m] - v[k];
    normal[k] = Eigen::Vector2d(-edge[k].y(), edge[k].x()) / edge[k].norm();  // points inwards
    offset[k] = normal[k].dot(v[k]) + 1e-3;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    const Eigen::Vector2d q = pts[i].cast<double>() - o;
    bool inside = true;
    for (int k = 0; k < m && inside; ++k)
      inside = normal[k].dot(q) > offset[k];
    if (!inside)
      pts[kept++] = pts[i];
  }
  pts.resize(kept);
}

}  // namespace

namespace detail
{
std::vector<Eigen::Vector2f> convexHull(std::vector<Eigen::Vector2f> pts, bool drop_interior)
{
  if (drop_interior)
    dropInterior(pts);
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3)
    return pts;
  auto cross = [](const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2f> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0)
      --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i)
  {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0)
      --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}
}  // namespace detail

namespace
{
/// The headings of the search and their sines and cosines, for one step (computed once per step:
/// the search is the same for every box of a sweep).
struct HeadingTable
{
  float step = -1.0f;
  std::vector<float> theta, cos, sin;
};

const HeadingTable& headingTable(float step)
{
  thread_local HeadingTable table;
  if (table.step != step)
  {
    table.step = step;
    table.theta.clear(), table.cos.clear(), table.sin.clear();
    for (float theta = 0.0f; theta < static_cast<float>(M_PI_2) - 1e-6f; theta += step)
    {
      table.theta.push_back(theta);
      table.cos.push_back(std::cos(theta));
      table.sin.push_back(std::sin(theta));
    }
  }
  return table;
}
}  // namespace

namespace detail
{
// Eight lanes at a time with GCC vector types: AVX where the CPU has it (a clone chosen at load
// time), two SSE halves otherwise; the lanes, and so the sum, are the same either way.
__attribute__((target_clones("avx2", "default")))
float closenessScore(const float* x, const float* y, std::size_t n, float c, float s, float min1, float max1,
                     float min2, float max2)
{
  typedef float v8f __attribute__((vector_size(32)));
  const auto term = [&](float px, float py) {
    const float a = c * px + s * py, b = c * py - s * px;
    const float d = std::min(std::min(max1 - a, a - min1), std::min(max2 - b, b - min2));
    return 1.0f / std::max(d, 0.05f);
  };
  v8f acc = {};
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8)
  {
    v8f px, py;
    std::memcpy(&px, x + i, sizeof(px));
    std::memcpy(&py, y + i, sizeof(py));
    const v8f a = c * px + s * py, b = c * py - s * px;
    const v8f d1 = max1 - a, d2 = a - min1, d3 = max2 - b, d4 = b - min2;
    const v8f m12 = d1 < d2 ? d1 : d2, m34 = d3 < d4 ? d3 : d4;
    v8f d = m12 < m34 ? m12 : m34;
    d = d > 0.05f ? d : 0.05f;
    acc += 1.0f / d;
  }
  float sum = 0.0f;
  for (int l = 0; l < 8; ++l)
    sum += acc[l];
  for (; i < n; ++i)
    sum += term(x[i], y[i]);
  return sum;
}
}  // namespace detail

FittedBox fitBox(const Cloud& cloud, const std::vector<int>& indices, float angle_step_deg)
{
  FittedBox box;
  box.num_points = static_cast<uint32_t>(indices.size());
  if (indices.empty())
    return box;
  std::vector<Eigen::Vector2f> bev;
  bev.reserve(indices.size());
  float min_z = std::numeric_limits<float>::max(), max_z = -min_z;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (int i : indices)
  {
    const auto& p = cloud.points[i];
    bev.emplace_back(p.x, p.y);
    min_z = std::min(min_z, p.z);
    max_z = std::max(max_z, p.z);
    sum += p.getVector3fMap();
  }
  box.centroid = sum / static_cast<float>(indices.size());
  box.min_z = min_z;
  box.footprint = detail::convexHull(bev);
  // The extreme points of the hull carry the rectangle's extent, so the extent at each heading
  // is taken over the hull only. The closeness score needs the points themselves, but a strided
  // subsample of a few hundred judges a wall of thousands just as well (KITTI eval unchanged).
  constexpr std::size_t kMaxScorePoints = 256;
  const std::size_t stride = std::max<std::size_t>(1, bev.size() / kMaxScorePoints);
  const std::vector<Eigen::Vector2f>& extent_pts = box.footprint.size() >= 3 ? box.footprint : bev;
  std::vector<float> ex(extent_pts.size()), ey(extent_pts.size());
  for (std::size_t k = 0; k < extent_pts.size(); ++k)
    ex[k] = extent_pts[k].x(), ey[k] = extent_pts[k].y();
  const std::size_t samples = (bev.size() + stride - 1) / stride;
  std::vector<float> sx(samples), sy(samples);
  for (std::size_t k = 0; k < samples; ++k)
    sx[k] = bev[k * stride].x(), sy[k] = bev[k * stride].y();
  // An exhaustive search at angle_step_deg: a coarse-to-fine search was measured to pick worse
  // headings on KITTI (speed RMSE 0.41 -> 0.58 m/s through the tracker).
  const float step = std::max(0.1f, angle_step_deg) * static_cast<float>(M_PI) / 180.0f;
  const HeadingTable& headings = headingTable(step);
  float best_score = -1.0f, best_theta = 0.0f;
  for (std::size_t h = 0; h < headings.theta.size(); ++h)
  {
    const float c = headings.cos[h], s = headings.sin[h];
    float min1 = std::numeric_limits<float>::max(), max1 = -min1, min2 = min1, max2 = -min1;
    for (std::size_t k = 0; k < ex.size(); ++k)
    {
      const float a = c * ex[k] + s * ey[k], b = c * ey[k] - s * ex[k];
      min1 = std::min(min1, a), max1 = std::max(max1, a);
      min2 = std::min(min2, b), max2 = std::max(max2, b);
    }
    const float score = detail::closenessScore(sx.data(), sy.data(), samples, c, s, min1, max1, min2, max2);
    if (score > best_score)
      best_score = score, best_theta = headings.theta[h];
  }
  const float c = std::cos(best_theta), s = std::sin(best_theta);
  float min1 = std::numeric_limits<float>::max(), max1 = -min1, min2 = min1, max2 = -min1;
  for (const auto& q : bev)
  {
    const float a = c * q.x() + s * q.y(), b = -s * q.x() + c * q.y();
    min1 = std::min(min1, a);
    max1 = std::max(max1, a);
    min2 = std::min(min2, b);
    max2 = std::max(max2, b);
  }
  // Extent of the base (points in the lowest kBaseBand) along each axis of the box.
  float base_lo1 = std::numeric_limits<float>::max(), base_hi1 = -base_lo1, base_lo2 = base_lo1, base_hi2 = -base_lo1;
  for (std::size_t k = 0; k < bev.size(); ++k)
    if (cloud.points[indices[k]].z < min_z + kBaseBand)
    {
      const float a = c * bev[k].x() + s * bev[k].y(), b = -s * bev[k].x() + c * bev[k].y();
      base_lo1 = std::min(base_lo1, a), base_hi1 = std::max(base_hi1, a);
      base_lo2 = std::min(base_lo2, b), base_hi2 = std::max(base_hi2, b);
    }
  const float mid1 = 0.5f * (min1 + max1), mid2 = 0.5f * (min2 + max2);
  float length = max1 - min1, width = max2 - min2, yaw = best_theta;
  float base_length = base_hi1 - base_lo1;
  if (width > length)
  {
    std::swap(length, width);
    yaw += static_cast<float>(M_PI_2);
    base_length = base_hi2 - base_lo2;
  }
  box.base_fraction = length > 1e-3f ? std::max(0.0f, base_length) / length : 1.0f;
  if (yaw > static_cast<float>(M_PI_2))
    yaw -= static_cast<float>(M_PI);
  box.yaw = yaw;
  box.dimensions = Eigen::Vector3f(length, width, max_z - min_z);
  box.center = Eigen::Vector3f(c * mid1 - s * mid2, s * mid1 + c * mid2, 0.5f * (min_z + max_z));
  return box;
}

uint8_t classify(const FittedBox& box, const ClassifierConfig& cfg, float& confidence)
{
  confidence = 0.5f;
  if (cfg.pedestrian.fits(box.dimensions))
    return kClassPedestrian;
  if (cfg.cyclist.fits(box.dimensions))
    return kClassCyclist;
  if (box.base_fraction >= cfg.vehicle_min_base_fraction)
  {
    if (cfg.car.fits(box.dimensions))
      return kClassCar;
    if (cfg.truck.fits(box.dimensions))
      return kClassTruck;
    if (cfg.bus.fits(box.dimensions))
      return kClassBus;
  }
  confidence = 0.0f;
  return kClassUnknown;
}
}  // namespace lidar_tracking
