/**
 * @file world.h
 * @brief The simulated world: terrain, static structure, road users with trajectories, ego.
 *
 * Road users are rigid sets of upright shapes in an object frame (x forward, y left, z up,
 * origin on the ground under the box centre) carried along an analytic trajectory; they stay
 * level (no pitch/roll) and sit on the ground at their centre. Ground truth comes from the same
 * trajectories, so it is exact by construction.
 */
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lidar_tracking/sim/shapes.h"
#include "lidar_tracking/sim/terrain.h"
#include "lidar_tracking/sim/trajectory.h"

namespace lidar_tracking
{
namespace sim
{
/// @brief Point labels, same values as lidar_tracking::PointLabel (kept here so the simulator
/// library needs no PCL headers).
constexpr uint32_t kGroundLabel = 1;
constexpr uint32_t kStaticLabel = 2;
constexpr uint32_t kHedgeLabelBase = 500;  ///< 500 + k: static object k (hedges), up to 999
constexpr uint32_t kObjectLabelBase = 1000;

/// @brief Object classes, same values as TrackedObject::CLASS_*.
enum ObjectClass : uint8_t
{
  kCar = 1,
  kTruck = 2,
  kBus = 3,
  kCyclist = 4,
  kPedestrian = 5
};

/// @brief Ground truth of a static object whose points carry their own label (a hedge): its
/// box in the world frame. Static structure otherwise has no ground truth.
struct StaticObject
{
  uint32_t id = 0;  ///< its points' label is kHedgeLabelBase + id
  double x = 0, y = 0, z = 0, yaw = 0;  ///< box centre, heading of its length
  double length = 0, width = 0, height = 0;
};

/// @brief A road user: shapes in its own frame plus a trajectory and a lifetime.
struct RoadUser
{
  uint32_t id = 0;
  uint8_t cls = kCar;
  std::string kind;            ///< "car", "van", "truck", ... (documentation and tests)
  std::vector<Shape> parts;    ///< object frame
  Trajectory trajectory{ Path(0, 0, 0), SpeedProfile(0) };
  double t_begin = -std::numeric_limits<double>::infinity();  ///< exists from ...
  double t_end = std::numeric_limits<double>::infinity();     ///< ... until
  // Box around all parts in the object frame (filled by World::addRoadUser).
  double box_cx = 0, box_cy = 0, box_cz = 0, length = 0, width = 0, height = 0;
};

/// @brief Exact state of a road user (or the ego) at one instant, in the world (odom) frame.
struct ObjectState
{
  uint32_t id = 0;
  uint8_t cls = 0;
  PlanarState planar;    ///< x, y, yaw, velocities, yaw rate, accelerations (ground point)
  double z = 0;          ///< ground height under the object
  double vz = 0;         ///< d z / d t from the terrain gradient
  double box_x = 0, box_y = 0, box_z = 0;  ///< box centre
  double length = 0, width = 0, height = 0;
};

/// @brief Everything the sensors can see, and the ground truth.
class World
{
public:
  World();

  /// @brief Add a surface to the palette and return its index.
  uint32_t addSurface(const Surface& s);
  /// @brief Add static structure (label 2 surfaces).
  void addStatic(const Shape& s) { static_shapes_.push_back(s); }
  /// @brief Record the ground truth of a static object (its shapes are added with addStatic).
  void addStaticObject(const StaticObject& o) { static_objects_.push_back(o); }
  /// @brief Add a road user; computes its box. Its part surfaces must carry label 1000 + id.
  void addRoadUser(RoadUser user);
  /// @brief Set the ego trajectory (the ego is not rendered: it carries the sensors).
  void setEgo(const Trajectory& ego) { ego_ = ego; }

  /// @brief All shapes (static + active road users) placed at time t.
  void shapesAt(double t, std::vector<Shape>* out) const;
  /// @brief Exact states of the road users that exist at time t.
  std::vector<ObjectState> objectsAt(double t) const;
  /// @brief Exact ego state (ground point under base_link) at time t.
  ObjectState egoAt(double t) const;

  Terrain terrain;
  const std::vector<Surface>& surfaces() const { return surfaces_; }
  const std::vector<RoadUser>& roadUsers() const { return users_; }
  const std::vector<Shape>& staticShapes() const { return static_shapes_; }
  const std::vector<StaticObject>& staticObjects() const { return static_objects_; }

private:
  ObjectState stateOf(const Trajectory& traj, double t) const;
  std::vector<Surface> surfaces_;
  std::vector<Shape> static_shapes_;
  std::vector<StaticObject> static_objects_;
  std::vector<RoadUser> users_;
  Trajectory ego_{ Path(0, 0, 0), SpeedProfile(0) };
};
}  // namespace sim
}  // namespace lidar_tracking
