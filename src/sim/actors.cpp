#include "lidar_tracking/sim/actors.h"

#include <cmath>

namespace lidar_tracking
{
namespace sim
{
namespace
{
struct Paint
{
  uint8_t r, g, b;
  float refl;
};
const Paint kCarPaints[] = { { 200, 200, 205, 0.45f }, { 30, 30, 35, 0.12f },  { 150, 20, 25, 0.30f },
                             { 25, 55, 120, 0.25f },  { 120, 125, 130, 0.35f }, { 235, 235, 230, 0.55f },
                             { 60, 90, 60, 0.22f },   { 180, 150, 40, 0.40f } };

uint32_t paintSurface(World* w, uint32_t label, Rng& rng)
{
  const Paint& p = kCarPaints[rng.uniformInt(0, 7)];
  return w->addSurface({ label, p.refl, p.r, p.g, p.b });
}

void addWheels(std::vector<Shape>* parts, double axle_front, double axle_rear, double half_track, double radius,
               uint32_t surface)
{
  for (double x : { axle_front, axle_rear })
    for (double y : { half_track, -half_track })
      parts->push_back(makeBox(x, y, 0, 2 * radius, 0.22, 0.0, 2 * radius, surface));
}

void buildCar(World* w, Rng& rng, uint32_t label, std::vector<Shape>* parts)
{
  const double len = rng.uniform(4.1, 4.8), wid = rng.uniform(1.72, 1.86), roof = rng.uniform(1.40, 1.55);
  const uint32_t body = paintSurface(w, label, rng);
  const uint32_t glass = w->addSurface({ label, 0.06f, 45, 55, 65 });
  const uint32_t tyre = w->addSurface({ label, 0.05f, 22, 22, 22 });
  parts->push_back(makeBox(0, 0, 0, len, wid, 0.30, 1.0, body));
  // Cabin: narrower, set back, glass all round.
  parts->push_back(makeBox(-0.1 * len, 0, 0, 0.55 * len, wid - 0.16, 1.0, roof, glass));
  addWheels(parts, 0.32 * len, -0.30 * len, 0.5 * wid - 0.12, 0.32, tyre);
}

void buildVan(World* w, Rng& rng, uint32_t label, std::vector<Shape>* parts)
{
  const double len = rng.uniform(4.9, 5.6), wid = rng.uniform(1.9, 2.05), roof = rng.uniform(1.95, 2.3);
  const uint32_t body = paintSurface(w, label, rng);
  const uint32_t glass = w->addSurface({ label, 0.06f, 45, 55, 65 });
  const uint32_t tyre = w->addSurface({ label, 0.05f, 22, 22, 22 });
  parts->push_back(makeBox(0, 0, 0, len, wid, 0.35, 1.1, body));
  parts->push_back(makeBox(-0.1 * len, 0, 0, 0.8 * len, wid, 1.1, roof, body));
  parts->push_back(makeBox(0.32 * len, 0, 0, 0.12 * len, wid - 0.1, 1.1, roof - 0.3, glass));
  addWheels(parts, 0.34 * len, -0.32 * len, 0.5 * wid - 0.12, 0.34, tyre);
}

void buildTruck(World* w, Rng& rng, uint32_t label, std::vector<Shape>* parts)
{
  const double len = rng.uniform(7.5, 9.5), wid = 2.5, h = rng.uniform(3.2, 3.7);
  const uint32_t cab = paintSurface(w, label, rng);
  const uint32_t cargo = w->addSurface({ label, 0.5f, 225, 225, 220 });
  const uint32_t dark = w->addSurface({ label, 0.06f, 35, 35, 40 });
  const double cab_len = 2.1;
  parts->push_back(makeBox(0.5 * len - 0.5 * cab_len, 0, 0, cab_len, wid - 0.1, 0.55, 2.95, cab));
  parts->push_back(makeBox(0.5 * len - 0.5 * cab_len + 0.2, 0, 0, cab_len - 0.4, wid - 0.14, 2.95, 3.0, dark));
  const double box_len = len - cab_len - 0.3;
  parts->push_back(makeBox(-0.5 * len + 0.5 * box_len, 0, 0, box_len, wid, 0.95, h, cargo));
  parts->push_back(makeBox(0, 0, 0, len - 0.2, wid - 0.3, 0.5, 0.95, dark));  // chassis
  addWheels(parts, 0.5 * len - 1.2, -0.5 * len + 1.6, 0.5 * wid - 0.15, 0.5, dark);
  addWheels(parts, -0.5 * len + 2.7, -0.5 * len + 2.7, 0.5 * wid - 0.15, 0.5, dark);
}

void buildBus(World* w, Rng& rng, uint32_t label, std::vector<Shape>* parts)
{
  const double len = rng.uniform(11.5, 12.5), wid = 2.55, h = 3.1;
  const uint32_t body = paintSurface(w, label, rng);
  const uint32_t glass = w->addSurface({ label, 0.06f, 40, 50, 60 });
  const uint32_t tyre = w->addSurface({ label, 0.05f, 22, 22, 22 });
  parts->push_back(makeBox(0, 0, 0, len, wid, 0.35, 1.2, body));
  parts->push_back(makeBox(0, 0, 0, len - 0.05, wid - 0.05, 1.2, 2.5, glass));  // window band
  parts->push_back(makeBox(0, 0, 0, len, wid, 2.5, h, body));
  addWheels(parts, 0.5 * len - 2.6, -0.5 * len + 3.2, 0.5 * wid - 0.15, 0.5, tyre);
}

void buildPedestrian(World* w, Rng& rng, uint32_t label, std::vector<Shape>* parts)
{
  const double h = rng.uniform(1.55, 1.92);
  const Paint clothes[] = { { 40, 40, 60, 0.2f }, { 150, 40, 40, 0.3f }, { 200, 190, 170, 0.4f }, { 50, 80, 50, 0.2f } };
  const Paint& c = clothes[rng.uniformInt(0, 3)];
  const uint32_t cloth = w->addSurface({ label, c.refl, c.r, c.g, c.b });
  const uint32_t trousers = w->addSurface({ label, 0.15f, 45, 45, 55 });
  const uint32_t skin = w->addSurface({ label, 0.3f, 215, 175, 145 });
  const double s = h / 1.75;  // scale the body to the height
  const double stride = rng.uniform(-0.12, 0.12);  // legs apart as if caught mid-step
  parts->push_back(makeCylinder(stride, 0.1, 0.075 * s, 0.0, 0.86 * s, trousers));
  parts->push_back(makeCylinder(-stride, -0.1, 0.075 * s, 0.0, 0.86 * s, trousers));
  parts->push_back(makeEllipsoid(0, 0, 1.17 * s, 0.14 * s, 0.22 * s, 0.33 * s, 0, cloth));
  parts->push_back(makeCylinder(0.0, 0.25 * s, 0.045 * s, 0.80 * s, 1.38 * s, cloth));
  parts->push_back(makeCylinder(0.0, -0.25 * s, 0.045 * s, 0.80 * s, 1.38 * s, cloth));
  parts->push_back(makeEllipsoid(0, 0, h - 0.115 * s, 0.1 * s, 0.09 * s, 0.115 * s, 0, skin));
}

void buildCyclist(World* w, Rng& rng, uint32_t label, std::vector<Shape>* parts)
{
  const double s = rng.uniform(0.95, 1.08);
  const uint32_t frame = paintSurface(w, label, rng);
  const uint32_t tyre = w->addSurface({ label, 0.05f, 25, 25, 25 });
  const uint32_t cloth = w->addSurface({ label, 0.35f, 200, 60, 30 });
  const uint32_t skin = w->addSurface({ label, 0.3f, 215, 175, 145 });
  for (double x : { 0.53, -0.53 })
    parts->push_back(makeBox(x, 0, 0, 0.68, 0.05, 0.0, 0.68, tyre));
  parts->push_back(makeBox(0.0, 0, 0, 0.75, 0.07, 0.40, 0.95, frame));
  parts->push_back(makeCylinder(-0.05, 0.12, 0.07, 0.40, 0.98 * s, cloth));   // legs
  parts->push_back(makeCylinder(-0.05, -0.12, 0.07, 0.40, 0.98 * s, cloth));
  parts->push_back(makeEllipsoid(0.05, 0, 1.28 * s, 0.2, 0.2, 0.3 * s, 0, cloth));  // leaning torso
  parts->push_back(makeBox(0.3, 0, 0, 0.4, 0.5, 1.05 * s, 1.15 * s, cloth));         // arms to the bar
  parts->push_back(makeEllipsoid(0.15, 0, 1.68 * s, 0.11, 0.1, 0.12, 0, skin));
}
}  // namespace

uint32_t addActor(World* world, Rng& rng, ActorKind kind, uint32_t id, const Trajectory& trajectory, double t_begin,
                  double t_end)
{
  RoadUser u;
  u.id = id;
  u.trajectory = trajectory;
  u.t_begin = t_begin;
  u.t_end = t_end;
  const uint32_t label = kObjectLabelBase + id;
  switch (kind)
  {
    case ActorKind::Car:
      u.cls = kCar, u.kind = "car";
      buildCar(world, rng, label, &u.parts);
      break;
    case ActorKind::Van:
      u.cls = kCar, u.kind = "van";  // KITTI counts vans with cars
      buildVan(world, rng, label, &u.parts);
      break;
    case ActorKind::Truck:
      u.cls = kTruck, u.kind = "truck";
      buildTruck(world, rng, label, &u.parts);
      break;
    case ActorKind::Bus:
      u.cls = kBus, u.kind = "bus";
      buildBus(world, rng, label, &u.parts);
      break;
    case ActorKind::Pedestrian:
      u.cls = kPedestrian, u.kind = "pedestrian";
      buildPedestrian(world, rng, label, &u.parts);
      break;
    case ActorKind::Cyclist:
      u.cls = kCyclist, u.kind = "cyclist";
      buildCyclist(world, rng, label, &u.parts);
      break;
  }
  world->addRoadUser(std::move(u));
  return id;
}

uint32_t addParked(World* world, Rng& rng, ActorKind kind, uint32_t id, double x, double y, double yaw)
{
  return addActor(world, rng, kind, id, Trajectory(Path(x, y, yaw), SpeedProfile(0.0)));
}
}  // namespace sim
}  // namespace lidar_tracking
