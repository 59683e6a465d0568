/**
 * @file shapes.h
 * @brief Solid primitives of the simulated world and their exact ray intersections.
 *
 * Every primitive is upright (rotated about z only), which is what makes the per-column
 * casting cheap: all beams of one lidar azimuth (and all pixels of one camera column) lie in a
 * vertical plane, so the 2D crossing of that plane with a primitive's footprint (its "span")
 * is computed once per column and each ray then needs only a few flops.
 *
 * Ray convention: a ray leaves the origin (ox, oy, oz) along the horizontal unit direction
 * (dx, dy) with slope s = tan(elevation); its point at horizontal distance t is
 * (ox + t dx, oy + t dy, oz + s t). Hit distances are horizontal distances t.
 */
#pragma once

#include <cstdint>
#include <limits>

namespace lidar_tracking
{
namespace sim
{
/// @brief What a ray can hit: label for the lidar point plus appearance.
struct Surface
{
  uint32_t label = 0;         ///< PointLabel value (1 ground, 2 static, 500 + k hedge, 1000 + id road user)
  float reflectivity = 0.2f;  ///< lidar intensity at normal incidence, in [0, 1]
  uint8_t r = 128, g = 128, b = 128;  ///< colour for the camera
  /// Foliage: a return comes from up to this far (m) beyond the outer surface along the beam,
  /// spread evenly over the rays (0 = a hard surface).
  float penetration = 0.0f;
};

/// @brief Kinds of primitive.
enum class ShapeKind : uint8_t
{
  Box,       ///< upright box: footprint rectangle, z range
  Cylinder,  ///< vertical cylinder: footprint circle, z range
  Ellipsoid  ///< upright ellipsoid (yaw-rotated semi-axes)
};

/// @brief One upright primitive, in world (or, for road-user parts, object-local) coordinates.
struct Shape
{
  ShapeKind kind = ShapeKind::Box;
  double cx = 0, cy = 0;  ///< footprint centre
  double cz = 0;          ///< ellipsoid centre height (unused by prisms)
  double yaw = 0;         ///< rotation about z
  double ex = 0, ey = 0;  ///< half length / half width (box), radius (cylinder: ex), semi-axes
  double ez = 0;          ///< ellipsoid vertical semi-axis
  double z0 = 0, z1 = 0;  ///< vertical extent (prisms; derived for ellipsoids)
  uint32_t surface = 0;   ///< index into the world's surface palette
  double cos_yaw = 1, sin_yaw = 0;  ///< cached
  double radius = 0;      ///< bounding circle of the footprint

  /// @brief Refresh cos/sin/radius/z-extent after editing the fields.
  void finalize();
  /// @brief This shape (given in an object frame) placed at (x, y, z) with heading yaw.
  Shape placed(double x, double y, double z, double heading) const;
};

/// @brief Upright box of the given length (along yaw), width and z range.
Shape makeBox(double cx, double cy, double yaw, double length, double width, double z0, double z1,
              uint32_t surface);
/// @brief Vertical cylinder.
Shape makeCylinder(double cx, double cy, double radius, double z0, double z1, uint32_t surface);
/// @brief Upright ellipsoid with semi-axes a (along yaw), b, c (vertical).
Shape makeEllipsoid(double cx, double cy, double cz, double a, double b, double c, double yaw,
                    uint32_t surface);

/// @brief The crossing of one column's vertical plane with one shape.
struct Span
{
  double t_in = 0, t_out = 0;  ///< horizontal distances where the ray enters/leaves the footprint
  float nx = 0, ny = 0;        ///< outward side normal at t_in (prisms)
  double qa = 0, qb = 0, qc = 0;  ///< ellipsoid footprint quadratic q(t) = qa t^2 + qb t + qc
  double ox = 0, oy = 0, dx = 1, dy = 0;  ///< the horizontal ray (ellipsoid normals need it)
  const Shape* shape = nullptr;
};

/// @brief Result of one ray.
struct RayHit
{
  double t = std::numeric_limits<double>::infinity();  ///< horizontal distance; inf = miss
  float nx = 0, ny = 0, nz = 1;  ///< outward unit normal at the hit
  uint32_t surface = 0;
  bool hit() const { return t < std::numeric_limits<double>::infinity(); }
};

/**
 * @brief Crossing of the horizontal ray (ox, oy) + t (dx, dy), t >= 0, with the footprint.
 * @return false if the ray misses the footprint (or it lies behind the origin).
 */
bool columnSpan(const Shape& shape, double ox, double oy, double dx, double dy, Span* span);

/**
 * @brief Nearest hit of the ray with slope s from height oz inside a span.
 * @return true and fills hit (t, normal, surface) if the ray hits the solid.
 */
bool hitSpan(const Span& span, double oz, double s, RayHit* hit);

/// @brief Convenience for tests: exact nearest hit of one 3D ray with one shape.
RayHit intersect(const Shape& shape, double ox, double oy, double oz, double dx, double dy, double s);
}  // namespace sim
}  // namespace lidar_tracking
