#include "lidar_tracking/sim/presets.h"

#include <stdexcept>

namespace lidar_tracking
{
namespace sim
{
std::vector<std::string> presetNames()
{
  return { "urban_intersection", "multi_lane", "hilly_street", "crowded_pedestrian" };
}

bool isPreset(const std::string& name)
{
  for (const std::string& n : presetNames())
    if (n == name)
      return true;
  return false;
}

void buildPreset(const std::string& name, uint64_t seed, World* world)
{
  if (name == "urban_intersection")
    buildUrbanIntersection(seed, world);
  else if (name == "multi_lane")
    buildMultiLane(seed, world);
  else if (name == "hilly_street")
    buildHillyStreet(seed, world);
  else if (name == "crowded_pedestrian")
    buildCrowdedPedestrian(seed, world);
  else
    throw std::invalid_argument("unknown preset '" + name + "'");
}
}  // namespace sim
}  // namespace lidar_tracking
