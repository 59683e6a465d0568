#include "lidar_tracking/sim/world.h"

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace sim
{
World::World()
{
  // The first palette entries are the ground materials, in TerrainMaterial order.
  surfaces_.resize(kNumTerrainMaterials);
  surfaces_[kAsphalt] = { 1, 0.12f, 72, 72, 78 };
  surfaces_[kMarking] = { 1, 0.65f, 225, 225, 215 };
  surfaces_[kCurb] = { 1, 0.32f, 165, 160, 150 };
  surfaces_[kSidewalk] = { 1, 0.26f, 150, 146, 138 };
  surfaces_[kGrass] = { 1, 0.18f, 84, 120, 60 };
}

uint32_t World::addSurface(const Surface& s)
{
  surfaces_.push_back(s);
  return static_cast<uint32_t>(surfaces_.size() - 1);
}

void World::addRoadUser(RoadUser user)
{
  double lo[3] = { 1e9, 1e9, 1e9 }, hi[3] = { -1e9, -1e9, -1e9 };
  for (Shape& p : user.parts)
  {
    p.finalize();
    // The part's exact half extents along the object's axes: a box's corners, a cylinder's
    // radius, and for an ellipsoid the support of its rotated footprint ellipse (its widest
    // horizontal section is the one through the centre).
    const double c = p.cos_yaw, s = p.sin_yaw;
    double hx = p.radius, hy = p.radius;
    if (p.kind == ShapeKind::Box)
    {
      hx = std::abs(c) * p.ex + std::abs(s) * p.ey;
      hy = std::abs(s) * p.ex + std::abs(c) * p.ey;
    }
    else if (p.kind == ShapeKind::Ellipsoid)
    {
      hx = std::sqrt(c * c * p.ex * p.ex + s * s * p.ey * p.ey);
      hy = std::sqrt(s * s * p.ex * p.ex + c * c * p.ey * p.ey);
    }
    lo[0] = std::min(lo[0], p.cx - hx);
    hi[0] = std::max(hi[0], p.cx + hx);
    lo[1] = std::min(lo[1], p.cy - hy);
    hi[1] = std::max(hi[1], p.cy + hy);
    lo[2] = std::min(lo[2], p.z0);
    hi[2] = std::max(hi[2], p.z1);
  }
  lo[2] = std::min(lo[2], 0.0);  // the box stands on the ground
  user.box_cx = 0.5 * (lo[0] + hi[0]);
  user.box_cy = 0.5 * (lo[1] + hi[1]);
  user.box_cz = 0.5 * (lo[2] + hi[2]);
  user.length = hi[0] - lo[0];
  user.width = hi[1] - lo[1];
  user.height = hi[2] - lo[2];
  users_.push_back(std::move(user));
}

ObjectState World::stateOf(const Trajectory& traj, double t) const
{
  ObjectState o;
  o.planar = traj.at(t);
  o.z = terrain.height(o.planar.x, o.planar.y);
  // Vertical speed from the terrain gradient (central difference over 0.2 mm: the terrain is
  // smooth wherever road users drive, they cross curbs only at dropped kerbs, and a narrow
  // difference keeps kinks sharp instead of smearing them over the neighbourhood).
  const double e = 1e-4;
  const double gx = (terrain.height(o.planar.x + e, o.planar.y) - terrain.height(o.planar.x - e, o.planar.y)) / (2 * e);
  const double gy = (terrain.height(o.planar.x, o.planar.y + e) - terrain.height(o.planar.x, o.planar.y - e)) / (2 * e);
  o.vz = gx * o.planar.vx + gy * o.planar.vy;
  return o;
}

ObjectState World::egoAt(double t) const
{
  ObjectState o = stateOf(ego_, t);
  o.box_x = o.planar.x;
  o.box_y = o.planar.y;
  o.box_z = o.z;
  return o;
}

std::vector<ObjectState> World::objectsAt(double t) const
{
  std::vector<ObjectState> out;
  for (const RoadUser& u : users_)
  {
    if (t < u.t_begin || t > u.t_end)
      continue;
    ObjectState o = stateOf(u.trajectory, t);
    o.id = u.id;
    o.cls = u.cls;
    const double c = std::cos(o.planar.yaw), s = std::sin(o.planar.yaw);
    o.box_x = o.planar.x + c * u.box_cx - s * u.box_cy;
    o.box_y = o.planar.y + s * u.box_cx + c * u.box_cy;
    o.box_z = o.z + u.box_cz;
    o.length = u.length;
    o.width = u.width;
    o.height = u.height;
    out.push_back(o);
  }
  return out;
}

void World::shapesAt(double t, std::vector<Shape>* out) const
{
  out->assign(static_shapes_.begin(), static_shapes_.end());
  for (const RoadUser& u : users_)
  {
    if (t < u.t_begin || t > u.t_end)
      continue;
    const PlanarState st = u.trajectory.at(t);
    const double z = terrain.height(st.x, st.y);
    for (const Shape& p : u.parts)
      out->push_back(p.placed(st.x, st.y, z, st.yaw));
  }
}
}  // namespace sim
}  // namespace lidar_tracking
