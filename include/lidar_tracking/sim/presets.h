/**
 * @file presets.h
 * @brief Named scenarios: a world (terrain, structure, road users, ego) per preset and seed.
 *
 * The seed varies the scenery (buildings, trees, parked cars, colours, extra pedestrians);
 * the scripted road users keep their choreography so every seed shows the same manoeuvres.
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lidar_tracking/sim/world.h"

namespace lidar_tracking
{
namespace sim
{
/// @brief "urban_intersection" (default), "multi_lane", "hilly_street", "crowded_pedestrian".
std::vector<std::string> presetNames();
/// @brief True if name is a preset.
bool isPreset(const std::string& name);
/// @brief Build the preset's world. Throws std::invalid_argument on an unknown name.
void buildPreset(const std::string& name, uint64_t seed, World* world);

/// @name One builder per preset (presets.cpp dispatches).
/// @{
void buildUrbanIntersection(uint64_t seed, World* world);
void buildMultiLane(uint64_t seed, World* world);
void buildHillyStreet(uint64_t seed, World* world);
void buildCrowdedPedestrian(uint64_t seed, World* world);
/// @}
}  // namespace sim
}  // namespace lidar_tracking
