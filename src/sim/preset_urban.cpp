// urban_intersection: two crossing two-lane streets with parking lanes, sidewalks, crosswalks.
// The ego brakes to a stop before the intersection, waits for oncoming traffic and a crossing
// pedestrian, then turns left. Around it: a lead car, oncoming cars, a right-turner, a truck and
// a bus (entering range from 170 m, a car hidden behind it for several sweeps), a cyclist,
// pedestrians crossing and walking, parked cars along both streets.
#include <cmath>

#include "lidar_tracking/sim/actors.h"
#include "lidar_tracking/sim/presets.h"
#include "lidar_tracking/sim/scenery.h"

namespace lidar_tracking
{
namespace sim
{
void buildUrbanIntersection(uint64_t seed, World* w)
{
  Rng rng(seed * 7919 + 1);
  TerrainParams tp;
  tp.grade_x = 0.01;
  tp.grade_y = -0.005;
  tp.hills.push_back({ 70, 90, 45, 3.0 });
  tp.hills.push_back({ -80, -90, 35, -1.5 });
  Road ew;
  ew.ax = -150, ew.ay = 0, ew.bx = 150, ew.by = 0;
  ew.half_width = 5.5;
  Road ns = ew;
  ns.ax = 0, ns.ay = -150, ns.bx = 0, ns.by = 150;
  tp.roads = { ew, ns };
  tp.crosswalks = { { -8.0, 0, 0, 1, 5.5, 1.5 }, { 8.0, 0, 0, 1, 5.5, 1.5 }, { 0, -8.0, 1, 0, 5.5, 1.5 },
                    { 0, 8.0, 1, 0, 5.5, 1.5 } };
  w->terrain = Terrain(tp);

  uint32_t id = 1;
  // Scripted road users first so their ids are the same for every seed.
  const double kPi = M_PI;
  // 1 lead car, eastbound ahead of the ego, straight through.
  addActor(w, rng, ActorKind::Car, id++,
           Trajectory(Path(0, -1.75, 0).line(400), SpeedProfile(8).hold(3).accelerateTo(11, 1.0)));
  // 2 oncoming car and 3 oncoming van, westbound: the reason the ego waits.
  addActor(w, rng, ActorKind::Car, id++, Trajectory(Path(60, 1.75, kPi).line(400), SpeedProfile(10)));
  addActor(w, rng, ActorKind::Van, id++, Trajectory(Path(110, 1.75, kPi).line(400), SpeedProfile(10)));
  // 4 truck, northbound straight through.
  addActor(w, rng, ActorKind::Truck, id++, Trajectory(Path(1.75, -70, kPi / 2).line(400), SpeedProfile(9)));
  // 5 southbound car turning right (west), slowing for the turn.
  addActor(w, rng, ActorKind::Car, id++,
           Trajectory(Path(-1.75, 25, -kPi / 2).line(17.25).arc(6.0, -kPi / 2).line(300),
                      SpeedProfile(7).accelerateTo(5, 1.5).holdUntil(17.25 + 9.42).accelerateTo(10, 2.0)));
  // 6 cyclist, eastbound near the parked cars.
  addActor(w, rng, ActorKind::Cyclist, id++, Trajectory(Path(-20, -2.6, 0).line(400), SpeedProfile(5)));
  // 7 pedestrian crossing the west arm in front of the stopped ego, then walking west.
  addActor(w, rng, ActorKind::Pedestrian, id++,
           Trajectory(Path(-7.4, -7.8, kPi / 2).line(15.2).arc(0.6, kPi / 2).line(60),
                      SpeedProfile(0).wait(1.0).accelerateTo(1.3, 1.0)));
  // 8, 9 pedestrians walking along the sidewalks; 10 standing at a corner.
  addActor(w, rng, ActorKind::Pedestrian, id++, Trajectory(Path(-40, 7.8, 0).line(200), SpeedProfile(1.4)));
  addActor(w, rng, ActorKind::Pedestrian, id++, Trajectory(Path(7.8, 45, -kPi / 2).line(200), SpeedProfile(1.2)));
  addParked(w, rng, ActorKind::Pedestrian, id++, 7.2, -7.0, 2.4);
  // 11 pedestrian crossing the north arm after the truck has passed.
  addActor(w, rng, ActorKind::Pedestrian, id++,
           Trajectory(Path(7.4, 8.0, kPi).line(15), SpeedProfile(0).wait(9).accelerateTo(1.3, 1.0)));
  // 12 bus westbound entering range, 13 a car behind it (hidden for several sweeps).
  addActor(w, rng, ActorKind::Bus, id++, Trajectory(Path(170, 1.75, kPi).line(400), SpeedProfile(9)));
  addActor(w, rng, ActorKind::Car, id++, Trajectory(Path(188, 1.75, kPi).line(400), SpeedProfile(9)));
  // 14 southbound car stopping at the north stop line, waiting, then going.
  addActor(w, rng, ActorKind::Car, id++,
           Trajectory(Path(-1.75, 100, -kPi / 2).line(400),
                      SpeedProfile(10).stopAt(87.5, 2.5).wait(7.0).accelerateTo(8, 2.0)));
  // 15 a van pulling out of a parking space on the east arm and driving east.
  addActor(w, rng, ActorKind::Van, id++,
           Trajectory(Path(30, -4.5, 0).laneChange(2.75, 14).line(300),
                      SpeedProfile(0).wait(4.0).accelerateTo(7, 1.5)));

  // The ego: east, brake to stand before the crosswalk, wait, turn left, accelerate north.
  w->setEgo(Trajectory(Path(-50, -1.75, 0).line(43.75).arc(8.0, kPi / 2).line(300),
                       SpeedProfile(8).stopAt(37.5, 2.0).wait(4.5).accelerateTo(6, 1.5).hold(2).accelerateTo(10, 1.0)));

  // Scenery (seeded). Keep the intersection and crosswalks clear.
  const std::vector<std::pair<double, double>> clear = { { 139, 161 } };
  const std::vector<std::pair<double, double>> clear_ew_south = { { 139, 161 }, { 174, 200 } };  // van 15 pulls out here
  StreetSide north;
  north.side = 1;
  StreetSide south = north;
  south.side = -1;
  furnishStreetSide(w, rng, 0, north, clear, &id);
  furnishStreetSide(w, rng, 0, south, clear_ew_south, &id);
  StreetSide west = north, east = south;
  furnishStreetSide(w, rng, 1, west, clear, &id);
  furnishStreetSide(w, rng, 1, east, clear, &id);
  // A few bushes and a wall at the corners.
  addWall(w, -22, 9.6, -12, 9.6, 1.2, 0.25);
  addBush(w, rng, 12, -10.5);
  addBush(w, rng, -11, -11);
}
}  // namespace sim
}  // namespace lidar_tracking
