// hilly_street: a residential street that climbs 6 m over a crest and dips again, on a hillside
// that falls across the road. Ahead of the ego the ground rises at up to 15 %, behind it falls:
// no single plane fits the ground. The ego climbs, stops for a pedestrian at a crosswalk near
// the crest, and drives on; cars come down the hill, a cyclist climbs, cars are parked uphill.
#include <cmath>

#include "lidar_tracking/sim/actors.h"
#include "lidar_tracking/sim/presets.h"
#include "lidar_tracking/sim/scenery.h"

namespace lidar_tracking
{
namespace sim
{
void buildHillyStreet(uint64_t seed, World* w)
{
  Rng rng(seed * 3571 + 3);
  TerrainParams tp;
  tp.min_x = -120, tp.max_x = 250, tp.min_y = -80, tp.max_y = 80;
  tp.grade_y = 0.04;  // hillside: falls towards -y
  tp.ramps.push_back({ 0, 0, 1, 0, 5, 60, 6.0 });     // climb, max 15 %
  tp.ramps.push_back({ 0, 0, 1, 0, 110, 50, -4.0 });  // and down the other side
  tp.hills.push_back({ -30, 70, 25, 4.0 });
  Road r;
  r.ax = -120, r.ay = 0, r.bx = 250, r.by = 0;
  r.half_width = 5.5;
  r.sidewalk_width = 2.5;
  r.crown = 0.025;
  tp.roads = { r };
  tp.crosswalks = { { 72, 0, 0, 1, 5.5, 1.5 } };
  w->terrain = Terrain(tp);
  const double kPi = M_PI;
  uint32_t id = 1;
  // 1 car ahead climbing; 2, 3 cars coming down (3 stops for the pedestrian); 4 a fast cyclist
  // coming down.
  addActor(w, rng, ActorKind::Car, id++, Trajectory(Path(-5, -1.75, 0).line(600), SpeedProfile(9).hold(2).accelerateTo(11, 1.0)));
  addActor(w, rng, ActorKind::Car, id++, Trajectory(Path(150, 1.75, kPi).line(600), SpeedProfile(11)));
  addActor(w, rng, ActorKind::Van, id++,
           Trajectory(Path(215, 1.75, kPi).line(600), SpeedProfile(12).stopAt(137, 2.5).wait(3.0).accelerateTo(10, 1.5)));
  addActor(w, rng, ActorKind::Cyclist, id++, Trajectory(Path(185, 2.2, kPi).line(400), SpeedProfile(10)));
  // 5 pedestrian crossing at the crest crosswalk while the ego waits.
  addActor(w, rng, ActorKind::Pedestrian, id++,
           Trajectory(Path(72.5, -7.5, kPi / 2).line(15).arc(0.5, kPi / 2).line(40), SpeedProfile(0).wait(7.5).accelerateTo(1.2, 1.0)));
  // 6, 7 pedestrians walking up and down the sidewalks.
  addActor(w, rng, ActorKind::Pedestrian, id++, Trajectory(Path(10, -7.7, 0).line(200), SpeedProfile(1.1)));
  addActor(w, rng, ActorKind::Pedestrian, id++, Trajectory(Path(95, 7.7, kPi).line(200), SpeedProfile(1.4)));
  // 8 truck coming down, entering range, queueing behind the van.
  addActor(w, rng, ActorKind::Truck, id++,
           Trajectory(Path(245, 1.75, kPi).line(600), SpeedProfile(10).stopAt(155, 2.0).wait(1.0).accelerateTo(9, 1.0)));

  // Ego: climbs the ramp, stops before the crosswalk, then goes on over the crest.
  w->setEgo(Trajectory(Path(-40, -1.75, 0).line(600),
                       SpeedProfile(9).stopAt(107.0, 2.0).wait(3.5).accelerateTo(8, 1.5)));

  const std::vector<std::pair<double, double>> clear = { { 188, 198 } };  // around the crosswalk (u = x + 120)
  StreetSide up;
  up.side = 1;
  up.building_setback = 3.0;  // front gardens with bushes and hedges
  up.hedge_probability = 0.7;
  up.hedge_seed = seed * 7717 + 31;
  StreetSide down = up;
  down.side = -1;
  down.hedge_seed = seed * 7717 + 32;
  furnishStreetSide(w, rng, 0, up, clear, &id);
  furnishStreetSide(w, rng, 0, down, clear, &id);
}
}  // namespace sim
}  // namespace lidar_tracking
