// multi_lane: a straight six-lane road on a 2 % grade with noise-barrier walls. The ego keeps
// the middle lane and slows behind a car that brakes hard; a car changes lanes in front of it,
// a faster car overtakes, a truck is overtaken, oncoming traffic (with a bus) enters range.
#include <cmath>

#include "lidar_tracking/sim/actors.h"
#include "lidar_tracking/sim/presets.h"
#include "lidar_tracking/sim/scenery.h"

namespace lidar_tracking
{
namespace sim
{
void buildMultiLane(uint64_t seed, World* w)
{
  Rng rng(seed * 6151 + 2);
  TerrainParams tp;
  tp.min_x = -150, tp.max_x = 400, tp.min_y = -60, tp.max_y = 60;
  tp.grade_x = 0.02;
  tp.hills.push_back({ 150, 45, 30, 4.0 });
  Road r;
  r.ax = -150, r.ay = 0, r.bx = 400, r.by = 0;
  r.lanes_per_direction = 3;
  r.half_width = 11.0;  // three 3.5 m lanes and a 0.5 m shoulder each way
  r.sidewalk_width = 2.0;
  r.crown = 0.015;
  r.solid_centre = true;
  tp.roads = { r };
  w->terrain = Terrain(tp);
  const double kPi = M_PI;
  uint32_t id = 1;
  // 1 car ahead in the ego's lane, braking hard at t = 6 s and recovering.
  addActor(w, rng, ActorKind::Car, id++,
           Trajectory(Path(-25, -5.25, 0).line(600), SpeedProfile(13).hold(6).accelerateTo(6, 4.0).hold(1.5).accelerateTo(13, 1.5)));
  // 2 faster car overtaking in the left lane.
  addActor(w, rng, ActorKind::Car, id++, Trajectory(Path(-95, -1.75, 0).line(700), SpeedProfile(18)));
  // 3 truck in the right lane, overtaken by the ego.
  addActor(w, rng, ActorKind::Truck, id++, Trajectory(Path(-20, -8.75, 0).line(600), SpeedProfile(9.5)));
  // 4 car changing from the right lane into the middle lane ahead.
  addActor(w, rng, ActorKind::Car, id++,
           Trajectory(Path(15, -8.75, 0).line(30).laneChange(3.5, 40).line(600), SpeedProfile(12)));
  // 5 van in the right lane far ahead, slowing down to 8 m/s.
  addActor(w, rng, ActorKind::Van, id++,
           Trajectory(Path(70, -8.75, 0).line(600), SpeedProfile(11).hold(4).accelerateTo(8, 1.0)));
  // Oncoming (westbound) traffic entering range.
  const double lanes[3] = { 1.75, 5.25, 8.75 };
  const ActorKind kinds[6] = { ActorKind::Car, ActorKind::Bus, ActorKind::Car, ActorKind::Van, ActorKind::Car, ActorKind::Car };
  for (int k = 0; k < 6; ++k)
  {
    const double x0 = 140 + 45 * k + rng.uniform(-8, 8);
    const double lane = lanes[(k * 2 + 1) % 3];
    const double v = kinds[k] == ActorKind::Bus ? 12.0 : rng.uniform(13.5, 16.5);
    addActor(w, rng, kinds[k], id++, Trajectory(Path(x0, lane, kPi).line(800), SpeedProfile(v)));
  }
  // 12 a car changing lanes left in the oncoming carriageway.
  addActor(w, rng, ActorKind::Car, id++,
           Trajectory(Path(260, 5.25, kPi).line(60).laneChange(-3.5, 45).line(600), SpeedProfile(15)));

  // Ego: middle lane, slows behind car 1, then back up to speed.
  w->setEgo(Trajectory(Path(-60, -5.25, 0).line(800),
                       SpeedProfile(13).hold(6.5).accelerateTo(8, 2.5).hold(2).accelerateTo(14, 1.2)));

  // Noise barriers with gaps, lamp posts on both verges, trees and bushes behind.
  for (double side : { -1.0, 1.0 })
  {
    const double y_wall = side * (r.half_width + r.sidewalk_width + 1.0);
    for (double x = -150; x < 400;)
    {
      const double len = rng.uniform(40, 90);
      addWall(w, x, y_wall, std::min(400.0, x + len), y_wall, rng.uniform(2.5, 4.0), 0.3);
      x += len + rng.uniform(8, 25);
    }
    for (double x = -140 + rng.uniform(0, 20); x < 400; x += 40)
      addPole(w, x, side * (r.half_width + 0.8), 9.0, side > 0 ? -kPi / 2 : kPi / 2, false);
    for (double x = -150 + rng.uniform(0, 10); x < 400; x += rng.uniform(8, 20))
    {
      const double y = side * (r.half_width + r.sidewalk_width + rng.uniform(3.5, 12));
      if (rng.bernoulli(0.6))
        addTree(w, rng, x, y);
      else
        addBush(w, rng, x, y);
    }
    for (double x = -150 + rng.uniform(0, 30); x < 400; x += rng.uniform(30, 60))
      addBuilding(w, rng, x, side * rng.uniform(32, 45), 0, rng.uniform(12, 30), rng.uniform(10, 18), rng.uniform(6, 25));
  }
}
}  // namespace sim
}  // namespace lidar_tracking
