#include "lidar_tracking/sim/scenery.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lidar_tracking
{
namespace sim
{
namespace
{
/// Lowest ground under a footprint: buildings are sunk to it so no gap shows on slopes.
double groundUnder(const World& w, double x, double y, double r)
{
  double z = w.terrain.height(x, y);
  for (int k = 0; k < 8; ++k)
  {
    const double a = k * M_PI / 4;
    z = std::min(z, w.terrain.height(x + r * std::cos(a), y + r * std::sin(a)));
  }
  return z;
}

bool inside(const std::vector<std::pair<double, double>>& iv, double a, double b)
{
  for (const auto& p : iv)
    if (b > p.first && a < p.second)
      return true;
  return false;
}
}  // namespace

void addBuilding(World* w, Rng& rng, double x, double y, double yaw, double length, double depth, double height)
{
  const uint8_t base = static_cast<uint8_t>(rng.uniform(120, 210));
  const uint32_t facade = w->addSurface({ kStaticLabel, static_cast<float>(rng.uniform(0.2, 0.45)), base,
                                          static_cast<uint8_t>(base * rng.uniform(0.85, 1.0)),
                                          static_cast<uint8_t>(base * rng.uniform(0.7, 0.95)) });
  const double z0 = groundUnder(*w, x, y, 0.5 * std::hypot(length, depth)) - 0.5;
  const double zg = w->terrain.height(x, y);
  w->addStatic(makeBox(x, y, yaw, length, depth, z0, zg + height, facade));
}

void addWall(World* w, double x0, double y0, double x1, double y1, double height, double thickness)
{
  const uint32_t s = w->addSurface({ kStaticLabel, 0.3f, 170, 165, 150 });
  const double len = std::hypot(x1 - x0, y1 - y0);
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  const double z0 = groundUnder(*w, cx, cy, 0.5 * len) - 0.3;
  w->addStatic(makeBox(cx, cy, std::atan2(y1 - y0, x1 - x0), len, thickness, z0, w->terrain.height(cx, cy) + height, s));
}

void addPole(World* w, double x, double y, double height, double arm_yaw, bool sign)
{
  const uint32_t metal = w->addSurface({ kStaticLabel, 0.45f, 95, 100, 105 });
  const double z = w->terrain.height(x, y);
  w->addStatic(makeCylinder(x, y, 0.08, z - 0.2, z + height, metal));
  if (sign)
  {
    const uint32_t plate = w->addSurface({ kStaticLabel, 0.9f, 240, 240, 240 });  // retro-reflective
    w->addStatic(makeBox(x, y, arm_yaw + M_PI / 2, 0.7, 0.04, z + height - 0.8, z + height, plate));
  }
  else
  {
    const double ax = x + 0.9 * std::cos(arm_yaw), ay = y + 0.9 * std::sin(arm_yaw);
    w->addStatic(makeBox(ax, ay, arm_yaw, 1.8, 0.12, z + height - 0.15, z + height, metal));
  }
}

void addTree(World* w, Rng& rng, double x, double y)
{
  const uint32_t bark = w->addSurface({ kStaticLabel, 0.25f, 90, 70, 50 });
  const uint32_t leaves = w->addSurface({ kStaticLabel, 0.18f, static_cast<uint8_t>(rng.uniform(40, 70)),
                                          static_cast<uint8_t>(rng.uniform(90, 130)), 40 });
  const double z = w->terrain.height(x, y);
  const double trunk = rng.uniform(2.2, 3.2), rx = rng.uniform(1.4, 2.4), rz = rng.uniform(1.5, 2.6);
  w->addStatic(makeCylinder(x, y, rng.uniform(0.12, 0.2), z - 0.2, z + trunk + 0.5 * rz, bark));
  w->addStatic(makeEllipsoid(x, y, z + trunk + 0.8 * rz, rx, rx * rng.uniform(0.85, 1.0), rz, rng.uniform(0, M_PI), leaves));
}

void addBush(World* w, Rng& rng, double x, double y, bool place)
{
  const uint8_t green = static_cast<uint8_t>(rng.uniform(90, 120));
  const double a = rng.uniform(0.6, 1.3), c = rng.uniform(0.45, 0.8);
  // In this order: the draws of the bags made before hedges, whose call evaluated the
  // ellipsoid's arguments last to first.
  const double yaw = rng.uniform(0, M_PI);
  const double b = a * rng.uniform(0.6, 1.0);
  if (!place)
    return;
  const uint32_t leaves = w->addSurface({ kStaticLabel, 0.16f, 50, green, 45 });
  w->addStatic(makeEllipsoid(x, y, w->terrain.height(x, y) + 0.6 * c, a, b, c, yaw, leaves));
}

void addHedge(World* w, Rng& rng, double x0, double y0, double x1, double y1, double depth, double height)
{
  const uint32_t id = static_cast<uint32_t>(w->staticObjects().size());
  if (id >= kObjectLabelBase - kHedgeLabelBase)
    throw std::runtime_error("addHedge: more than 500 hedges in one world");
  Surface leaves{ kHedgeLabelBase + id, 0.17f, 45, static_cast<uint8_t>(rng.uniform(85, 115)), 40 };
  leaves.penetration = 0.35f;
  const uint32_t s = w->addSurface(leaves);
  const double len = std::hypot(x1 - x0, y1 - y0), yaw = std::atan2(y1 - y0, x1 - x0);
  const int segments = std::max(1, static_cast<int>(std::ceil(len / 3.0)));
  const double seg = len / segments;
  for (int k = 0; k < segments; ++k)
  {
    const double f = (k + 0.5) / segments;
    const double cx = x0 + f * (x1 - x0), cy = y0 + f * (y1 - y0);
    const double zg = w->terrain.height(cx, cy);
    // Overlapping by 2 cm: no seam shows between the segments.
    w->addStatic(makeBox(cx, cy, yaw, seg + 0.02, depth, groundUnder(*w, cx, cy, 0.5 * seg) - 0.2,
                         zg + height * rng.uniform(0.97, 1.03), s));
  }
  StaticObject gt;
  gt.id = id;
  gt.x = 0.5 * (x0 + x1), gt.y = 0.5 * (y0 + y1), gt.yaw = yaw;
  gt.length = len, gt.width = depth, gt.height = height;
  gt.z = w->terrain.height(gt.x, gt.y) + 0.5 * height;
  w->addStaticObject(gt);
}

void furnishStreetSide(World* w, Rng& rng, int road_index, const StreetSide& side,
                       const std::vector<std::pair<double, double>>& keep_clear, uint32_t* next_id)
{
  const Road& r = w->terrain.params().roads[road_index];
  const double len = std::hypot(r.bx - r.ax, r.by - r.ay);
  const double ux = (r.bx - r.ax) / len, uy = (r.by - r.ay) / len;
  const double nx = -uy * side.side, ny = ux * side.side;  // towards this side
  const double yaw = std::atan2(uy, ux);
  auto at = [&](double u, double v, double* x, double* y) {
    *x = r.ax + u * ux + v * nx;
    *y = r.ay + u * uy + v * ny;
  };
  double x, y;
  const double curb = r.half_width;
  Rng hedge_rng(side.hedge_seed);
  if (side.buildings)
  {
    for (double u = rng.uniform(0, 6); u < len;)
    {
      const double blen = rng.uniform(8, 22), depth = rng.uniform(8, 14), gap = rng.uniform(0, 7);
      if (!inside(keep_clear, u - 2, u + blen + 2))
      {
        at(u + 0.5 * blen, curb + r.sidewalk_width + side.building_setback + 0.5 * depth, &x, &y);
        addBuilding(w, rng, x, y, yaw, blen, depth, rng.uniform(5, 20));
        // A hedge along the garden's front, a gateway left open at one end; or a bush in it.
        const bool hedge = side.hedge_probability > 0.0 && hedge_rng.bernoulli(side.hedge_probability) && blen > 6.0;
        if (side.building_setback > 1.5 && rng.bernoulli(0.6))
        {
          at(u + rng.uniform(1, blen - 1), curb + r.sidewalk_width + 0.5 * side.building_setback, &x, &y);
          addBush(w, rng, x, y, !hedge);  // the same draws either way: the rest of the street stays
        }
        if (hedge)
        {
          const double depth = hedge_rng.uniform(0.6, 1.0), height = hedge_rng.uniform(1.0, 1.7);
          const double gate = hedge_rng.uniform(1.2, 2.5), v = curb + r.sidewalk_width + 0.1 + 0.5 * depth;
          const bool gate_first = hedge_rng.bernoulli(0.5);
          const double u0 = u + 0.3 + (gate_first ? gate : 0.0), u1 = u + blen - 0.3 - (gate_first ? 0.0 : gate);
          double x1, y1;
          at(u0, v, &x, &y);
          at(u1, v, &x1, &y1);
          addHedge(w, hedge_rng, x, y, x1, y1, depth, height);
        }
      }
      u += blen + gap;
    }
  }
  if (side.trees)
    for (double u = rng.uniform(3, 10); u < len; u += rng.uniform(11, 18))
      if (!inside(keep_clear, u - 3, u + 3))
      {
        at(u, curb + 1.2, &x, &y);
        addTree(w, rng, x, y);
      }
  if (side.poles)
    for (double u = rng.uniform(5, 15); u < len; u += rng.uniform(22, 32))
      if (!inside(keep_clear, u - 1, u + 1))
      {
        at(u, curb + 0.45, &x, &y);
        const bool sign = rng.bernoulli(0.3);
        addPole(w, x, y, sign ? 2.6 : rng.uniform(6, 8), std::atan2(-ny, -nx), sign);
      }
  if (side.parked)
  {
    // Parallel-parked road users with 1-6 m gaps; facing the traffic direction of this side.
    const double park_yaw = side.side > 0 ? yaw + M_PI : yaw;
    for (double u = rng.uniform(2, 8); u < len - 6;)
    {
      const ActorKind kind = rng.bernoulli(0.15) ? ActorKind::Van : ActorKind::Car;
      const double slot = kind == ActorKind::Van ? 5.8 : 5.0;
      if (!inside(keep_clear, u, u + slot) && rng.bernoulli(0.75))
      {
        at(u + 0.5 * slot, side.parking_offset, &x, &y);
        addParked(w, rng, kind, (*next_id)++, x, y, park_yaw);
      }
      u += slot + rng.uniform(1, 6);
    }
  }
}
}  // namespace sim
}  // namespace lidar_tracking
