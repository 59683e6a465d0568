// Ray-shape and ray-terrain intersections against hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>

#include "lidar_tracking/sim/ray_caster.h"
#include "lidar_tracking/sim/shapes.h"
#include "lidar_tracking/sim/terrain.h"
#include "lidar_tracking/sim/world.h"

using namespace lidar_tracking::sim;

TEST(SimShapes, BoxSideAndTop)
{
  const Shape box = makeBox(10, 0, 0, 2, 2, 0, 2, 7);
  // Level ray at z = 1 enters the near face x = 9.
  RayHit h = intersect(box, 0, 0, 1, 1, 0, 0);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 9.0, 1e-9);
  EXPECT_NEAR(h.nx, -1.0, 1e-6);
  EXPECT_EQ(h.surface, 7u);
  // From z = 3 with slope -0.1: above the box at x = 9 (z = 2.1), meets the top z = 2 at t = 10.
  h = intersect(box, 0, 0, 3, 1, 0, -0.1);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 10.0, 1e-9);
  EXPECT_NEAR(h.nz, 1.0, 1e-6);
  // Slope -0.2: z(9) = 1.2, inside the face.
  EXPECT_NEAR(intersect(box, 0, 0, 3, 1, 0, -0.2).t, 9.0, 1e-9);
  // Passes over (slope -0.05 gives z(11) = 2.45 > 2) and beside (y offset) the box.
  EXPECT_FALSE(intersect(box, 0, 0, 3, 1, 0, -0.05).hit());
  EXPECT_FALSE(intersect(box, 0, 1.5, 1, 1, 0, 0).hit());
  // Behind the origin: no hit.
  EXPECT_FALSE(intersect(box, 0, 0, 1, -1, 0, 0).hit());
}

TEST(SimShapes, RotatedBoxCorner)
{
  // A 2 x 2 box turned 45 deg shows a corner at x = 10 - sqrt(2).
  const Shape box = makeBox(10, 0, M_PI / 4, 2, 2, 0, 2, 0);
  EXPECT_NEAR(intersect(box, 0, 0, 1, 1, 0, 0).t, 10 - std::sqrt(2.0), 1e-9);
  // Along +y from (10, -5): the corner at y = -sqrt(2).
  EXPECT_NEAR(intersect(box, 10, -5, 1, 0, 1, 0).t, 5 - std::sqrt(2.0), 1e-9);
}

TEST(SimShapes, Cylinder)
{
  const Shape c = makeCylinder(5, 0.5, 1.0, 0, 3, 0);
  RayHit h = intersect(c, 0, 0, 1, 1, 0, 0);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 5 - std::sqrt(0.75), 1e-9);
  EXPECT_NEAR(h.nx, -std::sqrt(0.75), 1e-6);
  EXPECT_NEAR(h.ny, -0.5, 1e-6);
  // Top cap: from z = 5 falling at slope -0.45 is at z = 3.2 over the rim (t = 4) and reaches
  // the top z = 3 at t = 2 / 0.45, inside the circle.
  h = intersect(c, 0, 0.5, 5, 1, 0, -0.45);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 2 / 0.45, 1e-9);
  EXPECT_NEAR(h.nz, 1.0, 1e-6);
  EXPECT_FALSE(intersect(c, 0, 1.6, 1, 1, 0, 0).hit());
}

TEST(SimShapes, SphereAndEllipsoid)
{
  const Shape s = makeEllipsoid(10, 0, 1, 1, 1, 1, 0, 0);
  RayHit h = intersect(s, 0, 0, 1, 1, 0, 0);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 9.0, 1e-9);
  EXPECT_NEAR(h.nx, -1.0, 1e-6);
  // Ray from (0,0,1) at 45 deg down towards the sphere's... a ray through the centre from above:
  // from (10 - 3, 0, 4) with slope -1 passes through (10, 0, 1): enters at 3 - 1/sqrt(2).
  EXPECT_NEAR(intersect(s, 7, 0, 4, 1, 0, -1).t, 3 - 1 / std::sqrt(2.0), 1e-9);
  // Ellipsoid a = 2 (along x), b = 1, c = 0.5, turned 90 deg: along x it is 1 m deep.
  const Shape e = makeEllipsoid(10, 0, 1, 2, 1, 0.5, M_PI / 2, 0);
  EXPECT_NEAR(intersect(e, 0, 0, 1, 1, 0, 0).t, 9.0, 1e-9);
  EXPECT_NEAR(intersect(e, 10, -5, 1, 0, 1, 0).t, 3.0, 1e-9);
  EXPECT_FALSE(intersect(e, 0, 0, 1.6, 1, 0, 0).hit());
}

namespace
{
Terrain curbTerrain()
{
  TerrainParams p;
  Road r;
  r.ax = -50, r.ay = 0, r.bx = 50, r.by = 0;
  r.half_width = 3.0;
  r.crown = 0.0;
  r.curb_height = 0.15;
  r.sidewalk_width = 3.0;
  p.roads = { r };
  return Terrain(p);
}
}  // namespace

TEST(SimWorld, ARoadUsersBoxIsTightAroundItsRoundParts)
{
  // A torso-like ellipsoid (semi-axes 0.14 x 0.22 m, yawed 90 deg: 0.44 m along x, 0.28 m
  // along y) and two leg cylinders of radius 0.075 m at y = +-0.1: the box is the parts' exact
  // extent, not their bounding circles (0.44 x 0.44 m for the ellipsoid alone).
  World w;
  RoadUser u;
  u.parts.push_back(makeEllipsoid(0.0, 0.0, 1.2, 0.14, 0.22, 0.33, M_PI / 2, 0));
  u.parts.push_back(makeCylinder(0.05, 0.1, 0.075, 0.0, 0.9, 0));
  u.parts.push_back(makeCylinder(0.05, -0.1, 0.075, 0.0, 0.9, 0));
  w.addRoadUser(u);
  const RoadUser& r = w.roadUsers().back();
  EXPECT_NEAR(r.length, 0.44, 1e-9);  // the ellipsoid's 2 x 0.22 along x
  EXPECT_NEAR(r.width, 0.35, 1e-9);   // the legs: 0.1 + 0.075 each side
  EXPECT_NEAR(r.height, 1.53, 1e-9);  // ground to the ellipsoid's top
  EXPECT_NEAR(r.box_cx, 0.0, 1e-9);
  EXPECT_NEAR(r.box_cy, 0.0, 1e-9);
}

TEST(SimTerrain, HeightsAroundACurb)
{
  const Terrain t = curbTerrain();
  EXPECT_NEAR(t.height(0, 2.9), 0.0, 1e-12);
  EXPECT_NEAR(t.height(0, 3.1), 0.15 + 0.015 * 0.1, 1e-12);
  EXPECT_TRUE(t.drivable(0, 2.9));
  EXPECT_FALSE(t.drivable(0, 3.1));
  EXPECT_EQ(t.sample(0, 3.1).material, static_cast<uint32_t>(kCurb));
  EXPECT_EQ(t.sample(0, 4.5).material, static_cast<uint32_t>(kSidewalk));
}

TEST(SimTerrain, RaysHitRoadCurbFaceAndSidewalk)
{
  const Terrain terrain = curbTerrain();
  const std::vector<Shape> none;
  ColumnCaster caster(terrain, none, 0, 0, 100);
  // From (0, 0, 1) looking along +y. Slopes ascending:
  //  -0.5     -> road at t = 2
  //  -0.3083  -> z(3) = 0.075: the curb face at t = 3, normal facing the sensor
  //  -0.2     -> sidewalk: 1 - 0.2 t = 0.15 + 0.015 (t - 3)  =>  t = 0.895 / 0.215
  const double slopes[3] = { -0.5, -(1 - 0.075) / 3, -0.2 };
  const double tmax[3] = { 100, 100, 100 };
  RayHit hits[3];
  caster.cast(1.0, 0, 1, slopes, tmax, 3, hits);
  EXPECT_NEAR(hits[0].t, 2.0, 1e-4);
  EXPECT_EQ(hits[0].surface, static_cast<uint32_t>(kAsphalt));
  EXPECT_NEAR(hits[1].t, 3.0, 1e-4);
  EXPECT_EQ(hits[1].surface, static_cast<uint32_t>(kCurb));
  EXPECT_NEAR(hits[1].ny, -1.0, 1e-6);
  EXPECT_NEAR(hits[1].nz, 0.0, 1e-6);
  EXPECT_NEAR(hits[2].t, 0.895 / 0.215, 1e-4);
  EXPECT_EQ(hits[2].surface, static_cast<uint32_t>(kSidewalk));
}

TEST(SimTerrain, NearestOfShapeAndGround)
{
  // A box standing on flat ground: rays that reach it before the ground hit it, the rest hit
  // the ground in front; a ray above it goes on to the sky.
  TerrainParams p;
  const Terrain terrain(p);
  const std::vector<Shape> shapes = { makeBox(10, 0, 0, 2, 2, 0, 1.5, 42), makeBox(20, 0, 0, 2, 2, 0, 3, 43) };
  ColumnCaster caster(terrain, shapes, 0, 0, 100);
  const double slopes[4] = { -0.5, -0.1, 0.0, 0.1 };
  const double tmax[4] = { 100, 100, 100, 100 };
  RayHit hits[4];
  caster.cast(1.73, 1, 0, slopes, tmax, 4, hits);
  EXPECT_NEAR(hits[0].t, 1.73 / 0.5, 1e-4);  // ground
  EXPECT_EQ(hits[0].surface, static_cast<uint32_t>(kGrass));
  EXPECT_NEAR(hits[1].t, 9.0, 1e-9);  // near box face, z = 0.83
  EXPECT_EQ(hits[1].surface, 42u);
  EXPECT_NEAR(hits[2].t, 19.0, 1e-9);  // over the low box onto the taller one behind it
  EXPECT_EQ(hits[2].surface, 43u);
  EXPECT_FALSE(hits[3].hit());
}
