// crowded_pedestrian: a narrow shopping street with wide sidewalks and three crosswalks. Dozens
// of pedestrians walk along both sidewalks (each on its own line, so they never collide), stand
// in groups in front of the shops and cross the street; two cyclists ride in the street, a bus
// pulls away from its stop. The ego crawls, stops at a crosswalk, and creeps on.
#include <cmath>

#include "lidar_tracking/sim/actors.h"
#include "lidar_tracking/sim/presets.h"
#include "lidar_tracking/sim/scenery.h"

namespace lidar_tracking
{
namespace sim
{
void buildCrowdedPedestrian(uint64_t seed, World* w)
{
  Rng rng(seed * 104729 + 4);
  TerrainParams tp;
  tp.min_x = -120, tp.max_x = 150, tp.min_y = -60, tp.max_y = 60;
  tp.grade_x = -0.008;
  tp.hills.push_back({ 60, -40, 30, 1.5 });
  Road r;
  r.ax = -120, r.ay = 0, r.bx = 150, r.by = 0;
  r.half_width = 3.5;
  r.lane_width = 3.5;
  r.sidewalk_width = 8.0;
  r.curb_height = 0.12;
  tp.roads = { r };
  const double cross_x[3] = { -20, 12, 45 };
  for (double x : cross_x)
    tp.crosswalks.push_back({ x, 0, 0, 1, 3.5, 2.0 });
  w->terrain = Terrain(tp);
  const double kPi = M_PI;
  uint32_t id = 1;
  // Scripted: 1 bus at its stop pulling away at t = 12 s, 2-3 cyclists, 4 a parked delivery van.
  // Crossing times are chosen so that no vehicle is on a crosswalk while people cross it.
  addActor(w, rng, ActorKind::Bus, id++,
           Trajectory(Path(80, 1.75, kPi).line(400), SpeedProfile(0).wait(12).accelerateTo(6, 1.0)));
  addActor(w, rng, ActorKind::Cyclist, id++, Trajectory(Path(20, -2.4, 0).line(400), SpeedProfile(4.5)));
  addActor(w, rng, ActorKind::Cyclist, id++, Trajectory(Path(70, 2.4, kPi).line(400), SpeedProfile(3.0)));
  addParked(w, rng, ActorKind::Van, id++, -110, 1.75, 0);
  // Crossers at each crosswalk, side by side within its width; start windows per crosswalk.
  const double start_lo[3] = { 7.0, 5.0, 8.5 }, start_hi[3] = { 10.0, 8.0, 10.0 };
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k)
    {
      const bool north = (k + c) % 2 == 0;
      const double x = cross_x[c] - 1.2 + 1.2 * k;
      const double y0 = north ? 5.0 : -5.0;
      const double start = rng.uniform(start_lo[c], start_hi[c]);
      addActor(w, rng, ActorKind::Pedestrian, id++,
               Trajectory(Path(x, y0, north ? -kPi / 2 : kPi / 2).line(10).arc(0.4, north ? kPi / 2 : -kPi / 2).line(60),
                          SpeedProfile(0).wait(start).accelerateTo(rng.uniform(1.2, 1.5), 1.0)));
    }
  // Walkers: one line each (offset from the curb), both directions, both sidewalks.
  for (double side : { -1.0, 1.0 })
    for (int lane = 0; lane < 7; ++lane)
    {
      const double y = side * (r.half_width + 2.6 + 0.7 * lane);
      const bool east = rng.bernoulli(0.5);
      const double x0 = rng.uniform(-50, 70);
      addActor(w, rng, ActorKind::Pedestrian, id++,
               Trajectory(Path(x0, y, east ? 0 : kPi).line(400), SpeedProfile(rng.uniform(0.9, 1.6))));
    }
  // Groups standing in front of the shops.
  for (int g = 0; g < 5; ++g)
  {
    const double side = g % 2 ? 1.0 : -1.0;
    const double x = -40 + 25 * g + rng.uniform(-5, 5);
    const int members = rng.uniformInt(2, 4);
    for (int m = 0; m < members; ++m)
      addParked(w, rng, ActorKind::Pedestrian, id++, x + 0.8 * m, side * (r.half_width + 7.75),
                rng.uniform(-kPi, kPi));
  }

  // Ego: crawls east, stops before the middle crosswalk, waits, creeps on.
  w->setEgo(Trajectory(Path(-50, -1.75, 0).line(600),
                       SpeedProfile(5).stopAt(50.5, 1.5).wait(4.0).accelerateTo(4, 1.0)));

  // Shops, trees at the curb, bollards, benches.
  StreetSide shops;
  shops.side = 1;
  shops.building_setback = 0.5;
  shops.trees = false;
  shops.poles = true;
  shops.parked = false;
  StreetSide other = shops;
  other.side = -1;
  std::vector<std::pair<double, double>> clear;
  for (double cx : cross_x)
    clear.push_back({ cx + 120 - 3, cx + 120 + 3 });  // u = x + 120 along the road
  furnishStreetSide(w, rng, 0, shops, clear, &id);
  furnishStreetSide(w, rng, 0, other, clear, &id);
  const uint32_t steel = w->addSurface({ kStaticLabel, 0.5f, 80, 80, 85 });
  const uint32_t wood = w->addSurface({ kStaticLabel, 0.3f, 140, 100, 60 });
  for (double side : { -1.0, 1.0 })
  {
    for (double x = -110; x < 150; x += 2.5)
    {
      bool near_crossing = false;
      for (double cx : cross_x)
        near_crossing |= std::abs(x - cx) < 3.0;
      if (near_crossing)
        continue;
      const double y = side * (r.half_width + 0.3), z = w->terrain.height(x, y);
      w->addStatic(makeCylinder(x, y, 0.1, z - 0.1, z + 0.9, steel));  // bollards
    }
    for (double x = -100 + rng.uniform(0, 8); x < 150; x += rng.uniform(14, 22))
    {
      bool near_crossing = false;
      for (double cx : cross_x)
        near_crossing |= std::abs(x - cx) < 4.0 || std::abs(x + 4 - cx) < 4.0;
      if (near_crossing)
        continue;
      addTree(w, rng, x, side * (r.half_width + 1.3));
      const double y = side * (r.half_width + 1.3), z = w->terrain.height(x + 4, y);
      w->addStatic(makeBox(x + 4, y, 0, 1.8, 0.5, z, z + 0.45, wood));  // bench
    }
  }
}
}  // namespace sim
}  // namespace lidar_tracking
