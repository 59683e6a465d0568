// zone_pca ground segmentation: local ground planes over a concentric zone model.
//
// Why local planes: one plane through a whole sweep cannot follow a crowned road, a ramp or a
// hill, and its inlier band either eats low objects or leaves ground behind. Bins of a polar
// grid are small enough to be planar, and bins grow with range so that far bins still hold
// points. Each bin's plane must be upright, flat and continuous in height with the ground found
// closer to the sensor in the same direction; the continuity test is what rejects car roofs,
// bonnets and tables, which are upright and flat but float above the surrounding ground.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "lidar_tracking/core/ground_segmentation.h"

namespace lidar_tracking
{
namespace
{
constexpr int kAngularCells = 360;
constexpr float kTwoPi = 6.283185307179586f;

/// atan2 in [0, 2pi) with about 1e-4 rad error: bins are degrees wide, std::atan2 is slow.
float fastAngle(float y, float x)
{
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (mx == 0.0f)
    return 0.0f;
  const float a = mn / mx, s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  if (ay > ax)
    r = 1.57079637f - r;
  if (x < 0)
    r = 3.14159274f - r;
  if (y < 0)
    r = kTwoPi - r;
  return r >= kTwoPi ? 0.0f : r;
}

/// Last accepted ground height per direction (1 deg cells): height and the range it was seen at.
struct GroundReference
{
  float height[kAngularCells];
  float range[kAngularCells];

  explicit GroundReference(float sensor_height)
  {
    std::fill(height, height + kAngularCells, -sensor_height);
    std::fill(range, range + kAngularCells, 0.0f);
  }

  /// Mean height and range over the cells in [a0, a1).
  void lookup(float a0, float a1, float& h, float& r) const
  {
    int c0 = static_cast<int>(a0 * kAngularCells / kTwoPi), c1 = static_cast<int>(std::ceil(a1 * kAngularCells / kTwoPi));
    c1 = std::max(c1, c0 + 1);
    float sh = 0, sr = 0;
    for (int c = c0; c < c1; ++c)
    {
      sh += height[c % kAngularCells];
      sr += range[c % kAngularCells];
    }
    h = sh / static_cast<float>(c1 - c0);
    r = sr / static_cast<float>(c1 - c0);
  }

  void store(float a0, float a1, float h, float r)
  {
    int c0 = static_cast<int>(a0 * kAngularCells / kTwoPi), c1 = static_cast<int>(std::ceil(a1 * kAngularCells / kTwoPi));
    c1 = std::max(c1, c0 + 1);
    for (int c = c0; c < c1; ++c)
    {
      height[c % kAngularCells] = h;
      range[c % kAngularCells] = r;
    }
  }
};

struct PlaneFit
{
  Eigen::Vector3f normal{ 0, 0, 1 };
  Eigen::Vector3f mean{ 0, 0, 0 };
  float flatness = 0;  // smallest eigenvalue of the scatter (m^2)
};

/// One bin's points, stored contiguously (structure of arrays) for the repeated plane passes.
struct BinView
{
  const float* x;
  const float* y;
  const float* z;
  int n;
};

/// PCA plane through the points of @p bin for which use(x, y, z) holds. Sums are taken
/// relative to the bin's first point, so float accumulation keeps its precision far out.
template <typename Pred>
bool fitPlane(const BinView& bin, Pred use, PlaneFit& fit)
{
  const float ox = bin.x[0], oy = bin.y[0], oz = bin.z[0];
  float sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  int n = 0;
  for (int k = 0; k < bin.n; ++k)
  {
    if (!use(bin.x[k], bin.y[k], bin.z[k]))
      continue;
    const float x = bin.x[k] - ox, y = bin.y[k] - oy, z = bin.z[k] - oz;
    sx += x, sy += y, sz += z;
    sxx += x * x, sxy += x * y, sxz += x * z, syy += y * y, syz += y * z, szz += z * z;
    ++n;
  }
  if (n < 3)
    return false;
  const double inv = 1.0 / n;
  const Eigen::Vector3d m(sx * inv, sy * inv, sz * inv);
  Eigen::Matrix3d cov;
  cov << sxx * inv - m.x() * m.x(), sxy * inv - m.x() * m.y(), sxz * inv - m.x() * m.z(),  //
      sxy * inv - m.x() * m.y(), syy * inv - m.y() * m.y(), syz * inv - m.y() * m.z(),     //
      sxz * inv - m.x() * m.z(), syz * inv - m.y() * m.z(), szz * inv - m.z() * m.z();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  Eigen::Vector3d normal = es.eigenvectors().col(0);
  if (normal.z() < 0)
    normal = -normal;
  fit.normal = normal.cast<float>();
  fit.mean = Eigen::Vector3f(static_cast<float>(m.x()) + ox, static_cast<float>(m.y()) + oy, static_cast<float>(m.z()) + oz);
  fit.flatness = static_cast<float>(std::max(0.0, es.eigenvalues()(0)));
  return true;
}
}  // namespace

void segmentZonePca(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground)
{
  const std::size_t n = cloud.points.size();
  const std::size_t zones = cfg.zone_rings.size();
  // Bin layout: zone z, ring k, sector s -> offset[z] + k * sectors[z] + s.
  std::vector<int> offset(zones + 1, 0);
  for (std::size_t z = 0; z < zones; ++z)
    offset[z + 1] = offset[z] + cfg.zone_rings[z] * cfg.zone_sectors[z];
  const float lo = std::max(cfg.min_range, cfg.zone_edges.front()), hi = std::min(cfg.max_range, cfg.zone_edges.back());

  // Counting sort of the point indices into bins.
  std::vector<int> bin_of(n, -1);
  std::vector<int> count(offset[zones] + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = cloud.points[i];
    const float r = std::sqrt(p.x * p.x + p.y * p.y);
    if (r < lo || r >= hi)
      continue;
    std::size_t z = 0;
    while (z + 1 < zones && r >= cfg.zone_edges[z + 1])
      ++z;
    const float ring_w = (cfg.zone_edges[z + 1] - cfg.zone_edges[z]) / cfg.zone_rings[z];
    const int ring = std::min(cfg.zone_rings[z] - 1, static_cast<int>((r - cfg.zone_edges[z]) / ring_w));
    const int sector = std::min(cfg.zone_sectors[z] - 1,
                                static_cast<int>(fastAngle(p.y, p.x) * cfg.zone_sectors[z] / kTwoPi));
    bin_of[i] = offset[z] + ring * cfg.zone_sectors[z] + sector;
    ++count[bin_of[i] + 1];
  }
  std::partial_sum(count.begin(), count.end(), count.begin());
  std::vector<int> order(count.back());
  std::vector<float> bx(order.size()), by(order.size()), bz(order.size());
  {
    std::vector<int> fill(count.begin(), count.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (bin_of[i] >= 0)
      {
        const int k = fill[bin_of[i]]++;
        order[k] = static_cast<int>(i);
        bx[k] = cloud.points[i].x;
        by[k] = cloud.points[i].y;
        bz[k] = cloud.points[i].z;
      }
  }

  GroundReference reference(cfg.sensor_height);
  std::vector<float> zs;
  for (std::size_t z = 0; z < zones; ++z)
  {
    const float ring_w = (cfg.zone_edges[z + 1] - cfg.zone_edges[z]) / cfg.zone_rings[z];
    const float sector_w = kTwoPi / cfg.zone_sectors[z];
    for (int k = 0; k < cfg.zone_rings[z]; ++k)
    {
      const float r_mid = cfg.zone_edges[z] + (k + 0.5f) * ring_w;
      for (int s = 0; s < cfg.zone_sectors[z]; ++s)
      {
        const int b = offset[z] + k * cfg.zone_sectors[z] + s;
        const BinView bin{ bx.data() + count[b], by.data() + count[b], bz.data() + count[b], count[b + 1] - count[b] };
        const int* idx = order.data() + count[b];
        const float a0 = s * sector_w, a1 = (s + 1) * sector_w;
        float ref_h, ref_r;
        reference.lookup(a0, a1, ref_h, ref_r);
        const float allowance = cfg.max_step + cfg.max_slope * std::max(0.0f, r_mid - ref_r - ring_w);
        if (bin.n == 0)
          continue;
        if (bin.n < cfg.min_bin_points)
        {
          // Too few points for a plane: judge them by the ground nearby.
          for (int k = 0; k < bin.n; ++k)
            if (bin.z[k] < ref_h + cfg.plane_distance)
              is_ground[idx[k]] = 1;
          continue;
        }
        // Seeds: the points near the mean of the lowest few.
        zs.assign(bin.z, bin.z + bin.n);
        const std::size_t nlow = std::min<std::size_t>(cfg.seed_points, zs.size());
        std::nth_element(zs.begin(), zs.begin() + (nlow - 1), zs.end());
        float low_mean = 0;
        for (std::size_t j = 0; j < nlow; ++j)
          low_mean += zs[j];
        low_mean /= static_cast<float>(nlow);
        const float seed_top = low_mean + cfg.seed_margin;
        PlaneFit fit;
        bool ok = fitPlane(bin, [seed_top](float, float, float z) { return z < seed_top; }, fit);
        for (int it = 1; ok && it < cfg.plane_iterations; ++it)
        {
          const PlaneFit prev = fit;
          const float d = -prev.normal.dot(prev.mean), nx = prev.normal.x(), ny = prev.normal.y(), nz = prev.normal.z();
          const float band = cfg.plane_distance;
          ok = fitPlane(bin, [=](float x, float y, float z) { return std::fabs(nx * x + ny * y + nz * z + d) < band; },
                        fit);
          if (!ok)
            fit = prev, ok = true;
        }
        // Plane height at the bin centre along the bin's middle direction.
        const float am = 0.5f * (a0 + a1);
        const Eigen::Vector3f centre(r_mid * std::cos(am), r_mid * std::sin(am), 0.0f);
        const float h_centre =
            fit.mean.z() - (fit.normal.x() * (centre.x() - fit.mean.x()) + fit.normal.y() * (centre.y() - fit.mean.y())) /
                               std::max(fit.normal.z(), 1e-3f);
        const bool upright = fit.normal.z() >= cfg.min_normal_z;
        const bool continuous = std::fabs(fit.mean.z() - ref_h) <= allowance;
        const bool flat = fit.flatness <= cfg.max_flatness;
        if (ok && upright && continuous && flat)
        {
          const float d = -fit.normal.dot(fit.mean), nx = fit.normal.x(), ny = fit.normal.y(), nz = fit.normal.z();
          for (int k = 0; k < bin.n; ++k)
            if (nx * bin.x[k] + ny * bin.y[k] + nz * bin.z[k] + d < cfg.plane_distance)
              is_ground[idx[k]] = 1;
          reference.store(a0, a1, h_centre, r_mid);
        }
        else if (r_mid - ref_r < 3.0f * ring_w + cfg.max_step / std::max(cfg.max_slope, 1e-3f))
        {
          // No ground plane here (a wall, a car filling the bin): the ground under it continues
          // the ground found just before, so only points at that height are ground.
          for (int k = 0; k < bin.n; ++k)
            if (bin.z[k] < ref_h + cfg.plane_distance)
              is_ground[idx[k]] = 1;
        }
      }
    }
  }
}
}  // namespace lidar_tracking
