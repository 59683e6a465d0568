/**
 * @file actors.h
 * @brief Builders for road users made of several shapes: cars (body + cabin + wheels), vans,
 * trucks, buses, pedestrians and cyclists of human size.
 */
#pragma once

#include "lidar_tracking/sim/rng.h"
#include "lidar_tracking/sim/world.h"

namespace lidar_tracking
{
namespace sim
{
/// @brief Road-user kinds the builders know.
enum class ActorKind
{
  Car,
  Van,
  Truck,
  Bus,
  Pedestrian,
  Cyclist
};

/**
 * @brief Build a road user of the given kind (random colour and size variation from rng),
 * register its surfaces (label 1000 + id) in the world and add it.
 * @return the id
 */
uint32_t addActor(World* world, Rng& rng, ActorKind kind, uint32_t id, const Trajectory& trajectory,
                  double t_begin = -1e9, double t_end = 1e9);

/// @brief A parked (still) road user at (x, y) with heading yaw.
uint32_t addParked(World* world, Rng& rng, ActorKind kind, uint32_t id, double x, double y, double yaw);
}  // namespace sim
}  // namespace lidar_tracking
