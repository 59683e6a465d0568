/**
 * @file terrain.h
 * @brief Ground of the simulated world: smooth base relief plus a road layout with crowned
 * carriageways, raised sidewalks behind curbs, dropped kerbs at crosswalks, and markings.
 *
 * The height is a function h(x, y) that is smooth except at curbs, where it steps. The ray
 * caster samples it along each column and refines crossings by bisection, which converges onto
 * a step, so curb faces come out as exact vertical faces.
 */
#pragma once

#include <cstdint>
#include <vector>

namespace lidar_tracking
{
namespace sim
{
/// @brief Ground materials; their values are also the surface-palette indices of the ground.
enum TerrainMaterial : uint32_t
{
  kAsphalt = 0,
  kMarking = 1,
  kCurb = 2,
  kSidewalk = 3,
  kGrass = 4,
  kNumTerrainMaterials = 5
};

/// @brief A straight road: carriageway between two curbs, sidewalks behind them.
struct Road
{
  double ax = 0, ay = 0, bx = 0, by = 0;  ///< centre line end points
  double half_width = 3.5;     ///< centre line to curb, m
  double sidewalk_width = 3.0; ///< curb to the back of the sidewalk, m
  double curb_height = 0.15;   ///< m
  double crown = 0.02;         ///< cross-fall from the centre line to the curb (2 %)
  double lane_width = 3.5;     ///< m
  int lanes_per_direction = 1; ///< lane lines at every lane_width from the centre
  bool solid_centre = false;   ///< solid (true) or dashed centre line
};

/// @brief A zebra crossing; the sidewalk curbs are dropped to road level next to it.
struct Crosswalk
{
  double cx = 0, cy = 0;      ///< centre
  double ux = 1, uy = 0;      ///< unit direction of walking (across the road)
  double half_length = 4.0;   ///< along the walking direction (half the road width)
  double half_width = 1.5;    ///< across it
};

/// @brief Gaussian hill h * exp(-r^2 / (2 sigma^2)).
struct Hill
{
  double cx = 0, cy = 0, sigma = 20, height = 2;
};

/// @brief A ramp: rises by `rise` along (ux, uy), smoothly (C1) between start and start+length.
struct Ramp
{
  double px = 0, py = 0;  ///< reference point
  double ux = 1, uy = 0;  ///< unit direction of the rise
  double start = 0, length = 20, rise = 2;
};

/// @brief All terrain parameters.
struct TerrainParams
{
  double base_height = 0;       ///< m at the origin
  double grade_x = 0, grade_y = 0;  ///< linear slopes (e.g. 0.01 = 1 %)
  std::vector<Hill> hills;
  std::vector<Ramp> ramps;
  std::vector<Road> roads;
  std::vector<Crosswalk> crosswalks;
  double min_x = -150, max_x = 150, min_y = -150, max_y = 150;  ///< extent of the map
};

/// @brief Terrain sample: height, material and whether a car may drive there.
struct GroundSample
{
  double z = 0;
  uint32_t material = kGrass;
  bool drivable = false;
};

/// @brief The ground of the world.
class Terrain
{
public:
  explicit Terrain(TerrainParams params = TerrainParams());

  /// @brief Ground height at (x, y) (the hot path of the ray caster).
  double height(double x, double y) const;
  /// @brief Height, material and drivability at (x, y).
  GroundSample sample(double x, double y) const;
  /// @brief Height of the smooth relief alone (no road layout).
  double baseHeight(double x, double y) const;
  /// @brief True on a carriageway.
  bool drivable(double x, double y) const { return sample(x, y).drivable; }
  const TerrainParams& params() const { return p_; }

private:
  struct RoadFrame
  {
    double ux, uy, length;
  };
  /// Height offset of the road layout relative to the base relief; also reports the material.
  double layout(double x, double y, uint32_t* material, bool* drivable) const;
  double curbCut(double x, double y) const;

  TerrainParams p_;
  std::vector<RoadFrame> frames_;
};
}  // namespace sim
}  // namespace lidar_tracking
