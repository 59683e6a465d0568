#include "lidar_tracking/sim/ray_caster.h"

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace sim
{
namespace
{
int bucketOf(double az)
{
  const double u = az / (2.0 * M_PI);
  int b = static_cast<int>(std::floor((u - std::floor(u)) * ColumnCaster::kBuckets));
  return std::min(std::max(b, 0), ColumnCaster::kBuckets - 1);
}
constexpr double kMarchStart = 0.3;   // m; nothing closer is sampled (the ego's own body)
constexpr double kStepMin = 0.05, kStepGrowth = 0.03, kStepMax = 1.0;
constexpr double kStepJump = 0.03;    // m: a height change this sharp in a tiny interval is a curb face
}  // namespace

ColumnCaster::ColumnCaster(const Terrain& terrain, const std::vector<Shape>& shapes, double ox, double oy,
                           double max_dist)
  : terrain_(terrain), shapes_(shapes), ox_(ox), oy_(oy), buckets_(kBuckets)
{
  const double bucket_width = 2.0 * M_PI / kBuckets;
  for (size_t i = 0; i < shapes.size(); ++i)
  {
    const Shape& s = shapes[i];
    const double d = std::hypot(s.cx - ox, s.cy - oy);
    if (d - s.radius > max_dist)
      continue;
    if (d <= s.radius * 1.0001 + 1e-6)
    {
      for (auto& b : buckets_)
        b.push_back(static_cast<uint32_t>(i));
      continue;
    }
    // Angular interval of the bounding circle, widened by one bucket against rounding.
    const double az = std::atan2(s.cy - oy, s.cx - ox);
    const double half = std::asin(s.radius / d) + bucket_width;
    const int n = std::min(kBuckets, static_cast<int>(std::ceil(2.0 * half / bucket_width)) + 1);
    const int b0 = bucketOf(az - half);
    for (int k = 0; k < n; ++k)
      buckets_[(b0 + k) % kBuckets].push_back(static_cast<uint32_t>(i));
  }
}

void ColumnCaster::cast(double oz, double dx, double dy, const double* slopes, const double* t_max, int n,
                        RayHit* hits)
{
  // Pass 1: shapes. Spans sorted by entry distance so each ray stops at the first span
  // that starts beyond its best hit.
  spans_.clear();
  for (uint32_t idx : buckets_[bucketOf(std::atan2(dy, dx))])
  {
    Span sp;
    if (columnSpan(shapes_[idx], ox_, oy_, dx, dy, &sp))
      spans_.push_back(sp);
  }
  std::sort(spans_.begin(), spans_.end(), [](const Span& a, const Span& b) { return a.t_in < b.t_in; });
  limits_.resize(n);
  for (int i = 0; i < n; ++i)
  {
    hits[i] = RayHit();
    double best = t_max[i];
    for (const Span& sp : spans_)
    {
      if (sp.t_in > best)
        break;
      RayHit h;
      if (hitSpan(sp, oz, slopes[i], &h) && h.t < best)
      {
        best = h.t;
        hits[i] = h;
      }
    }
    limits_[i] = best;
  }
  // Pass 2: terrain, only as far as some ray still needs it.
  marchTerrain(oz, dx, dy, slopes, limits_.data(), n, hits);
}

void ColumnCaster::marchTerrain(double oz, double dx, double dy, const double* slopes, const double* limits,
                                int n, RayHit* hits)
{
  // suffix_[i] = farthest distance any ray i..n-1 may still be hit at: the march end.
  suffix_.resize(n + 1);
  suffix_[n] = 0;
  for (int i = n - 1; i >= 0; --i)
    suffix_[i] = std::max(suffix_[i + 1], limits[i]);
  auto h_at = [&](double t) { return terrain_.height(ox_ + t * dx, oy_ + t * dy); };

  int i = 0;
  // Skip the stretch no ray can reach: the steepest ray is still 0.8 m above the local ground
  // level there (the step rule keeps its own scale, so this only saves samples).
  double t0 = kMarchStart;
  if (n > 0 && slopes[0] < 0)
    t0 = std::max(t0, (oz - (h_at(0.0) + 0.8)) / -slopes[0]);
  double h0 = h_at(t0);
  // Rays already below ground at the start (sensor inside a hill) get no terrain return.
  while (i < n && oz + slopes[i] * t0 - h0 <= 0)
    ++i;
  while (i < n && t0 < suffix_[i])
  {
    const double t1 = t0 + std::min(kStepMax, std::max(kStepMin, kStepGrowth * t0));
    const double h1 = h_at(t1);
    while (i < n && oz + slopes[i] * t1 - h1 <= 0)
    {
      const double s = slopes[i];
      const double f0 = oz + s * t0 - h0, f1 = oz + s * t1 - h1;
      double tc = t0 + (t1 - t0) * f0 / (f0 - f1);
      bool face = false;
      if (std::abs(oz + s * tc - h_at(tc)) > 1e-3)
      {
        // Not locally linear: bisect onto the crossing (converges onto a step, too).
        double a = t0, b = t1, ha = h0, hb = h1;
        for (int it = 0; it < 18; ++it)
        {
          const double m = 0.5 * (a + b), hm = h_at(m);
          if (oz + s * m - hm > 0)
          {
            a = m;
            ha = hm;
          }
          else
          {
            b = m;
            hb = hm;
          }
        }
        tc = 0.5 * (a + b);
        face = (hb - ha) > kStepJump;
      }
      if (tc < limits[i])
      {
        RayHit& h = hits[i];
        h.t = tc;
        const GroundSample g = terrain_.sample(ox_ + (tc + 1e-4) * dx, oy_ + (tc + 1e-4) * dy);
        h.surface = face ? static_cast<uint32_t>(kCurb) : g.material;
        h.nx = face ? static_cast<float>(-dx) : 0.f;
        h.ny = face ? static_cast<float>(-dy) : 0.f;
        h.nz = face ? 0.f : 1.f;
      }
      ++i;
    }
    t0 = t1;
    h0 = h1;
  }
}
}  // namespace sim
}  // namespace lidar_tracking
