#include "lidar_tracking/sim/terrain.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lidar_tracking
{
namespace sim
{
namespace
{
double smoothstep(double u)
{
  u = std::min(1.0, std::max(0.0, u));
  return u * u * (3.0 - 2.0 * u);
}
constexpr double kSidewalkFall = 0.015;  // sidewalks drain towards the road
constexpr double kKerbDropDepth = 1.2;   // depth of the dropped-kerb ramp into the sidewalk
}  // namespace

Terrain::Terrain(TerrainParams params) : p_(std::move(params))
{
  for (const Road& r : p_.roads)
  {
    const double dx = r.bx - r.ax, dy = r.by - r.ay;
    const double len = std::hypot(dx, dy);
    frames_.push_back({ dx / len, dy / len, len });
  }
}

double Terrain::baseHeight(double x, double y) const
{
  double h = p_.base_height + p_.grade_x * x + p_.grade_y * y;
  for (const Hill& hill : p_.hills)
  {
    const double r2 = (x - hill.cx) * (x - hill.cx) + (y - hill.cy) * (y - hill.cy);
    h += hill.height * std::exp(-r2 / (2.0 * hill.sigma * hill.sigma));
  }
  for (const Ramp& ramp : p_.ramps)
  {
    const double d = (x - ramp.px) * ramp.ux + (y - ramp.py) * ramp.uy;
    h += ramp.rise * smoothstep((d - ramp.start) / ramp.length);
  }
  return h;
}

double Terrain::curbCut(double x, double y) const
{
  double cut = 0;
  for (const Crosswalk& c : p_.crosswalks)
  {
    const double along = (x - c.cx) * c.ux + (y - c.cy) * c.uy;
    if (std::abs(along) > c.half_length + kKerbDropDepth + 0.5)
      continue;
    const double across = std::abs(-(x - c.cx) * c.uy + (y - c.cy) * c.ux);
    cut = std::max(cut, 1.0 - smoothstep((across - c.half_width) / 0.8));
  }
  return cut;
}

double Terrain::layout(double x, double y, uint32_t* material, bool* drivable) const
{
  double in_road = -std::numeric_limits<double>::infinity();
  int road_hits = 0;
  int nearest = -1, on_road = -1;
  double nearest_d = std::numeric_limits<double>::infinity();
  double on_u = 0, on_v = 0;
  for (size_t i = 0; i < p_.roads.size(); ++i)
  {
    const Road& r = p_.roads[i];
    const RoadFrame& f = frames_[i];
    const double rx = x - r.ax, ry = y - r.ay;
    const double u = rx * f.ux + ry * f.uy;
    if (u < 0 || u > f.length)
      continue;
    const double v = std::abs(-rx * f.uy + ry * f.ux);
    if (v <= r.half_width)
    {
      // Where roads overlap (an intersection) the higher crown wins, which keeps h continuous.
      in_road = std::max(in_road, -r.crown * v);
      ++road_hits;
      on_road = static_cast<int>(i);
      on_u = u;
      on_v = v;
    }
    else if (v - r.half_width < nearest_d)
    {
      nearest_d = v - r.half_width;
      nearest = static_cast<int>(i);
    }
  }
  if (road_hits > 0)
  {
    if (drivable)
      *drivable = true;
    if (material)
    {
      *material = kAsphalt;
      for (const Crosswalk& c : p_.crosswalks)
      {
        const double along = (x - c.cx) * c.ux + (y - c.cy) * c.uy;
        const double across = -(x - c.cx) * c.uy + (y - c.cy) * c.ux;
        if (std::abs(along) <= c.half_length && std::abs(across) <= c.half_width)
        {
          if (std::fmod(along + c.half_length + 100.0, 1.0) < 0.5)
            *material = kMarking;
          return in_road;
        }
      }
      if (road_hits == 1)  // no lane lines inside an intersection
      {
        const Road& r = p_.roads[on_road];
        const bool dash = std::fmod(on_u, 9.0) < 3.0;
        if (on_v < 0.08 && (r.solid_centre || dash))
          *material = kMarking;
        for (int k = 1; k <= r.lanes_per_direction; ++k)
        {
          const double line = k * r.lane_width;
          const bool edge = (k == r.lanes_per_direction);
          if (line < r.half_width - 0.2 && std::abs(on_v - line) < (edge ? 0.08 : 0.06) && (edge || dash))
            *material = kMarking;
        }
      }
    }
    return in_road;
  }
  if (drivable)
    *drivable = false;
  if (nearest < 0)
  {
    if (material)
      *material = kGrass;
    return 0.0;
  }
  const Road& r = p_.roads[nearest];
  const double edge = -r.crown * r.half_width;
  const double d = std::min(nearest_d, r.sidewalk_width);
  double raise = r.curb_height;
  const double cut = p_.crosswalks.empty() ? 0.0 : curbCut(x, y);
  if (cut > 0)
    raise *= 1.0 - cut * (1.0 - smoothstep(nearest_d / kKerbDropDepth));
  if (material)
    *material = nearest_d < 0.2 ? kCurb : (nearest_d <= r.sidewalk_width ? kSidewalk : kGrass);
  return edge + raise + kSidewalkFall * d;
}

double Terrain::height(double x, double y) const
{
  return baseHeight(x, y) + layout(x, y, nullptr, nullptr);
}

GroundSample Terrain::sample(double x, double y) const
{
  GroundSample s;
  s.z = baseHeight(x, y) + layout(x, y, &s.material, &s.drivable);
  return s;
}
}  // namespace sim
}  // namespace lidar_tracking
