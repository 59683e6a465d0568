#include "lidar_tracking/sim/lidar.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "lidar_tracking/sim/ray_caster.h"

namespace lidar_tracking
{
namespace sim
{
namespace
{
constexpr double kDeg = M_PI / 180.0;

std::vector<double> linspace(double a, double b, int n)
{
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i)
    v[i] = a + (b - a) * i / (n - 1);
  return v;
}

/// Uniform in [0, 1) from a ray's column, ring and hit distance (mm): the spread of foliage
/// returns without a draw from the sweep's generator, whose stream every other return keeps.
double rayHash01(int column, int ring, double t)
{
  uint64_t k = (static_cast<uint64_t>(column) << 40) ^ (static_cast<uint64_t>(ring) << 32) ^
               static_cast<uint64_t>(std::llround(t * 1000.0));
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  k *= 0xc4ceb9fe1a85ec53ULL;
  k ^= k >> 33;
  return static_cast<double>(k >> 11) * (1.0 / 9007199254740992.0);
}
}  // namespace

LidarParams lidarPreset(const std::string& name)
{
  LidarParams p;
  p.name = name;
  if (name == "hdl64")
  {
    // HDL-64E: an upper block of 32 lasers at ~1/3 deg from +2.0 to -8.33 deg and a lower block
    // of 32 at ~1/2 deg down to -24.9 deg. The azimuth step 0.1728 deg (2083 columns) matches the
    // ~0.17-0.18 deg spacing along one ring measured in the KITTI sweeps at 10 Hz.
    LidarHead h;
    h.elevations_deg = linspace(2.0, -8.33, 32);
    const std::vector<double> lower = linspace(-8.83, -24.9, 32);
    h.elevations_deg.insert(h.elevations_deg.end(), lower.begin(), lower.end());
    p.heads = { h };
    p.mount_height = 1.73;
    p.azimuth_step_deg = 0.1728;
    p.max_range = 120.0;
  }
  else if (name == "argoverse")
  {
    // Argoverse 1: two stacked VLP-32C (beams dense around the horizon, -25..+15 deg), 10 Hz,
    // 200 m range, roof mount ~1.9 m. The two heads are 0.2 m apart; the lower one is shifted by
    // a third of a degree so the pair interleaves.
    const std::vector<double> vlp32 = { -25,    -15.639, -11.31, -8.843, -7.254, -6.148, -5.333, -4.667,
                                        -4,     -3.667,  -3.333, -3,     -2.667, -2.333, -2,     -1.667,
                                        -1.333, -1,      -0.667, -0.333, 0,      0.333,  0.667,  1,
                                        1.333,  1.667,   2.333,  3.333,  4.667,  7,      10.333, 15 };
    LidarHead up, low;
    up.z_offset = 0.1;
    up.elevations_deg = vlp32;
    low.z_offset = -0.1;
    low.ring_offset = 32;
    for (double e : vlp32)
      low.elevations_deg.push_back(e - 1.0 / 3.0 / 2.0);
    p.heads = { up, low };
    p.mount_height = 1.9;
    p.azimuth_step_deg = 0.2;
    p.max_range = 200.0;
  }
  else
  {
    throw std::invalid_argument("unknown lidar '" + name + "' (expected hdl64 or argoverse)");
  }
  return p;
}

void simulateSweep(const LidarParams& params, const World& world, const std::vector<Shape>& shapes,
                   const SensorPose& pose, Rng& rng, std::vector<LidarPoint>* points)
{
  points->clear();
  ColumnCaster caster(world.terrain, shapes, pose.x, pose.y, params.max_range + 1.0);
  const int columns = static_cast<int>(std::lround(360.0 / params.azimuth_step_deg));
  const auto& surfaces = world.surfaces();
  for (const LidarHead& head : params.heads)
  {
    // Rays sorted by slope (the caster's order); ring = rank by elevation.
    const int n = static_cast<int>(head.elevations_deg.size());
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return head.elevations_deg[a] < head.elevations_deg[b]; });
    std::vector<double> slopes(n), t_max(n), cos_el(n), sin_el(n), t_min(n);
    for (int k = 0; k < n; ++k)
    {
      const double el = head.elevations_deg[order[k]] * kDeg;
      slopes[k] = std::tan(el);
      cos_el[k] = std::cos(el);
      sin_el[k] = std::sin(el);
      t_max[k] = params.max_range * cos_el[k];
      t_min[k] = params.min_range * cos_el[k];
    }
    std::vector<RayHit> hits(n);
    const double oz = pose.z + head.z_offset;
    for (int c = 0; c < columns; ++c)
    {
      const double az = c * 2.0 * M_PI / columns;  // in the lidar frame, counter-clockwise from x
      const double ca = std::cos(az), sa = std::sin(az);
      const double dx = std::cos(pose.yaw + az), dy = std::sin(pose.yaw + az);
      caster.cast(oz, dx, dy, slopes.data(), t_max.data(), n, hits.data());
      for (int k = 0; k < n; ++k)
      {
        const RayHit& h = hits[k];
        const uint16_t ring = static_cast<uint16_t>(head.ring_offset + k);
        if (rng.bernoulli(params.noise_fraction))
        {
          // Spurious return (dust, multipath) somewhere before the true hit.
          const double far = h.hit() ? h.t / cos_el[k] : 30.0;
          const double r = rng.uniform(params.min_range, std::max(params.min_range + 0.1, far));
          points->push_back({ static_cast<float>(r * cos_el[k] * ca), static_cast<float>(r * cos_el[k] * sa),
                              static_cast<float>(head.z_offset + r * sin_el[k]),
                              static_cast<float>(rng.uniform(0.0, 0.1)), ring, 0u });
          continue;
        }
        if (!h.hit() || h.t < t_min[k])
          continue;
        if (rng.bernoulli(params.dropout))
          continue;
        const Surface& sf = surfaces[h.surface];
        // Lambertian-ish: the return weakens with incidence angle but never quite vanishes.
        const double cos_inc = std::abs(h.nx * dx * cos_el[k] + h.ny * dy * cos_el[k] + h.nz * sin_el[k]);
        double inten = sf.reflectivity * (0.35 + 0.65 * cos_inc) + rng.gaussian(0.0, params.intensity_noise);
        inten = std::min(0.99, std::max(0.0, inten));
        double r = h.t / cos_el[k] + rng.gaussian(0.0, params.range_noise);
        if (sf.penetration > 0.0f)
        {
          // Into the foliage, but not below the ground under it (a hedge's foot).
          double extra = sf.penetration * rayHash01(c, ring, h.t);
          if (sin_el[k] < 0.0)
          {
            const double t_far = h.t + extra * cos_el[k];
            const double above = oz + t_far * slopes[k] - world.terrain.height(pose.x + t_far * dx, pose.y + t_far * dy);
            if (above < 0.0)
              extra = std::max(0.0, extra + above / -sin_el[k]);
          }
          r += extra;
        }
        points->push_back({ static_cast<float>(r * cos_el[k] * ca), static_cast<float>(r * cos_el[k] * sa),
                            static_cast<float>(head.z_offset + r * sin_el[k]), static_cast<float>(inten), ring,
                            sf.label });
      }
    }
  }
}
}  // namespace sim
}  // namespace lidar_tracking
