/**
 * @file scenery.h
 * @brief Static structure builders: buildings, walls, poles, trees, bushes, and a helper that
 * lines a road with them (and with parked cars).
 */
#pragma once

#include <utility>
#include <vector>

#include "lidar_tracking/sim/actors.h"
#include "lidar_tracking/sim/rng.h"
#include "lidar_tracking/sim/world.h"

namespace lidar_tracking
{
namespace sim
{
/// @brief Upright building (footprint centre, heading, size), standing on the terrain.
void addBuilding(World* w, Rng& rng, double x, double y, double yaw, double length, double depth, double height);
/// @brief Thin wall from (x0, y0) to (x1, y1).
void addWall(World* w, double x0, double y0, double x1, double y1, double height, double thickness);
/// @brief Lamp post or sign pole; `arm_yaw` points the lamp arm (over the road).
void addPole(World* w, double x, double y, double height, double arm_yaw, bool sign);
/// @brief Tree: trunk and canopy.
void addTree(World* w, Rng& rng, double x, double y);
/// @brief Bush: a low ellipsoid. With @p place false its shape is drawn from @p rng but nothing
/// is added (the generator's stream stays that of a street with the bush).
void addBush(World* w, Rng& rng, double x, double y, bool place = true);

/**
 * @brief Trimmed hedge along (x0, y0) -> (x1, y1): foliage (returns up to 0.35 m deep into it)
 * in segments of at most 3 m that follow the ground, with its own label and ground truth
 * (World::staticObjects()) so that the evaluation can tell whether it is split into several
 * boxes. At most 500 hedges per world (labels 500-999).
 */
void addHedge(World* w, Rng& rng, double x0, double y0, double x1, double y1, double depth, double height);

/// @brief How to line one side of a road.
struct StreetSide
{
  double side = 1;                 ///< +1 left of the road direction, -1 right
  bool buildings = true;
  bool trees = true;
  bool poles = true;
  bool parked = true;              ///< parked cars along the curb
  double parking_offset = 4.5;     ///< centre line to parked car centre, m
  double building_setback = 1.0;   ///< behind the sidewalk, m
  /// Share of building lots with a hedge along the front of the garden (behind the sidewalk).
  /// Hedges draw from their own generator, seeded with hedge_seed, so that adding them leaves
  /// the rest of the street as it was.
  double hedge_probability = 0.0;
  uint64_t hedge_seed = 0;
};

/**
 * @brief Line one side of road `road_index` with structure and parked road users.
 * @param keep_clear intervals of distance along the road left empty (intersections, crossings)
 * @param next_id    next free object id (advanced for every parked road user)
 */
void furnishStreetSide(World* w, Rng& rng, int road_index, const StreetSide& side,
                       const std::vector<std::pair<double, double>>& keep_clear, uint32_t* next_id);
}  // namespace sim
}  // namespace lidar_tracking
