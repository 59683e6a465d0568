// Core front-end algorithms without ROS: pre-filter, plane RANSAC ground removal, clustering
// (against brute-force single linkage) and oriented box fitting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <string>

#include "lidar_tracking/core/box_fitting.h"
#include "lidar_tracking/core/clustering.h"
#include "lidar_tracking/core/disjoint_set.h"
#include "lidar_tracking/core/drivable_area.h"
#include "lidar_tracking/core/ground_grid.h"
#include "lidar_tracking/core/ground_segmentation.h"
#include "lidar_tracking/core/memory_tuning.h"
#include "lidar_tracking/core/prefilter.h"

using namespace lidar_tracking;

namespace
{
PointXYZIRL pt(float x, float y, float z, uint32_t label = 0)
{
  PointXYZIRL p;
  p.x = x;
  p.y = y;
  p.z = z;
  p.intensity = 0;
  p.ring = 0;
  p.label = label;
  return p;
}
}  // namespace

TEST(Prefilter, RangeEgoAndNan)
{
  Cloud in;
  in.points = { pt(0.5f, 0, 0), pt(5, 0, -1), pt(200, 0, 0), pt(-1.0f, 0.5f, -0.5f), pt(NAN, 1, 1), pt(10, 10, 0) };
  PrefilterConfig cfg;
  cfg.min_range = 1.0f;
  cfg.max_range = 100.0f;
  cfg.cloud_to_ego = Eigen::Translation3f(0, 0, 1.73f) * Eigen::Isometry3f::Identity();  // lidar 1.73 m up
  Cloud out;
  prefilter(in, cfg, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out.points[0].x, 5.0f);
  EXPECT_FLOAT_EQ(out.points[1].x, 10.0f);
}

TEST(Prefilter, EgoBoxLivesInBaseLink)
{
  // The lidar 0.5 m ahead of base_link's origin, 1.73 m up, turned 90 deg left: its x axis is
  // base_link's y axis. The box is base_link's x -2.5 .. 1.6, y +-1.1, z -0.27 .. 2.13.
  PrefilterConfig cfg;
  cfg.min_range = 0.0f;
  cfg.cloud_to_ego = Eigen::Translation3f(0.5f, 0, 1.73f) * Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitZ());
  Cloud in, out;
  in.points = { pt(1.0f, 0, -1.0f),    // base (0.5, 1.0, 0.73): inside
                pt(0, 1.5f, -1.0f),    // base (-1.0, 0, 0.73): inside
                pt(0, -1.5f, -1.0f),   // base (2.0, 0, 0.73): ahead of the box's front (1.6)
                pt(3.0f, 0, 0),        // base (0.5, 3.0, 1.73): beside the box
                pt(0, 0, -2.1f) };     // base (0.5, 0, -0.37): below the box (the ground)
  prefilter(in, cfg, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FLOAT_EQ(out.points[0].y, -1.5f);
  EXPECT_FLOAT_EQ(out.points[1].x, 3.0f);
  EXPECT_FLOAT_EQ(out.points[2].z, -2.1f);
  // The same box taken in the cloud's frame (identity) keeps the first two.
  cfg.cloud_to_ego = Eigen::Isometry3f::Identity();
  prefilter(in, cfg, out);
  EXPECT_EQ(out.size(), 5u);
}

// Points beyond the ego box's horizontal reach skip its transform: the reach must come from the
// box's corners in the cloud's frame, wherever the box sits.
TEST(Prefilter, EgoBoxFarFromTheCloudOrigin)
{
  PrefilterConfig cfg;
  cfg.min_range = 0.0f;
  // The box's frame 20 m behind and 5 m left of the cloud's origin, turned 30 deg.
  cfg.cloud_to_ego = (Eigen::Translation3f(20.0f, -5.0f, 0.0f) *
                      Eigen::AngleAxisf(0.5236f, Eigen::Vector3f::UnitZ())).inverse();
  const Eigen::Isometry3f ego_to_cloud = cfg.cloud_to_ego.inverse();
  Cloud in, out;
  const Eigen::Vector3f inside = ego_to_cloud * Eigen::Vector3f(1.5f, 1.0f, 1.0f);   // near a corner
  const Eigen::Vector3f outside = ego_to_cloud * Eigen::Vector3f(1.7f, 1.0f, 1.0f);  // past the front
  in.points = { pt(inside.x(), inside.y(), inside.z()), pt(outside.x(), outside.y(), outside.z()) };
  prefilter(in, cfg, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out.points[0].x, outside.x(), 1e-5);
}

TEST(Prefilter, UniformAndVoxelThinning)
{
  Cloud in;
  for (int i = 0; i < 100; ++i)
    in.points.push_back(pt(5.0f + 0.01f * i, 3.0f, 0.0f));
  PrefilterConfig cfg;
  cfg.thinning = Thinning::Uniform;
  cfg.uniform_n = 10;
  Cloud out;
  prefilter(in, cfg, out);
  EXPECT_EQ(out.size(), 10u);
  cfg.thinning = Thinning::Voxel;
  cfg.voxel_size = 0.1f;
  prefilter(in, cfg, out);
  EXPECT_GE(out.size(), 10u);
  EXPECT_LE(out.size(), 11u);
  EXPECT_FALSE(validate(cfg).size());
  cfg.voxel_size = 0.0f;
  EXPECT_FALSE(validate(cfg).empty());
}

TEST(GroundPlaneRansac, FlatGroundWithObject)
{
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  Cloud cloud;
  for (float x = -20; x <= 20; x += 0.5f)
    for (float y = -20; y <= 20; y += 0.5f)
      cloud.points.push_back(pt(x, y, -1.73f + noise(rng), kLabelGround));
  for (float z = -1.4f; z <= 0.0f; z += 0.1f)
    for (float y = 4; y <= 6; y += 0.1f)
      cloud.points.push_back(pt(10.0f, y, z, 1001));
  GroundConfig cfg;
  cfg.method = GroundMethod::PlaneRansac;
  std::vector<uint8_t> mask;
  segmentGround(cloud, cfg, mask);
  std::size_t tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
  {
    const bool truth = cloud.points[i].label == kLabelGround;
    tp += truth && mask[i];
    fp += !truth && mask[i];
    fn += truth && !mask[i];
  }
  EXPECT_EQ(fp, 0u);
  EXPECT_LT(fn, 10u);
  EXPECT_GT(tp, 6000u);
}

TEST(GroundPlaneRansac, TiltedPlaneIsFound)
{
  Cloud cloud;
  const float slope = std::tan(8.0f * static_cast<float>(M_PI) / 180.0f);
  for (float x = -15; x <= 15; x += 0.5f)
    for (float y = -15; y <= 15; y += 0.5f)
      cloud.points.push_back(pt(x, y, -1.73f + slope * x * 0.1f));
  GroundConfig cfg;
  cfg.method = GroundMethod::PlaneRansac;
  std::vector<uint8_t> mask;
  segmentGround(cloud, cfg, mask);
  std::size_t ground = 0;
  for (auto m : mask)
    ground += m;
  EXPECT_GT(ground, cloud.size() * 95 / 100);
}

// Brute-force single linkage: the reference the grid clustering must reproduce exactly.
static std::vector<int> bruteForceLabels(const Cloud& c, float tol)
{
  std::vector<int> label(c.size(), -1);
  int next = 0;
  for (std::size_t s = 0; s < c.size(); ++s)
  {
    if (label[s] >= 0)
      continue;
    std::vector<std::size_t> stack{ s };
    label[s] = next;
    while (!stack.empty())
    {
      const std::size_t i = stack.back();
      stack.pop_back();
      for (std::size_t j = 0; j < c.size(); ++j)
        if (label[j] < 0 && (c.points[i].getVector3fMap() - c.points[j].getVector3fMap()).norm() <= tol)
        {
          label[j] = next;
          stack.push_back(j);
        }
    }
    ++next;
  }
  return label;
}

/// The grid method as exact Euclidean clustering (no range-adaptive threshold, no scan-line
/// join, every cluster kept).
static Clusters exactEuclideanClusters(const Cloud& c, float tolerance)
{
  ClusterConfig cfg;
  cfg.tolerance = tolerance;
  cfg.range_factor = 0.0f;
  cfg.scan_line_max_step = 0.0f;
  cfg.min_points = 1;
  Clusters clusters;
  cluster(c, cfg, clusters);
  return clusters;
}

/// Every point's cluster (its index in @p clusters) of @p n points, -1 for points in none.
static std::vector<int> clusterLabels(const Clusters& clusters, std::size_t n)
{
  std::vector<int> label(n, -1);
  for (std::size_t k = 0; k < clusters.size(); ++k)
    for (int i : clusters[k])
      label[i] = static_cast<int>(k);
  return label;
}

/// The clusters cover every point and equal @p ref (labels per point) up to relabelling: a
/// bijection between the two labelings.
static void expectSamePartition(const Clusters& clusters, const std::vector<int>& ref, const std::string& context)
{
  const std::vector<int> got = clusterLabels(clusters, ref.size());
  std::map<int, int> a2b, b2a;
  for (std::size_t i = 0; i < ref.size(); ++i)
  {
    ASSERT_GE(got[i], 0) << context;
    auto ia = a2b.emplace(ref[i], got[i]);
    auto ib = b2a.emplace(got[i], ref[i]);
    ASSERT_EQ(ia.first->second, got[i]) << context;
    ASSERT_EQ(ib.first->second, ref[i]) << context;
  }
}

TEST(EuclideanGridClustering, MatchesBruteForceOnRandomClouds)
{
  for (uint32_t seed = 0; seed < 10; ++seed)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-5.0f, 5.0f);
    Cloud c;
    for (int i = 0; i < 400; ++i)
      c.points.push_back(pt(u(rng), u(rng), 0.3f * u(rng)));
    // Half the seeds add two far points, so that the cloud spans more columns than a dense
    // column index takes and the hashed one is used.
    if (seed % 2)
    {
      c.points.push_back(pt(5000.0f, -5000.0f, 0.0f));
      c.points.push_back(pt(5000.3f, -5000.2f, 0.1f));
    }
    expectSamePartition(exactEuclideanClusters(c, 0.6f), bruteForceLabels(c, 0.6f), "seed " + std::to_string(seed));
  }
}

// Tall, dense structures: posts and wall pieces whose columns hold many cells, some with a gap
// in z wider than the tolerance (two sets in one column), side by side within and beyond the
// tolerance. The grid method joins a column's own cells first and skips pairs of columns that
// are each one set and already joined; the partition is still exactly Euclidean clustering's.
TEST(EuclideanGridClustering, TallStructuresMatchBruteForce)
{
  for (uint32_t seed = 0; seed < 8; ++seed)
  {
    std::mt19937 rng(100 + seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Cloud c;
    for (int s = 0; s < 15; ++s)
    {
      const float x0 = 4.0f * u(rng) - 2.0f, y0 = 4.0f * u(rng) - 2.0f;
      const float len = u(rng) < 0.5f ? 0.2f : 0.5f + 1.0f * u(rng);  // a post or a wall piece
      const float dz = 0.1f + 0.3f * u(rng), top = 0.5f + 2.5f * u(rng);
      const float gap_lo = top * u(rng), gap = u(rng) < 0.4f ? 0.5f + 0.6f * u(rng) : 0.0f;
      for (float a = 0.0f; a <= len; a += 0.1f)
        for (float z = 0.0f; z <= top; z += dz)
          if (!(z > gap_lo && z < gap_lo + gap))
            c.points.push_back(pt(x0 + a, y0 + 0.05f * u(rng), z));
    }
    for (int i = 0; i < 200; ++i)  // loose points among them
      c.points.push_back(pt(5.0f * u(rng) - 2.5f, 5.0f * u(rng) - 2.5f, 3.0f * u(rng)));
    expectSamePartition(exactEuclideanClusters(c, 0.5f), bruteForceLabels(c, 0.5f), "seed " + std::to_string(seed));
  }
}

// flatten() makes every member's parent its root in one pass: after unions that chain 499
// members one below the other, and after random unions and finds (which shorten paths), each
// parent is the root find() gives and a root of itself.
TEST(DisjointSet, FlattenPointsEveryMemberAtItsRoot)
{
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial)
  {
    DisjointSet sets(500);
    std::uniform_int_distribution<int> any(0, 499);
    if (trial == 0)
      for (int k = 499; k > 0; --k)
        sets.unite(k - 1, k);  // 499 -> 498 -> ... -> 0
    for (int k = 0; k < 400 && trial > 0; ++k)
    {
      sets.unite(any(rng), any(rng));
      if (k % 3 == 0)
        sets.find(any(rng));
    }
    DisjointSet copy = sets;
    std::vector<int> roots(500);
    for (int a = 0; a < 500; ++a)
      roots[a] = copy.find(a);
    sets.flatten();
    for (int a = 0; a < 500; ++a)
    {
      ASSERT_EQ(sets.parent[a], roots[a]) << "trial " << trial << " member " << a;
      ASSERT_EQ(sets.parent[sets.parent[a]], sets.parent[a]);
    }
  }
}

// A sweep in firing order: 16 rings, each swept in azimuth over walls and cars 6-70 m out (a
// gap between objects, and a depth step from one to the next, follow each other in the cloud).
// The grid method first joins successive points of the cloud within the tolerance; the
// clusters, range-adaptive threshold on, are the same as those of the same points shuffled,
// where successive points are rarely neighbours, and in exact mode brute force's.
TEST(EuclideanGridClustering, CloudInFiringOrderGivesTheClustersOfItsPointsShuffled)
{
  struct Object
  {
    float range, az0, az1, z1;  // a surface facing the sensor over [az0, az1] (rad), up to z1
  };
  // Two pairs whose surfaces follow each other in azimuth with a depth step of 0.55 m and 0.6 m
  // (more than the threshold there), and a car at 40 m in front of a wall at 70 m.
  const std::vector<Object> objects = { { 6.0f, 0.10f, 0.45f, 1.5f },  { 6.55f, 0.4501f, 0.60f, 1.4f },
                                        { 14.0f, 0.62f, 0.90f, 3.0f }, { 25.0f, 0.95f, 1.00f, 2.5f },
                                        { 25.6f, 1.0001f, 1.20f, 1.6f }, { 40.0f, 1.30f, 1.45f, 1.5f },
                                        { 70.0f, 1.20f, 2.00f, 4.0f }, { 9.0f, -0.80f, -0.02f, 0.9f } };
  Cloud c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.02f, 0.02f);
  for (int ring = 0; ring < 16; ++ring)
  {
    const float elevation = (-15.0f + 1.2f * ring) * static_cast<float>(M_PI) / 180.0f;
    for (float az = -1.0f; az < 2.1f; az += 0.003f)
    {
      float best = std::numeric_limits<float>::max();
      for (const Object& o : objects)  // the nearest surface on the ray, if within its height
      {
        const float z = 1.8f + o.range * std::tan(elevation);
        if (az >= o.az0 && az <= o.az1 && z >= 0.2f && z <= o.z1 && o.range < best)
          best = o.range;
      }
      if (best == std::numeric_limits<float>::max())
        continue;
      const float r = best + jitter(rng);
      PointXYZIRL p = pt(r * std::cos(az), r * std::sin(az), 1.8f + best * std::tan(elevation) + jitter(rng));
      p.ring = static_cast<uint16_t>(ring);
      c.points.push_back(p);
    }
  }
  ASSERT_GT(c.size(), 3000u);
  std::vector<int> perm(c.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  Cloud shuffled;
  for (int i : perm)
    shuffled.points.push_back(c.points[i]);
  ClusterConfig cfg;  // the default range-adaptive threshold
  cfg.min_points = 1;
  cfg.scan_line_max_step = 0.0f;  // a join along the cloud order, which shuffling would change
  Clusters ordered, mixed;
  cluster(c, cfg, ordered);
  cluster(shuffled, cfg, mixed);
  EXPECT_GE(ordered.size(), 8u);
  const std::vector<int> mixed_labels = clusterLabels(mixed, c.size());
  std::vector<int> mixed_in_order(c.size());
  for (std::size_t k = 0; k < perm.size(); ++k)
    mixed_in_order[perm[k]] = mixed_labels[k];
  expectSamePartition(ordered, mixed_in_order, "range-adaptive, firing order vs shuffled");
  expectSamePartition(exactEuclideanClusters(c, 0.5f), bruteForceLabels(c, 0.5f), "exact, firing order");
}

// The grid clustering keeps its working memory (and a dense column index it resets column by
// column) from call to call: clouds of other sizes and extents in between, on the dense and on
// the hashed path, leave the next result as it would be from scratch.
TEST(EuclideanGridClustering, ReusedWorkingMemoryGivesTheSameClusters)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const auto make = [&](int n, float extent, bool far) {
    Cloud c;
    for (int i = 0; i < n; ++i)
      c.points.push_back(pt(extent * u(rng), extent * u(rng), 0.5f * u(rng)));
    if (far)
      c.points.push_back(pt(9000.0f, 9000.0f, 0.0f));
    return c;
  };
  const Cloud a = make(3000, 20.0f, false), big = make(6000, 60.0f, false), spread = make(500, 5.0f, true),
              small = make(40, 2.0f, false);
  ClusterConfig cfg;
  cfg.min_points = 1;
  Clusters first, again, tmp;
  cluster(a, cfg, first);
  for (const Cloud* other : { &big, &spread, &small, &a })
    cluster(*other, cfg, tmp);
  cluster(a, cfg, again);
  EXPECT_EQ(first, again);
  Cloud empty;
  cluster(empty, cfg, tmp);
  EXPECT_TRUE(tmp.empty());
  cluster(a, cfg, again);
  EXPECT_EQ(first, again);
}

TEST(EuclideanGridClustering, SizeLimits)
{
  Cloud c;
  for (int i = 0; i < 20; ++i)
    c.points.push_back(pt(0.1f * i, 0, 0));
  for (int i = 0; i < 3; ++i)
    c.points.push_back(pt(50.0f + 0.1f * i, 0, 0));
  ClusterConfig cfg;
  cfg.min_points = 5;
  Clusters clusters;
  cluster(c, cfg, clusters);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].size(), 20u);
  cfg.max_points = 10;
  cluster(c, cfg, clusters);
  EXPECT_TRUE(clusters.empty());
}

TEST(BoxFitting, LShapeGivesHeadingAndSize)
{
  // Near faces (an L) of a 4.6 x 1.9 car rotated by 30 deg, centre at (10, 4).
  const float yaw = 30.0f * static_cast<float>(M_PI) / 180.0f, c = std::cos(yaw), s = std::sin(yaw);
  Cloud cloud;
  std::vector<int> idx;
  auto add = [&](float u, float v) {
    for (float z = 0.2f; z < 1.5f; z += 0.3f)
    {
      cloud.points.push_back(pt(10 + c * u - s * v, 4 + s * u + c * v, z));
      idx.push_back(static_cast<int>(cloud.size()) - 1);
    }
  };
  for (float u = -2.3f; u <= 2.3f; u += 0.1f)
    add(u, -0.95f);
  for (float v = -0.95f; v <= 0.95f; v += 0.1f)
    add(-2.3f, v);
  const FittedBox box = fitBox(cloud, idx);
  EXPECT_NEAR(std::remainder(box.yaw - yaw, static_cast<float>(M_PI)), 0.0f, 0.03f);
  EXPECT_NEAR(box.dimensions.x(), 4.6f, 0.1f);
  EXPECT_NEAR(box.dimensions.y(), 1.9f, 0.15f);
  EXPECT_NEAR(box.center.x(), 10.0f, 0.15f);
  EXPECT_NEAR(box.center.y(), 4.0f, 0.15f);
  float conf = 0;
  EXPECT_EQ(classify(box, ClassifierConfig(), conf), kClassCar);
  EXPECT_GE(box.footprint.size(), 3u);
}

// The interior filters before the hull's sort must not change the hull: blobs (most points
// dropped), car L-shapes with noise, a wall seen end-on (collinear), grids with duplicates and
// ties in x, a long curved wall with noise (most points close to the hull's edges, where the
// quickhull-style filter does the work), far from the origin as a distant cluster is.
TEST(BoxFitting, HullWithInteriorDroppedIsTheSame)
{
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  for (int trial = 0; trial < 400; ++trial)
  {
    const int kind = trial % 5;
    const std::size_t n = 3 + (trial * 37) % 2000;
    const Eigen::Vector2f origin(40.0f * uni(rng), 40.0f * uni(rng));
    std::vector<Eigen::Vector2f> pts;
    for (std::size_t i = 0; i < n; ++i)
    {
      Eigen::Vector2f p;
      if (kind == 0)  // blob
        p = Eigen::Vector2f(2.0f * uni(rng), 1.5f * uni(rng));
      else if (kind == 1)  // noisy L
        p = i % 2 ? Eigen::Vector2f(2.3f * uni(rng), -0.95f + noise(rng)) : Eigen::Vector2f(-2.3f + noise(rng), 0.95f * uni(rng));
      else if (kind == 2)  // exactly collinear
        p = Eigen::Vector2f(0.5f, 0.25f) * static_cast<float>(i % 97);
      else if (kind == 3)  // 5 cm grid: duplicates and equal x everywhere
        p = Eigen::Vector2f(0.05f * static_cast<float>(rng() % 30), 0.05f * static_cast<float>(rng() % 20));
      else  // 12 m of a wall curving on a 30 m radius, 2 cm noise
      {
        const float a = 0.2f * uni(rng), r = 30.0f + noise(rng);
        p = Eigen::Vector2f(r * std::sin(a), r * (1.0f - std::cos(a)));
      }
      pts.push_back(origin + p);
    }
    const auto fast = detail::convexHull(pts, true);
    const auto full = detail::convexHull(pts, false);
    ASSERT_EQ(fast.size(), full.size()) << "trial " << trial;
    for (std::size_t k = 0; k < full.size(); ++k)
      ASSERT_EQ(fast[k], full[k]) << "trial " << trial << " vertex " << k;
  }
}

// The hull itself, against its definition: counter-clockwise from the lowest point by x then y,
// strictly convex, made of input points, every input point on or inside every edge. Points on
// both sides of zero (signed zeros too), duplicates and collinear runs.
TEST(BoxFitting, HullIsTheConvexHull)
{
  std::mt19937 rng(23);
  std::uniform_int_distribution<int> grid(-6, 6);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  for (int trial = 0; trial < 300; ++trial)
  {
    std::vector<Eigen::Vector2f> pts;
    const std::size_t n = 3 + (trial * 29) % 400;
    for (std::size_t i = 0; i < n; ++i)
    {
      if (trial % 3 == 0)  // on a coarse grid: duplicates, ties, collinear edges
        pts.emplace_back(0.5f * static_cast<float>(grid(rng)), 0.5f * static_cast<float>(grid(rng)));
      else
        pts.emplace_back(3.0f * uni(rng), 0.2f * uni(rng));
      if (i % 17 == 0)
        pts.back().x() = (i % 34 == 0) ? -0.0f : 0.0f;
    }
    for (bool drop_interior : { true, false })
    {
      const auto hull = detail::convexHull(pts, drop_interior);
      ASSERT_GE(hull.size(), 3u) << "trial " << trial;
      const auto lowest = *std::min_element(pts.begin(), pts.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
        return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
      });
      EXPECT_EQ(hull.front(), lowest) << "trial " << trial;
      for (std::size_t k = 0; k < hull.size(); ++k)
      {
        const Eigen::Vector2f a = hull[k], b = hull[(k + 1) % hull.size()], c = hull[(k + 2) % hull.size()];
        ASSERT_NE(std::find(pts.begin(), pts.end(), a), pts.end()) << "trial " << trial;
        const Eigen::Vector2f e = b - a;
        EXPECT_GT(e.x() * (c.y() - a.y()) - e.y() * (c.x() - a.x()), 0.0f) << "trial " << trial << " vertex " << k;
        for (const auto& q : pts)
          ASSERT_GE(e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x()), -1e-5f) << "trial " << trial << " edge " << k;
      }
    }
  }
}

// The extremes of the hull filter: each maximum, and the first point reaching it, as a scan of
// the points in order finds them (ties on a grid; sizes around the eight-lane blocks).
TEST(BoxFitting, ExtremeScoresFindTheFirstPointReachingEach)
{
  std::mt19937 rng(31);
  std::uniform_int_distribution<int> grid(-3, 3);
  for (std::size_t n : { 1u, 7u, 8u, 9u, 16u, 31u, 100u, 257u })
    for (int trial = 0; trial < 20; ++trial)
    {
      std::vector<float> x(n + 8, 0.0f), y(n + 8, 0.0f);
      for (std::size_t i = 0; i < n; ++i)
        x[i] = static_cast<float>(grid(rng)), y[i] = static_cast<float>(grid(rng));
      float best[8];
      int32_t first[8];
      detail::extremeScores(x.data(), y.data(), n, best, first);
      for (int d = 0; d < 8; ++d)
      {
        const auto score = [&](std::size_t i) {
          const float s[4] = { x[i], x[i] + y[i], y[i], y[i] - x[i] };
          return d < 4 ? s[d] : -s[d - 4];
        };
        std::size_t at = 0;
        for (std::size_t i = 1; i < n; ++i)
          if (score(i) > score(at))
            at = i;
        EXPECT_EQ(best[d], score(at)) << "n " << n << " direction " << d;
        EXPECT_EQ(first[d], static_cast<int32_t>(at)) << "n " << n << " direction " << d;
      }
    }
}

// The heading search's scores, sixteen headings at a time in whichever clone the CPU picks
// (AVX-512 here), are bit for bit those of a plain loop doing the same operations one heading
// at a time: no fused multiply-add changes a rounding, so no CPU picks another heading.
TEST(BoxFitting, ClosenessScoresAreThoseOfThePlainLoop)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  constexpr std::size_t kHeadings = 96;
  std::vector<float> cos(kHeadings), sin(kHeadings);
  for (std::size_t h = 0; h < kHeadings; ++h)
    cos[h] = std::cos(0.0165f * h), sin[h] = std::sin(0.0165f * h);
  for (std::size_t n : { 1u, 5u, 40u, 256u })
  {
    std::vector<float> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i)
      x[i] = 20.0f + u(rng), y[i] = 0.5f * u(rng);
    const std::size_t n_extent = std::min<std::size_t>(n, 12);  // the first points as the "hull"
    std::vector<float> got(kHeadings);
    detail::closenessScores(x.data(), y.data(), n_extent, x.data(), y.data(), n, cos.data(), sin.data(), kHeadings,
                            got.data());
    for (std::size_t h = 0; h < kHeadings; ++h)
    {
      const float c = cos[h], s = sin[h];
      float min1 = std::numeric_limits<float>::max(), max1 = -min1, min2 = min1, max2 = -min1;
      for (std::size_t k = 0; k < n_extent; ++k)
      {
        const float a = c * x[k] + s * y[k], b = c * y[k] - s * x[k];
        min1 = a < min1 ? a : min1, max1 = a > max1 ? a : max1;
        min2 = b < min2 ? b : min2, max2 = b > max2 ? b : max2;
      }
      float acc = 0.0f;
      for (std::size_t i = 0; i < n; ++i)
      {
        const float a = c * x[i] + s * y[i], b = c * y[i] - s * x[i];
        const float d1 = max1 - a, d2 = a - min1, d3 = max2 - b, d4 = b - min2;
        const float m12 = d1 < d2 ? d1 : d2, m34 = d3 < d4 ? d3 : d4;
        float d = m12 < m34 ? m12 : m34;
        d = d > 0.05f ? d : 0.05f;
        acc += 1.0f / d;
      }
      EXPECT_EQ(got[h], acc) << "n " << n << " heading " << h;
    }
  }
}

// The extents along a box's axes, sixteen points at a time in the CPU's clone, equal a plain
// loop's bit for bit, with and without a tail of fewer than sixteen points.
TEST(BoxFitting, AxisExtentsAreThoseOfThePlainLoop)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (std::size_t n : { 1u, 15u, 16u, 17u, 100u, 333u })
  {
    std::vector<float> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i)
      x[i] = 30.0f + u(rng), y[i] = -12.0f + u(rng), z[i] = -1.5f + 0.4f * (u(rng) + 3.0f);
    const float c = std::cos(0.37f), s = std::sin(0.37f), base_top = -1.2f, high = -0.4f;
    const detail::AxisExtents e = detail::axisExtents(x.data(), y.data(), z.data(), n, c, s, base_top, high);
    float lo[2] = { std::numeric_limits<float>::max(), std::numeric_limits<float>::max() };
    float hi[2] = { -lo[0], -lo[0] }, base_lo[2] = { lo[0], lo[0] }, base_hi[2] = { -lo[0], -lo[0] };
    std::size_t n_high = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      n_high += z[k] > high;
      const float v[2] = { c * x[k] + s * y[k], -s * x[k] + c * y[k] };
      for (int a = 0; a < 2; ++a)
      {
        lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
        if (z[k] < base_top)
          base_lo[a] = std::min(base_lo[a], v[a]), base_hi[a] = std::max(base_hi[a], v[a]);
      }
    }
    for (int a = 0; a < 2; ++a)
    {
      EXPECT_EQ(e.lo[a], lo[a]) << "n " << n;
      EXPECT_EQ(e.hi[a], hi[a]) << "n " << n;
      EXPECT_EQ(e.base_lo[a], base_lo[a]) << "n " << n;
      EXPECT_EQ(e.base_hi[a], base_hi[a]) << "n " << n;
    }
    EXPECT_EQ(e.high, n_high) << "n " << n;
    if (n > 1)
    {
      EXPECT_GT(n_high, 0u);  // both kinds of point occur
      EXPECT_LT(n_high, n);
    }
  }
}

// Two fragments' union fitted from their two hulls (as fragment joining does) gives the box of
// fitting every point.
TEST(BoxFitting, JoinedFitFromTwoHullsIsTheSame)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  for (int trial = 0; trial < 100; ++trial)
  {
    Cloud cloud;
    std::vector<int> a, b;
    const Eigen::Vector2f origin(30.0f * uni(rng), 30.0f * uni(rng));
    const int na = 3 + trial * 7 % 300, nb = 1 + trial * 13 % 200;
    for (int i = 0; i < na + nb; ++i)
    {
      // Fragment a: the side of a car; b: its roof, a metre along and partly overlapping.
      const bool in_a = i < na;
      const float u = in_a ? 2.0f * uni(rng) : 1.0f + 1.5f * uni(rng);
      const float v = in_a ? 0.05f * uni(rng) : 0.9f * uni(rng);
      cloud.points.push_back(pt(origin.x() + u, origin.y() + v, in_a ? 0.5f + 0.4f * uni(rng) : 1.4f));
      (in_a ? a : b).push_back(i);
    }
    const FittedBox fa = fitBox(cloud, a), fb = fitBox(cloud, b);
    std::vector<int> all(a);
    all.insert(all.end(), b.begin(), b.end());
    const FittedBox ref = fitBox(cloud, all);
    const FittedBox got = detail::fitBoxWithHulls(cloud, all, fa.footprint, fb.footprint, 1.0f);
    ASSERT_EQ(got.footprint.size(), ref.footprint.size()) << "trial " << trial;
    for (std::size_t k = 0; k < ref.footprint.size(); ++k)
      ASSERT_EQ(got.footprint[k], ref.footprint[k]) << "trial " << trial;
    EXPECT_EQ(got.yaw, ref.yaw) << "trial " << trial;
    EXPECT_EQ(got.center, ref.center) << "trial " << trial;
    EXPECT_EQ(got.dimensions, ref.dimensions) << "trial " << trial;
    EXPECT_EQ(got.base_fraction, ref.base_fraction) << "trial " << trial;
    EXPECT_EQ(got.num_points, ref.num_points);
  }
}

TEST(DrivableArea, GridLookupMarginAndTransform)
{
  // 10 x 10 cells of 1 m, origin at (-5, -5); only column x = 5 (world x in [0, 1)) drivable.
  std::vector<int8_t> cells(100, 100);
  for (int y = 0; y < 10; ++y)
    cells[y * 10 + 5] = 0;
  DrivableArea area;
  std::string error;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  origin.translation() = Eigen::Vector3d(-5, -5, 0);
  ASSERT_TRUE(area.set(10, 10, 1.0f, origin, cells, 0.0f, 50, error)) << error;
  EXPECT_TRUE(area.drivable(0.5, 2.0));
  EXPECT_FALSE(area.drivable(1.5, 2.0));
  EXPECT_FALSE(area.drivable(100, 0));
  EXPECT_TRUE(area.covers(1.5, 2.0));  // on the map, not drivable
  EXPECT_TRUE(area.covers(-4.9, 4.9));
  EXPECT_FALSE(area.covers(100, 0));   // off the map: no judgement
  EXPECT_FALSE(area.covers(0, 5.1));
  ASSERT_TRUE(area.set(10, 10, 1.0f, origin, cells, 1.0f, 50, error));
  EXPECT_TRUE(area.drivable(1.5, 2.0));
  EXPECT_FALSE(area.drivable(2.5, 2.0));
  // A sensor 3 m to the right of the map origin: its point (-2.5, 0) lands on x = 0.5.
  Eigen::Isometry3d sensor = Eigen::Isometry3d::Identity();
  sensor.translation() = Eigen::Vector3d(3, 0, 0);
  Cloud in, out;
  in.points = { pt(-2.5f, 0, 0), pt(0, 0, 0) };
  ASSERT_TRUE(area.set(10, 10, 1.0f, origin, cells, 0.0f, 50, error));
  area.filter(in, sensor, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out.points[0].x, -2.5f);
  EXPECT_FALSE(area.set(10, 10, 1.0f, origin, std::vector<int8_t>(5), 0.0f, 50, error));
}

TEST(DrivableArea, FootprintFraction)
{
  // 20 x 20 cells of 0.5 m, origin at (-5, -5): world x < 0 drivable (a road), x >= 0 not.
  std::vector<int8_t> cells(400, 100);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 10; ++x)
      cells[y * 20 + x] = 0;
  DrivableArea area;
  std::string error;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  origin.translation() = Eigen::Vector3d(-5, -5, 0);
  ASSERT_TRUE(area.set(20, 20, 0.5f, origin, cells, 0.0f, 50, error)) << error;
  // A 4 x 2 m box along the road edge (x = 0), heading +y: half of it on the road.
  EXPECT_NEAR(area.drivableFraction(0.0, 0.0, M_PI / 2, 4.0, 2.0), 0.5, 1e-9);
  // The same box 0.5 m farther off the road: a quarter; wholly off it: none.
  EXPECT_NEAR(area.drivableFraction(0.5, 0.0, M_PI / 2, 4.0, 2.0), 0.25, 1e-9);
  EXPECT_DOUBLE_EQ(area.drivableFraction(1.5, 0.0, M_PI / 2, 4.0, 2.0), 0.0);
  // Heading +x, centred 1 m onto the road: it reaches 1 m off it, a quarter of its 4 m length.
  EXPECT_NEAR(area.drivableFraction(-1.0, 0.0, 0.0, 4.0, 2.0), 0.75, 1e-9);
  // Samples off the map do not count: a box half beyond the map's left edge is all road.
  EXPECT_DOUBLE_EQ(area.drivableFraction(-5.0, 0.0, 0.0, 2.0, 2.0), 1.0);
  // Wholly off the map: no judgement. A degenerate box is its centre.
  EXPECT_LT(area.drivableFraction(100.0, 0.0, 0.0, 4.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(area.drivableFraction(-1.0, 0.0, 0.0, 0.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(area.drivableFraction(1.0, 0.0, 0.0, 0.0, 0.0), 0.0);
}

// ---- zone_pca ground segmentation on synthetic terrains with exact labels ----------------
namespace
{
/// A spinning-lidar-like ring pattern over a terrain z = h(x, y) (sensor frame, z up).
template <typename Height>
void addTerrain(Cloud& c, Height h, float max_range = 40.0f)
{
  for (float r = 3.0f; r < max_range; r *= 1.03f)
    for (float a = 0.0f; a < 6.2831f; a += 0.01f)
    {
      const float x = r * std::cos(a), y = r * std::sin(a);
      c.points.push_back(pt(x, y, h(x, y), kLabelGround));
    }
}

/// An upright box object standing on the terrain: its side points above `z0 + 0.05`.
void addObject(Cloud& c, float cx, float cy, float z0, float height, uint32_t label)
{
  for (float z = z0 + 0.05f; z < z0 + height; z += 0.1f)
    for (float t = -1.0f; t <= 1.0f; t += 0.1f)
    {
      c.points.push_back(pt(cx - 1.0f, cy + t, z, label));
      c.points.push_back(pt(cx + t, cy - 1.0f, z, label));
    }
}

struct Score
{
  std::size_t tp = 0, fp = 0, fn = 0, object_points_high = 0, object_high_kept = 0;
  double f1() const { return 2.0 * tp / std::max<double>(1.0, 2.0 * tp + fp + fn); }
};

Score score(const Cloud& c, const std::vector<uint8_t>& mask, const std::function<float(float, float)>& h)
{
  Score s;
  for (std::size_t i = 0; i < c.size(); ++i)
  {
    const bool truth = c.points[i].label == kLabelGround;
    s.tp += truth && mask[i];
    s.fp += !truth && mask[i];
    s.fn += truth && !mask[i];
    if (!truth && c.points[i].z > h(c.points[i].x, c.points[i].y) + 0.3f)
    {
      ++s.object_points_high;
      s.object_high_kept += !mask[i];
    }
  }
  return s;
}

Score runZones(const std::function<float(float, float)>& h, GroundMethod method = GroundMethod::ZonePca,
               const std::vector<int>& sectors = {})
{
  Cloud c;
  addTerrain(c, h);
  const float obj[4][2] = { { 8, 3 }, { -12, -6 }, { 20, 10 }, { 30, -5 } };
  for (const auto& o : obj)
    addObject(c, o[0], o[1], h(o[0], o[1]), 1.5f, 1001);
  addObject(c, 6, -4, h(6, -4), 0.5f, 1002);  // a low object (a child, a bollard)
  GroundConfig cfg;
  cfg.method = method;
  if (!sectors.empty())
    cfg.zone_sectors = sectors;
  std::vector<uint8_t> mask;
  segmentGround(c, cfg, mask);
  return score(c, mask, h);
}
}  // namespace

TEST(GroundZonePca, FlatGround)
{
  const Score s = runZones([](float, float) { return -1.73f; });
  EXPECT_GT(s.f1(), 0.99);
  EXPECT_EQ(s.object_high_kept, s.object_points_high);
}

TEST(GroundZonePca, ThousandsOfSectorsWork)
{
  // 36,000 bins, far finer than the default 864.
  const Score s = runZones([](float, float) { return -1.73f; }, GroundMethod::ZonePca, { 1000, 2000, 3000, 2000 });
  EXPECT_GT(s.f1(), 0.99);
  EXPECT_EQ(s.object_high_kept, s.object_points_high);
}

TEST(GroundZonePca, MeanOfLowestIsExact)
{
  // Against a full sort, on orders that mislead a sample: random, ascending, descending, ties,
  // and one low outlier cluster at the end.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2.0f, 1.0f);
  std::vector<float> buf;
  for (int n : { 1, 5, 19, 20, 21, 160, 161, 257, 1000, 5000 })
    for (int order = 0; order < 5; ++order)
      for (int k : { 1, 20, 64 })
      {
        std::vector<float> z(n);
        for (auto& v : z)
          v = order == 3 ? std::round(u(rng) * 4.0f) / 4.0f : u(rng);
        if (order == 1)
          std::sort(z.begin(), z.end());
        if (order == 2)
          std::sort(z.rbegin(), z.rend());
        if (order == 4)
          for (int j = std::max(0, n - 30); j < n; ++j)
            z[j] = -5.0f - 0.01f * j;
        std::vector<float> sorted = z;
        std::sort(sorted.begin(), sorted.end());
        const int m = std::min(k, n);
        double expect = 0;
        for (int j = 0; j < m; ++j)
          expect += sorted[j];
        expect /= m;
        EXPECT_NEAR(detail::meanOfLowest(z.data(), n, k, buf), expect, 1e-5) << "n " << n << " order " << order << " k " << k;
      }
}

TEST(GroundZonePca, SampledFitsAgreeWithFullFits)
{
  // Dense bins (this terrain puts hundreds of points in most of them): planes fitted to a
  // sample of 64 or of the default 256 label nearly every point as planes through all do.
  const auto h = [](float x, float y) { return -1.73f + 0.05f * x - 0.02f * std::fabs(y); };
  Cloud c;
  addTerrain(c, h);
  addObject(c, 8, 3, h(8, 3), 1.5f, 1001);
  addObject(c, 6, -4, h(6, -4), 0.5f, 1002);
  GroundConfig full;
  full.max_fit_points = 0;
  std::vector<uint8_t> ref;
  segmentGround(c, full, ref);
  for (int cap : { 64, 256 })
  {
    GroundConfig cfg;
    cfg.max_fit_points = cap;
    std::vector<uint8_t> mask;
    segmentGround(c, cfg, mask);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < mask.size(); ++i)
      differ += mask[i] != ref[i];
    EXPECT_LT(differ, mask.size() / 200) << "cap " << cap;
    const Score s = score(c, mask, h);
    EXPECT_GT(s.f1(), 0.98) << "cap " << cap;
    EXPECT_EQ(s.object_high_kept, s.object_points_high) << "cap " << cap;
  }
  GroundConfig bad;
  bad.max_fit_points = 10;  // fewer than seed_points
  EXPECT_FALSE(validate(bad).empty());
}

TEST(GroundZonePca, TiltedGround)
{
  const Score s = runZones([](float x, float) { return -1.73f + 0.08f * x; });
  EXPECT_GT(s.f1(), 0.98);
  EXPECT_GE(s.object_high_kept, s.object_points_high * 99 / 100);
}

TEST(GroundZonePca, SteppedCurbIsGround)
{
  // Road crowned at 2 %, 15 cm curbs at |y| = 5 m, sidewalks behind.
  const auto h = [](float, float y) {
    const float road = -1.73f - 0.02f * std::min(std::fabs(y), 5.0f);
    return std::fabs(y) < 5.0f ? road : road + 0.15f;
  };
  const Score s = runZones(h);
  EXPECT_GT(s.f1(), 0.97);
  EXPECT_GE(s.object_high_kept, s.object_points_high * 99 / 100);
}

TEST(GroundZonePca, RampWhereOnePlaneFails)
{
  // Flat for x < 10, then a 12 % ramp up: one plane cannot hold both.
  const auto h = [](float x, float) { return -1.73f + (x > 10.0f ? 0.12f * (x - 10.0f) : 0.0f); };
  const Score zones = runZones(h);
  const Score plane = runZones(h, GroundMethod::PlaneRansac);
  EXPECT_GT(zones.f1(), 0.97);
  EXPECT_GE(zones.object_high_kept, zones.object_points_high * 99 / 100);
  EXPECT_LT(plane.f1(), zones.f1() - 0.05) << "plane_ransac should visibly fail on the ramp";
}

TEST(GroundZonePca, SteepHillBeyondAZoneEdge)
{
  // Flat, then a 14 % climb from x = 16 m: the ground's height rises 0.5 m between the centres
  // of the last bin before the 22 m zone edge and the first after it, more than max_step. A bin
  // is continuous when its plane, extended back to where the nearer ground was found, meets it:
  // the climb's far side is ground, and the objects standing on it stay objects.
  const auto h = [](float x, float) { return -1.73f + (x > 16.0f ? 0.14f * (x - 16.0f) : 0.0f); };
  Cloud c;
  addTerrain(c, h);
  addObject(c, 30, -5, h(30, -5), 1.5f, 1001);
  addObject(c, 25, 4, h(25, 4), 1.5f, 1001);
  std::vector<uint8_t> mask;
  segmentGround(c, GroundConfig(), mask);
  std::size_t far_ground = 0, far_found = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.points[i].label == kLabelGround && c.points[i].x > 22.0f && std::fabs(c.points[i].y) < 10.0f)
      ++far_ground, far_found += mask[i];
  ASSERT_GT(far_ground, 1000u);
  EXPECT_GT(static_cast<double>(far_found) / far_ground, 0.95);
  const Score s = score(c, mask, h);
  EXPECT_GT(s.f1(), 0.97);
  EXPECT_GE(s.object_high_kept, s.object_points_high * 99 / 100);
}

namespace
{
/// A car 1.4 m tall standing at (car_x, 0) on terrain @p h, which hides the ground beyond
/// hidden_from around its bearing (no ground returns at x > hidden_from, |y| < 6 m): the share
/// of its points more than 0.3 m above the ground that @p cfg leaves non-ground.
template <typename Height>
double carKeptBeyondHiddenGround(Height h, float hidden_from, float car_x, const GroundConfig& cfg)
{
  Cloud c;
  addTerrain(c, h, 45.0f);
  c.points.erase(std::remove_if(c.points.begin(), c.points.end(),
                                [&](const PointXYZIRL& p) { return p.x > hidden_from && std::fabs(p.y) < 6.0f; }),
                 c.points.end());
  addObject(c, car_x, 0, h(car_x, 0), 1.4f, 1001);
  std::vector<uint8_t> mask;
  segmentGround(c, cfg, mask);
  std::size_t car_high = 0, kept = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.points[i].label == 1001 && c.points[i].z > h(c.points[i].x, c.points[i].y) + 0.3f)
      ++car_high, kept += !mask[i];
  EXPECT_GT(car_high, 100u);
  return static_cast<double>(kept) / std::max<std::size_t>(car_high, 1);
}
}  // namespace

TEST(GroundZonePca, ACarDownASlopeIsNotGround)
{
  // The road falls away at 20 % from x = 10 m; beyond 26 m, around the car's bearing, the car
  // hides the ground (no ground returns there). The car, 1.4 m tall, stands 35 m out, wholly
  // below the height of the last ground found (at 22-26.6 m), its bottom farther below it than
  // a step and the grade allow. Its bins have no plane of their own: with follow_descent their
  // ground continues down the grade, and the car's points above it are kept; without, every
  // point under the nearer ground's height is ground, the car too.
  const auto h = [](float x, float) { return -1.73f - (x > 10.0f ? 0.2f * (x - 10.0f) : 0.0f); };
  const auto carKept = [&](bool follow) {
    GroundConfig cfg;
    cfg.follow_descent = follow;
    return carKeptBeyondHiddenGround(h, 26.0f, 35.0f, cfg);
  };
  EXPECT_TRUE(GroundConfig().follow_descent);
  EXPECT_GT(carKept(true), 0.95);
  EXPECT_LT(carKept(false), 0.05);
  // On flat ground the rule changes nothing (the ground does not fall away): FlatGround above.
}

TEST(GroundZonePca, ACarDownAGentleSlopeIsNotGround)
{
  // The road falls away at 7 % from x = 26 m, and beyond 29 m, around the car's bearing, the car
  // hides it. The last ground found (26.6-31.2 m) lies only 0.2 m under the sensor's own ground;
  // the car, 1.4 m tall, stands 36 m out, its bottom 0.7 m under the sensor's ground. With
  // descent_min_drop 0.3 that nearer ground does not count as falling away, and the car's lower
  // half, under its height, is ground; with the default (0: any fall of 5 % or more) its ground
  // continues down the grade and the car stays whole.
  const auto h = [](float x, float) { return -1.73f - (x > 26.0f ? 0.07f * (x - 26.0f) : 0.0f); };
  const auto carKept = [&](float min_drop) {
    GroundConfig cfg;
    cfg.descent_min_drop = min_drop;
    return carKeptBeyondHiddenGround(h, 29.0f, 36.0f, cfg);
  };
  EXPECT_EQ(GroundConfig().descent_min_drop, 0.0f);
  EXPECT_GT(carKept(GroundConfig().descent_min_drop), 0.95);
  EXPECT_LT(carKept(0.3f), 0.8);
}

TEST(EuclideanGridClustering, RangeAdaptiveThresholdJoinsSparseFarPoints)
{
  // Two pairs 0.7 m apart: one 5 m from the sensor, one 100 m away. With range_factor 0.01 the
  // threshold is 0.5 m near and 1.0 m far, so only the far pair joins.
  Cloud c;
  c.points.push_back(pt(5.0f, 0, 0));
  c.points.push_back(pt(5.0f, 0.7f, 0));
  c.points.push_back(pt(100.0f, 0, 0));
  c.points.push_back(pt(100.0f, 0.7f, 0));
  ClusterConfig cfg;
  cfg.min_points = 1;
  cfg.range_factor = 0.0f;
  Clusters clusters;
  cluster(c, cfg, clusters);
  EXPECT_EQ(clusters.size(), 4u);
  cfg.range_factor = 0.01f;
  cluster(c, cfg, clusters);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[2], (std::vector<int>{ 2, 3 }));
  // A far pair beyond the grown threshold stays apart: 1.2 m at 100 m.
  c.points[3].y = 1.2f;
  cluster(c, cfg, clusters);
  EXPECT_EQ(clusters.size(), 4u);
  cfg.range_factor = -1.0f;
  EXPECT_FALSE(validate(cfg).empty());
}

namespace
{
/// A surface seen at a grazing angle, in the order a spinning lidar lists it (column by column,
/// ring by ring inside a column): the line y = @p y from x = @p x0 to @p x1, 8 rings 0.12 m apart,
/// columns every 0.1728 deg of azimuth from the sensor at the origin.
void addGrazingSide(Cloud& c, float y, float x0, float x1, uint16_t ring0 = 0)
{
  const double step = 0.1728 * M_PI / 180.0;
  for (double az = std::atan2(std::abs(y), x1); az <= std::atan2(std::abs(y), x0); az += step)
    for (int k = 0; k < 8; ++k)
    {
      PointXYZIRL p = pt(static_cast<float>(std::abs(y) / std::tan(az)), y, -1.5f + 0.12f * k);
      p.ring = static_cast<uint16_t>(ring0 + k);
      c.points.push_back(p);
    }
}
}  // namespace

// A parked car's side 1.84 m beside the line of sight, 20-24.5 m away: one ring's points are
// 0.65-1.0 m apart, more than the tolerance, so every column is a cluster of its own. The
// scan-line join puts it together; a second car 2 m behind it on the same line stays apart (the
// step across the gap is not the side's step); without rings, or with the join off, the columns
// stay apart; the point cap stops the join.
TEST(EuclideanGridClustering, ScanLineJoinJoinsAGrazingSurfaceButNotTheCarBehind)
{
  Cloud c;
  addGrazingSide(c, -1.84f, 20.0f, 24.5f);
  const std::size_t side_a = c.size();
  addGrazingSide(c, -1.84f, 26.5f, 31.0f);
  ClusterConfig cfg;
  cfg.min_points = 1;
  cfg.range_factor = 0.0f;
  Clusters clusters;
  cluster(c, cfg, clusters);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].size(), side_a);
  EXPECT_EQ(clusters[1].size(), c.size() - side_a);
  // The points in firing order (ring after ring in each column, as above) or ring by ring (as
  // KITTI's), with points of no ring between them: the same two clusters. One ring of the first
  // side alone (its 6 columns, each joined to the next only by that ring) is one cluster too.
  for (const bool one_ring : { false, true })
  {
    Cloud by_ring;
    for (uint16_t ring = 0; ring < 8; ++ring)
      for (std::size_t i = 0; i < c.size(); ++i)
        if (c.points[i].ring == ring && (!one_ring || (ring == 3 && i < side_a)))
        {
          by_ring.points.push_back(c.points[i]);
          if (by_ring.size() % 5 == 0)  // a point far from everything, of no ring
          {
            PointXYZIRL far = pt(-20.0f, 10.0f + 2.0f * static_cast<float>(by_ring.size()), 0.0f);
            far.ring = kRingUnknown;
            by_ring.points.push_back(far);
          }
        }
    Clusters ring_clusters;
    cluster(by_ring, cfg, ring_clusters);
    std::vector<std::size_t> sizes;
    for (const auto& k : ring_clusters)
      if (k.size() > 1)
        sizes.push_back(k.size());
    std::sort(sizes.begin(), sizes.end());
    if (one_ring)
    {
      EXPECT_EQ(sizes, std::vector<std::size_t>{ side_a / 8 });
    }
    else
    {
      EXPECT_EQ(sizes, (std::vector<std::size_t>{ std::min(side_a, c.size() - side_a), std::max(side_a, c.size() - side_a) }));
    }
  }

  ClusterConfig off = cfg;
  off.scan_line_max_step = 0.0f;
  cluster(c, off, clusters);
  const std::size_t columns = clusters.size();
  EXPECT_GT(columns, 8u);  // one cluster per column
  Cloud no_rings = c;
  for (auto& p : no_rings.points)
    p.ring = kRingUnknown;
  cluster(no_rings, cfg, clusters);
  EXPECT_EQ(clusters.size(), columns);

  // Steps longer than scan_line_max_step are not joined: 0.8 m takes only the nearest columns
  // (with no allowance growing with range, which would reach 2-3 m here).
  ClusterConfig short_steps = cfg;
  short_steps.scan_line_max_step = 0.8f;
  short_steps.scan_line_range_factor = 0.0f;
  cluster(c, short_steps, clusters);
  EXPECT_GT(clusters.size(), 2u);
  EXPECT_LT(clusters.size(), columns);

  ClusterConfig capped = cfg;
  capped.scan_line_max_points = static_cast<int>(side_a) - 1;
  cluster(c, capped, clusters);
  EXPECT_GT(clusters.size(), 2u);
  for (const auto& k : clusters)
    EXPECT_LE(k.size(), side_a - 1);

  // Farther out the columns lie farther apart than scan_line_max_step: a side 2 m beside the
  // line of sight 40-57 m out has steps of 2.4-4.9 m. The step allowed grows with range
  // (scan_line_range_factor) and takes the far columns too; at a fixed 3 m they stay apart.
  {
    Cloud far;
    addGrazingSide(far, -2.0f, 40.0f, 57.0f);
    Clusters far_clusters;
    cluster(far, cfg, far_clusters);
    EXPECT_EQ(far_clusters.size(), 1u);
    ClusterConfig fixed_step = cfg;
    fixed_step.scan_line_range_factor = 0.0f;
    cluster(far, fixed_step, far_clusters);
    EXPECT_GT(far_clusters.size(), 1u);
    fixed_step.scan_line_range_factor = -0.1f;
    EXPECT_FALSE(validate(fixed_step).empty());
    fixed_step.scan_line_range_factor = 1.5f;
    EXPECT_FALSE(validate(fixed_step).empty());
  }

  // Steps that differ by more than scan_line_step_tolerance: nothing joins.
  ClusterConfig strict = cfg;
  strict.scan_line_step_tolerance = 0.0f;
  cluster(c, strict, clusters);
  EXPECT_EQ(clusters.size(), columns);
  strict.scan_line_step_tolerance = 1.5f;
  EXPECT_FALSE(validate(strict).empty());
  strict.scan_line_step_tolerance = 0.2f;
  strict.scan_line_max_points = 0;
  EXPECT_FALSE(validate(strict).empty());
}

namespace
{
/**
 * Random far-field clouds (@p points points within 3 m of (60, 0)) clustered with @p tolerance
 * and @p range_factor, against a brute force with the same pair threshold max(tol, f * min(range of
 * the two cells' nearest corners)) bounded by the point ranges.
 */
void expectRangeAdaptiveWithinBruteForce(int points, float tolerance, float range_factor)
{
  for (uint32_t seed = 0; seed < 5; ++seed)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    Cloud c;
    for (int i = 0; i < points; ++i)
      c.points.push_back(pt(60.0f + u(rng), u(rng), 0.2f * u(rng)));
    ClusterConfig cfg;
    cfg.tolerance = tolerance;
    cfg.range_factor = range_factor;
    cfg.min_points = 1;
    // The points all carry ring 0 in random order: the scan-line join, which the brute force
    // does not model, would take random evenly spaced triples.
    cfg.scan_line_max_step = 0.0f;
    Clusters clusters;
    cluster(c, cfg, clusters);
    // Every cluster is connected at the largest threshold in the cloud and no two clusters have
    // points closer than the smallest one.
    const float t_max = range_factor * 63.1f, t_min = range_factor * 56.0f;
    const std::vector<int> got = clusterLabels(clusters, c.size());
    const std::vector<int> coarse = bruteForceLabels(c, t_max), fine = bruteForceLabels(c, t_min);
    for (std::size_t i = 0; i < c.size(); ++i)
      for (std::size_t j = i + 1; j < c.size(); ++j)
      {
        if (fine[i] == fine[j])
        {
          EXPECT_EQ(got[i], got[j]) << "seed " << seed;  // joined at the smallest threshold
        }
        if (coarse[i] != coarse[j])
        {
          EXPECT_NE(got[i], got[j]) << "seed " << seed;  // apart even at the largest
        }
      }
  }
}
}  // namespace

TEST(EuclideanGridClustering, RangeAdaptiveMatchesBruteForce)
{
  expectRangeAdaptiveWithinBruteForce(300, 0.3f, 0.01f);  // ~0.6 m at 60 m: a reach of 4 cells
}

// A threshold of about 3 m on cells of 5.8 cm: a column reaches some 52 cells to either side,
// more than one 64-bit read of the dense column index's occupancy bits covers (57), so each row
// of its neighbourhood is scanned cell by cell instead; 25 points, a metre or more apart.
TEST(EuclideanGridClustering, ReachWiderThanAnOccupancyWordMatchesBruteForce)
{
  expectRangeAdaptiveWithinBruteForce(25, 0.1f, 0.05f);
}

namespace
{
/// A dense vertical slab of points: x0..x1 along x, y0..y1 along y, z0..z1, @p step apart.
void addSlab(Cloud& c, float x0, float x1, float y0, float y1, float z0, float z1, float step = 0.05f)
{
  for (float x = x0; x <= x1 + 1e-4f; x += step)
    for (float y = y0; y <= y1 + 1e-4f; y += step)
      for (float z = z0; z <= z1 + 1e-4f; z += step)
        c.points.push_back(pt(x, y, z));
}

/// The boxes detectObjects makes of @p c's clusters at the default clustering (range_factor
/// 0.02, also split_merged_vehicles' clustering) with @p cfg, expecting @p expect_clusters clusters.
std::vector<ClassifiedBox> boxesOfDefaultClusters(const Cloud& c, ClassifierConfig cfg, std::size_t expect_clusters)
{
  const ClusterConfig cc;
  Clusters clusters;
  cluster(c, cc, clusters);
  EXPECT_EQ(clusters.size(), expect_clusters);
  cfg.split_clustering = cc;
  std::vector<ClassifiedBox> boxes;
  detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, 0.06f, nullptr);
  return boxes;
}

/// Euclidean clusters of @p c at the fixed 0.5 m tolerance.
Clusters fixedThresholdClusters(const Cloud& c)
{
  ClusterConfig cc;
  cc.range_factor = 0.0f;
  Clusters clusters;
  cluster(c, cc, clusters);
  return clusters;
}
}  // namespace

// 37 m out the range-adaptive threshold is 0.74 m: the low face of a far car (its bumper, 1.8 m
// wide and 0.4 m tall, the bonnet behind it missed by the beams) and a tree trunk 0.6 m beside
// it, 2.2 m tall, are one cluster, taller than a car and no vehicle. split_pole_from_piece cuts
// it into the trunk and the face, so that the face may join the rest of its car. A bush there
// (0.8 m across) is no pole, nor is a post whose top is only 0.2 m above the piece's (a far
// van's sparse corner column beside the rest of it): the cluster stays whole, as it does with
// the rule off.
TEST(DetectObjects, ATreeTrunkBesideAFarCarsFaceIsSplitFromIt)
{
  const auto boxesOf = [](const Cloud& c, bool rule) {
    ClassifierConfig cfg;
    cfg.split_pole_from_piece = rule;
    return boxesOfDefaultClusters(c, cfg, 1);
  };
  Cloud face;
  addSlab(face, 37.1f, 37.1f, -0.55f, 1.25f, -1.7f, -1.3f, 0.1f);
  Cloud scene = face;
  addSlab(scene, 36.9f, 36.9f, -1.2f, -1.1f, -1.7f, 0.5f, 0.1f);  // the trunk, 0.58 m off
  const auto split = boxesOf(scene, true);
  ASSERT_EQ(split.size(), 2u);
  const auto trunk = std::find_if(split.begin(), split.end(), [](const ClassifiedBox& b) { return b.box.dimensions.z() > 2.0f; });
  ASSERT_NE(trunk, split.end());
  EXPECT_LE(trunk->box.dimensions.x(), 0.2f);
  const auto face_box = std::find_if(split.begin(), split.end(), [](const ClassifiedBox& b) { return b.box.dimensions.z() < 0.5f; });
  ASSERT_NE(face_box, split.end());
  EXPECT_EQ(face_box->box.num_points, static_cast<uint32_t>(face.size()));
  EXPECT_NEAR(face_box->box.dimensions.x(), 1.8f, 0.05f);
  EXPECT_EQ(boxesOf(scene, false).size(), 1u);

  Cloud bush = face;
  addSlab(bush, 36.5f, 37.3f, -1.9f, -1.1f, -1.7f, 0.5f, 0.2f);  // 0.8 m across: no pole
  EXPECT_EQ(boxesOf(bush, true).size(), 1u);

  Cloud corner;
  addSlab(corner, 37.1f, 37.1f, -0.55f, 0.35f, -1.7f, 0.3f, 0.1f);  // a piece 0.9 m wide, 2.0 m tall
  addSlab(corner, 36.9f, 36.9f, -1.2f, -1.1f, -1.7f, 0.5f, 0.1f);  // its top 0.2 m above the piece's
  EXPECT_EQ(boxesOf(corner, false).size(), 1u);
  EXPECT_EQ(boxesOf(corner, true).size(), 1u);
}

TEST(DetectObjects, ACarBesideAHedgeFarOutIsSplitFromIt)
{
  // 35 m out the range-adaptive threshold is 0.7 m: a car (4.2 x 1.8 x 1.4 m, its rear and its
  // near side seen) 0.65 m beside a 14 m hedge 2 m tall is one cluster with it, too long for any
  // class. Clustered again at the fixed 0.5 m, it is a car and a hedge. Two hedges 0.65 m apart
  // stay one cluster (no part is a vehicle), and so does the car with split_merged_vehicles off.
  Cloud scene;
  addSlab(scene, 34.0f, 38.2f, 1.0f, 1.0f, -1.6f, -0.3f, 0.1f);   // the car's near side
  addSlab(scene, 34.0f, 34.0f, 1.1f, 2.8f, -1.6f, -0.3f, 0.1f);   // its rear
  addSlab(scene, 28.0f, 42.0f, 0.35f, 0.35f, -1.7f, 0.3f, 0.15f); // the hedge, 0.65 m nearer
  const auto detect = [](const Cloud& c, bool split, std::size_t expect_clusters) {
    ClassifierConfig cfg;
    cfg.split_merged_vehicles = split;
    return boxesOfDefaultClusters(c, cfg, expect_clusters);
  };
  ASSERT_LE(scene.size(), static_cast<std::size_t>(ClassifierConfig().split_max_points));
  const auto split = detect(scene, true, 1);
  ASSERT_EQ(split.size(), 2u);
  const auto car_box = std::find_if(split.begin(), split.end(), [](const ClassifiedBox& b) { return b.label == kClassCar; });
  ASSERT_NE(car_box, split.end());
  EXPECT_NEAR(car_box->box.center.x(), 36.1f, 0.1f);
  EXPECT_NEAR(car_box->box.center.y(), 1.9f, 0.1f);
  EXPECT_NEAR(car_box->box.dimensions.x(), 4.2f, 0.1f);
  // The hedge, the part after the car's, gets its box once the car has made the split a keeper.
  const auto hedge_box = std::find_if(split.begin(), split.end(), [](const ClassifiedBox& b) { return b.label != kClassCar; });
  ASSERT_NE(hedge_box, split.end());
  EXPECT_NEAR(hedge_box->box.dimensions.x(), 14.0f, 0.1f);
  EXPECT_NEAR(hedge_box->box.center.y(), 0.35f, 0.05f);
  EXPECT_GT(hedge_box->box.num_points, 0u);
  const auto merged = detect(scene, false, 1);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].label, kClassUnknown);

  Cloud hedges;
  addSlab(hedges, 28.0f, 42.0f, 0.35f, 0.35f, -1.7f, 0.3f, 0.15f);
  addSlab(hedges, 28.0f, 42.0f, 1.0f, 1.0f, -1.7f, 0.3f, 0.15f);
  EXPECT_EQ(detect(hedges, true, 1).size(), 1u);
}

TEST(DetectObjects, JoinsTheFragmentsOfACarButNotNeighbours)
{
  // A car seen end-on through sparse rings: its rear face (1.8 m wide, low) and its cabin's
  // rear (1.4 m wide, higher) 0.7 m apart, more than the clustering tolerance. Neither fits a
  // class alone; together they make a 2.5 m x 1.8 m x 1.4 m box, a car.
  Cloud c;
  addSlab(c, 10.0f, 10.05f, -0.9f, 0.9f, 0.3f, 1.0f);
  addSlab(c, 10.75f, 12.45f, -0.7f, -0.7f, 0.9f, 1.4f);  // cabin side edge
  addSlab(c, 10.75f, 10.8f, -0.7f, 0.7f, 0.9f, 1.4f);
  // A pedestrian 0.6 m beside the rear face: stays a pedestrian.
  addSlab(c, 10.0f, 10.4f, 1.5f, 1.8f, 0.0f, 1.7f);
  Clusters clusters = fixedThresholdClusters(c);
  ASSERT_EQ(clusters.size(), 3u);
  ClassifierConfig cfg;
  std::vector<ClassifiedBox> boxes;
  Clusters unmerged = clusters;
  detectObjects(c, unmerged, cfg, 1.0f, 0.0f, boxes);  // merging off
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(boxes[0].label, kClassUnknown);
  detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes);
  ASSERT_EQ(boxes.size(), 2u);
  ASSERT_EQ(clusters.size(), 2u);
  int cars = 0, peds = 0;
  for (const auto& b : boxes)
  {
    cars += b.label == kClassCar;
    peds += b.label == kClassPedestrian;
  }
  EXPECT_EQ(cars, 1);
  EXPECT_EQ(peds, 1);
  std::size_t points = 0;
  for (const auto& k : clusters)
    points += k.size();
  EXPECT_EQ(points, c.size());
}

TEST(DetectObjects, FarFragmentsJoinAcrossARangeAdaptiveGap)
{
  // The same end-on car, its two faces 1.2 m apart (a far car's rings are that sparse): at 40 m
  // the range-adaptive gap (0.04 * 40 = 1.6 m) joins them, the fixed 0.8 m does not; at 10 m
  // the gap is 0.8 m either way and they stay apart. (The cabin lies behind the rear face, in
  // its shadow, where merge_gap_shadow would join the two at any range: off here, this is the
  // range-adaptive gap's test; UnknownFragmentsJoinAcrossTheNearersShadow is the shadow's. So is
  // absorb_inside, which gives the cabin to the car box the end-face rule makes of the rear face.)
  ClassifierConfig cfg;
  cfg.merge_gap_shadow = 0.0f;
  cfg.absorb_inside = false;
  for (const float x : { 40.0f, 10.0f })
  {
    Cloud c;
    addSlab(c, x, x + 0.05f, -0.9f, 0.9f, 0.3f, 1.0f);
    addSlab(c, x + 1.25f, x + 1.3f, -0.7f, 0.7f, 0.9f, 1.4f);
    addSlab(c, x + 1.25f, x + 2.95f, -0.7f, -0.7f, 0.9f, 1.4f);
    Clusters clusters = fixedThresholdClusters(c);
    ASSERT_EQ(clusters.size(), 2u);
    std::vector<ClassifiedBox> boxes;
    Clusters fixed = clusters;
    detectObjects(c, fixed, cfg, 1.0f, 0.8f, boxes, 0.0f);
    EXPECT_EQ(boxes.size(), 2u) << "x " << x;
    detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f);
    if (x > 20.0f)
    {
      ASSERT_EQ(boxes.size(), 1u);
      EXPECT_EQ(boxes[0].label, kClassCar);
    }
    else
      EXPECT_EQ(boxes.size(), 2u);
  }
}

TEST(DetectObjects, UnknownSliversOfOneCarSideJoinUpToACarsLength)
{
  // A parked car's side at 40 m seen through its windows: three thin slivers 1.0 m apart along
  // 3.8 m. No class fits them alone or joined (one side only), but joined they are one unknown
  // box. A row of five (7.0 m, longer than any car: a fence, a wall) ends as two boxes. (The
  // joined side lies along the ray: with grazing_side_as_car, on by default, it then becomes a
  // car, see AGrazingSideIsACarWithinItsRange; off here.)
  Cloud c;
  for (const float x0 : { 40.0f, 41.6f, 43.2f })
    addSlab(c, x0, x0 + 0.6f, 2.0f, 2.05f, 0.3f, 1.3f);
  ClassifierConfig cfg;
  cfg.grazing_side_as_car = false;
  Clusters clusters = fixedThresholdClusters(c);
  ASSERT_EQ(clusters.size(), 3u);
  std::vector<ClassifiedBox> boxes;
  Clusters apart = clusters;
  cfg.join_unknown_fragments = false;
  detectObjects(c, apart, cfg, 1.0f, 0.8f, boxes, 0.04f);
  EXPECT_EQ(boxes.size(), 3u);
  cfg.join_unknown_fragments = true;
  detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassUnknown);
  EXPECT_NEAR(boxes[0].box.dimensions.x(), 3.8f, 0.1f);
  {
    ClassifierConfig grazing;
    Clusters three = fixedThresholdClusters(c);
    std::vector<ClassifiedBox> joined;
    detectObjects(c, three, grazing, 1.0f, 0.8f, joined, 0.04f);
    ASSERT_EQ(joined.size(), 1u);
    EXPECT_EQ(joined[0].label, kClassCar);
  }
  addSlab(c, 44.8f, 45.4f, 2.0f, 2.05f, 0.3f, 1.3f);
  addSlab(c, 46.4f, 47.0f, 2.0f, 2.05f, 0.3f, 1.3f);
  clusters = fixedThresholdClusters(c);
  ASSERT_EQ(clusters.size(), 5u);
  detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f);
  ASSERT_EQ(boxes.size(), 2u);
  for (const auto& b : boxes)
    EXPECT_LE(b.box.dimensions.x(), cfg.car.max_length);
}

namespace
{
/// detectObjects (fragment gap 0.8 m, growing by @p range_factor) on the fixed-threshold
/// clusters of @p c.
std::vector<ClassifiedBox> joinedBoxes(const Cloud& c, const ClassifierConfig& cfg, float range_factor = 0.0f)
{
  Clusters clusters = fixedThresholdClusters(c);
  std::vector<ClassifiedBox> boxes;
  detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, range_factor);
  return boxes;
}

/// @p c's two fixed-threshold clusters become one unknown box (@p joined) with the default
/// classifier, and stay two boxes once @p off has switched the joining rule off.
void expectOneUnknownOfTwo(const Cloud& c, float range_factor, const std::function<void(ClassifierConfig&)>& off,
                           ClassifiedBox& joined)
{
  ASSERT_EQ(fixedThresholdClusters(c).size(), 2u);
  ClassifierConfig cfg;
  std::vector<ClassifiedBox> boxes = joinedBoxes(c, cfg, range_factor);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassUnknown);
  joined = boxes[0];
  off(cfg);
  EXPECT_EQ(joinedBoxes(c, cfg, range_factor).size(), 2u);
}
}  // namespace

TEST(DetectObjects, LowUnknownFragmentsJoinToo)
{
  // The upper 0.6 m of a parked car behind a crest, in two pieces 0.6 m apart: lower than any
  // vehicle, so only the unknown-pair rule can join them, into one unknown box.
  Cloud c;
  addSlab(c, 20.0f, 20.8f, 2.0f, 2.4f, 1.0f, 1.6f);
  addSlab(c, 21.4f, 22.0f, 2.0f, 2.4f, 1.0f, 1.6f);
  ClassifiedBox joined;
  expectOneUnknownOfTwo(c, 0.0f, [](ClassifierConfig& cfg) { cfg.join_unknown_fragments = false; }, joined);
  EXPECT_NEAR(joined.box.dimensions.x(), 2.0f, 0.1f);
}

TEST(DetectObjects, TwoLongUnknownPiecesOfAPersonsSizeTogetherJoinAndStayUnknown)
{
  // A parked car's end 40 m ahead: the lower face (1.1 m across, 0.6 m of points) and, 1.2 m
  // behind it, the line of its roof (0.9 m across, 1.2 m tall, 5 cm deep). Each is unknown
  // (too low, too thin); joined they have a cyclist's size (1.35 x 1.1 x 1.2 m).
  Cloud c;
  addSlab(c, 40.0f, 40.1f, 0.0f, 1.1f, 0.0f, 0.6f);
  addSlab(c, 41.3f, 41.35f, 0.1f, 1.0f, 0.0f, 1.2f);
  ClassifiedBox joined;
  expectOneUnknownOfTwo(c, 0.06f, [](ClassifierConfig& cfg) { cfg.fragment_pair_min_length = 0.0f; }, joined);
  EXPECT_NEAR(joined.box.dimensions.x(), 1.35f, 0.1f);
  EXPECT_EQ(joined.box.num_points, c.size());
  {
    // Pieces shorter than the minimum (a person's: 0.5 m) stay apart.
    Cloud person;
    addSlab(person, 40.0f, 40.1f, 0.0f, 0.5f, 0.0f, 0.6f);
    addSlab(person, 41.3f, 41.35f, 0.1f, 0.6f, 0.0f, 1.2f);
    ASSERT_EQ(fixedThresholdClusters(person).size(), 2u);
    EXPECT_EQ(joinedBoxes(person, ClassifierConfig(), 0.06f).size(), 2u);
  }
}

TEST(DetectObjects, UnknownFragmentsJoinAcrossTheNearersShadow)
{
  // A parked car 13 m ahead and 6 m to the side: its trunk (a face 1.5 m wide, 0.9 m high) and,
  // behind the dark rear window, a slice of its roof, 1.1 m farther along the same bearings:
  // more than the 0.8 m gap apart, but the gap lies in the trunk's shadow.
  Cloud c;
  addSlab(c, 11.6f, 11.7f, 5.7f, 7.2f, 0.0f, 0.9f);
  addSlab(c, 12.8f, 12.85f, 6.45f, 7.05f, 0.1f, 1.25f);
  ASSERT_EQ(fixedThresholdClusters(c).size(), 2u);
  // Joined, the two are the stepped end view of ARearFaceAndTheRoofOverTheTrunkAreACar, a car;
  // without that rule one unknown box. merge_gap_shadow 0 is off: the gap decides alone.
  ClassifierConfig cfg;
  std::vector<ClassifiedBox> boxes = joinedBoxes(c, cfg, 0.06f);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassCar);
  EXPECT_EQ(boxes[0].box.num_points, c.size());
  cfg.stepped_end_max_depth = 0.0f;
  boxes = joinedBoxes(c, cfg, 0.06f);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassUnknown);
  cfg.merge_gap_shadow = 0.0f;
  cfg.absorb_inside = false;  // else the trunk's end-face car box, along the ray, holds the slice
  EXPECT_EQ(joinedBoxes(c, cfg, 0.06f).size(), 2u);

  // The same slice as far from the trunk but beside it, on other bearings: seen apart.
  Cloud side;
  addSlab(side, 11.6f, 11.7f, 5.7f, 7.2f, 0.0f, 0.9f);
  addSlab(side, 11.6f, 11.65f, 8.3f, 8.9f, 0.1f, 1.25f);
  ASSERT_EQ(fixedThresholdClusters(side).size(), 2u);
  EXPECT_EQ(joinedBoxes(side, ClassifierConfig(), 0.06f).size(), 2u);
}

// The shadow gap grows with range (merge_gap_shadow_range_factor): 40 m ahead, a car's face and,
// 2.6 m behind it on the same bearings, the slice of its roof that the next ring finds: beyond
// merge_gap_shadow (2 m) and the range-adaptive gap (0.06 x 40 = 2.4 m), within 0.07 x 40 m.
TEST(DetectObjects, TheShadowGapGrowsWithRange)
{
  const auto ends = [](float x) {
    Cloud c;
    addSlab(c, x, x + 0.1f, -0.7f, 0.7f, 0.0f, 0.9f);
    addSlab(c, x + 2.7f, x + 2.75f, -0.5f, 0.5f, 0.1f, 1.3f);
    return c;
  };
  ClassifierConfig cfg;
  cfg.merge_gap_shadow_range_factor = 0.07f;
  cfg.absorb_inside = false;  // the face's end-face car box, along the ray, would hold the slice
  const Cloud far = ends(40.0f);
  ASSERT_EQ(fixedThresholdClusters(far).size(), 2u);
  std::vector<ClassifiedBox> boxes = joinedBoxes(far, cfg, 0.06f);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].box.num_points, far.size());
  EXPECT_EQ(joinedBoxes(ends(20.0f), cfg, 0.06f).size(), 2u);  // 0.07 x 20 m: 2 m
  cfg.merge_gap_shadow_range_factor = 0.0f;
  EXPECT_EQ(joinedBoxes(far, cfg, 0.06f).size(), 2u);
}

namespace
{
/// Checks that @p c is @p n fixed-threshold clusters of which cluster @p cyclist alone has a
/// cyclist's box, and returns the boxes detectObjects makes of them with @p cfg (the joins'
/// gap growing by 0.06 m per metre of range).
std::vector<ClassifiedBox> boxesOfPiecesWithACyclist(const Cloud& c, std::size_t n, std::size_t cyclist,
                                                     const ClassifierConfig& cfg)
{
  const Clusters clusters = fixedThresholdClusters(c);
  EXPECT_EQ(clusters.size(), n);
  float confidence;
  if (cyclist < clusters.size())
  {
    EXPECT_EQ(classify(fitBox(c, clusters[cyclist]), cfg, confidence), kClassCyclist);
  }
  return joinedBoxes(c, cfg, 0.06f);
}
}  // namespace

// A car 35 m ahead seen end-on, as the simulator's urban_intersection shows one: its face (1.2 m
// across, 0.7 m of points), then, 1.25 m farther over the hood the beams miss, its windshield
// with the column of its side's edge below it (1.2 x 0.4 x 1.15 m: a cyclist's size alone), then
// 1.3 m farther the top of its roof. Three clusters; the windshield, in the face's shadow, joins
// as an unknown fragment would (shadowed_person_min_range) and the three are one car.
TEST(DetectObjects, AFarCarsWindshieldOfACyclistsSizeJoinsItsFaceAndRoof)
{
  const auto car = [](float x) {
    Cloud c;
    addSlab(c, x, x + 0.05f, -0.6f, 0.6f, 0.3f, 1.0f);
    addSlab(c, x + 1.3f, x + 1.7f, -0.6f, 0.6f, 0.2f, 1.35f);
    addSlab(c, x + 3.0f, x + 3.05f, -0.5f, 0.5f, 1.0f, 1.45f);
    return c;
  };
  const Cloud c = car(35.0f);
  ClassifierConfig cfg;
  std::vector<ClassifiedBox> boxes = boxesOfPiecesWithACyclist(c, 3, 1, cfg);  // 1: the windshield
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassCar);
  EXPECT_EQ(boxes[0].box.num_points, c.size());
  cfg.shadowed_person_min_range = 0.0f;  // off: the cyclist stays apart, and so do face and roof
  boxes = joinedBoxes(c, cfg, 0.06f);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(boxes[1].label, kClassCyclist);

  // Nearer than shadowed_person_min_range (25 m) the rule leaves a person-sized box alone.
  boxes = joinedBoxes(car(20.0f), ClassifierConfig(), 0.06f);
  EXPECT_TRUE(std::any_of(boxes.begin(), boxes.end(), [](const ClassifiedBox& b) { return b.label == kClassCyclist; }));

  // A cyclist 1.5 m behind a hedge 7 m long, 30 m out: in its shadow, but joined the two would
  // be larger than any car, so they stay apart and the cyclist keeps its class.
  Cloud hedge;
  addSlab(hedge, 30.0f, 30.4f, -3.5f, 3.5f, 0.0f, 0.9f, 0.1f);
  addSlab(hedge, 31.9f, 32.3f, -0.6f, 0.6f, 0.0f, 1.7f);
  ASSERT_EQ(fixedThresholdClusters(hedge).size(), 2u);
  boxes = joinedBoxes(hedge, ClassifierConfig(), 0.06f);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[1].label, kClassCyclist);
}

// A van 42 m ahead seen end-on from behind a crest: its face, 1.2 m across and 1.6 m of points
// (a cyclist's size), and 1.8 m farther the ring over its roof, a strip 0.1 m high at the face's
// top. The face, in front of the roof line, joins as an unknown fragment would
// (person_before_roof_line): one box, up to a van's height.
TEST(DetectObjects, AFarVansFaceInFrontOfItsRoofLineJoinsIt)
{
  const auto van = [](float roof_top) {
    Cloud c;
    addSlab(c, 42.0f, 42.6f, -0.6f, 0.6f, 0.3f, 1.9f, 0.1f);
    addSlab(c, 44.4f, 44.45f, -0.65f, 0.65f, roof_top - 0.1f, roof_top);
    return c;
  };
  const Cloud c = van(1.95f);
  ClassifierConfig cfg;
  std::vector<ClassifiedBox> boxes = boxesOfPiecesWithACyclist(c, 2, 0, cfg);  // 0: the face
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].box.num_points, c.size());
  ClassifierConfig off = cfg;
  off.person_before_roof_line = false;
  boxes = joinedBoxes(c, off, 0.06f);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_TRUE(std::any_of(boxes.begin(), boxes.end(), [](const ClassifiedBox& b) { return b.label == kClassCyclist; }));
  // A strip 0.5 m above the face's top is no roof of the same vehicle: the cyclist stays.
  boxes = joinedBoxes(van(2.45f), cfg, 0.06f);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_TRUE(std::any_of(boxes.begin(), boxes.end(), [](const ClassifiedBox& b) { return b.label == kClassCyclist; }));
  // A taller van, its face 0.1-2.3 m (still a cyclist's height) and its roof line at 2.35 m: the
  // two together are taller than a car may be, and as a face and its roof line they still join.
  Cloud tall;
  addSlab(tall, 42.0f, 42.6f, -0.6f, 0.6f, 0.1f, 2.3f, 0.1f);
  addSlab(tall, 44.4f, 44.45f, -0.65f, 0.65f, 2.25f, 2.35f);
  boxes = boxesOfPiecesWithACyclist(tall, 2, 0, cfg);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_GT(boxes[0].box.dimensions.z(), cfg.car.max_height);
  EXPECT_EQ(joinedBoxes(tall, off, 0.06f).size(), 2u);
}

TEST(DetectObjects, APersonSizedColumnUpToTheTopBeamIsNoPerson)
{
  // Sensor frame, the sensor 1.73 m up, its top beam at +2 deg. A tree trunk 5 m ahead is seen
  // from the ground up to the top beam (0.17 m above the sensor there): a column of a person's
  // size, its true height unknown. A pedestrian 8 m away stays below the sensor's height.
  Cloud c;
  addSlab(c, 4.8f, 5.15f, -0.175f, 0.175f, -1.73f, 0.17f);  // the trunk
  addSlab(c, 8.0f, 8.4f, 3.0f, 3.3f, -1.73f, -0.05f);      // the pedestrian
  Cloud open = c;
  // The top beam sees walls all around at 30 m: one return per degree of azimuth.
  const float top = std::tan(2.0f * static_cast<float>(M_PI) / 180.0f);
  for (int a = 0; a < 360; ++a)
  {
    const float az = a * static_cast<float>(M_PI) / 180.0f;
    c.points.push_back(pt(30.0f * std::cos(az), 30.0f * std::sin(az), 30.0f * top));
    c.points.back().ring = kRingUnknown;  // single returns, 0.52 m apart: no clusters
  }
  const auto labels = [](const std::vector<ClassifiedBox>& boxes) {
    std::vector<int> l;
    for (const auto& b : boxes)
      l.push_back(b.label);
    std::sort(l.begin(), l.end());
    return l;
  };
  ClassifierConfig cfg;
  ASSERT_EQ(fixedThresholdClusters(c).size(), 2u);
  EXPECT_EQ(labels(joinedBoxes(c, cfg)), (std::vector<int>{ kClassUnknown, kClassPedestrian }));
  // In the open (nothing else on the top beam) the sweep's highest elevation is the trunk's
  // own top, which says nothing of the field of view: both stay pedestrians.
  EXPECT_EQ(labels(joinedBoxes(open, cfg)), (std::vector<int>{ kClassPedestrian, kClassPedestrian }));
  cfg.person_fov_margin_deg = 0.0f;  // off
  EXPECT_EQ(labels(joinedBoxes(c, cfg)), (std::vector<int>{ kClassPedestrian, kClassPedestrian }));
}

TEST(DetectObjects, ACarUpToTheTopBeamIsACarThoughLow)
{
  // Sensor frame, the top beam at +2 deg. A car 8 m ahead and uphill shows its rear and its
  // side, an L of 4.4 x 1.8 m, from 0.27 m below the sensor up to the top beam (0.28 m above it
  // at the rear): 0.55 m of it, under a car's 0.9 m. Beside it, the same L lower down (a low
  // wall, a hedge's top over a kerb), below the top beam: unknown either way.
  Cloud c;
  const auto addL = [&](float y0, float z0, float z1) {
    addSlab(c, 8.0f, 8.0f, y0, y0 + 1.8f, z0, z1);
    addSlab(c, 8.05f, 12.4f, y0, y0, z0, z1);
  };
  addL(-0.9f, -0.27f, 0.28f);
  addL(5.0f, -1.73f, -1.18f);
  const std::size_t n_box = c.size() / 2;
  const float top = std::tan(2.0f * static_cast<float>(M_PI) / 180.0f);
  for (int a = 0; a < 360; ++a)  // the top beam on walls all around, 30 m out
  {
    const float az = a * static_cast<float>(M_PI) / 180.0f;
    c.points.push_back(pt(30.0f * std::cos(az), 30.0f * std::sin(az), 30.0f * top));
    c.points.back().ring = kRingUnknown;
  }
  const auto labelNear = [](const std::vector<ClassifiedBox>& boxes, float y) {
    for (const auto& b : boxes)
      if (std::abs(b.box.center.y() - y) < 1.0f && b.box.dimensions.x() > 4.0f)
        return static_cast<int>(b.label);
    return -1;
  };
  ClassifierConfig cfg;
  ASSERT_EQ(fixedThresholdClusters(c).size(), 2u);
  std::vector<ClassifiedBox> boxes = joinedBoxes(c, cfg);
  EXPECT_EQ(labelNear(boxes, 0.0f), kClassCar);
  EXPECT_EQ(labelNear(boxes, 5.9f), kClassUnknown);
  const auto near_car = std::find_if(boxes.begin(), boxes.end(), [](const ClassifiedBox& b) { return b.label == kClassCar; });
  ASSERT_NE(near_car, boxes.end());
  EXPECT_LT(near_car->box.dimensions.z(), cfg.car.min_height);  // the box keeps its height
  // Off, or with fewer points than top_cut_min_points, the cut car stays unknown.
  ClassifierConfig off = cfg;
  off.top_cut_as_car = false;
  EXPECT_EQ(labelNear(joinedBoxes(c, off), 0.0f), kClassUnknown);
  ClassifierConfig few = cfg;
  few.top_cut_min_points = static_cast<int>(n_box) + 1;
  EXPECT_EQ(labelNear(joinedBoxes(c, few), 0.0f), kClassUnknown);
}

TEST(DetectObjects, ABusUpToTheTopBeamIsABusThoughLow)
{
  // Sensor frame, 1.73 m over the ground, the top beam at +2 deg. A bus 12.5 x 2.55 m passes
  // 3 m beside the sensor, 10 m ahead: its rear and its near side, an L from the ground up to
  // the top beam (0.36 m above the sensor at the rear), 2.0 m of its 3.1 m. Too long for a truck
  // (at most 12 m), too low for a bus (at least 2.5 m): unknown but for top_cut_as_bus.
  Cloud c;
  addSlab(c, 10.0f, 10.0f, 3.0f, 5.5f, -1.64f, 0.36f, 0.1f);
  addSlab(c, 10.1f, 22.5f, 3.0f, 3.0f, -1.64f, 0.36f, 0.1f);
  const float top = std::tan(2.0f * static_cast<float>(M_PI) / 180.0f);
  for (int a = 0; a < 360; ++a)  // the top beam on walls all around, 30 m out
  {
    const float az = a * static_cast<float>(M_PI) / 180.0f;
    c.points.push_back(pt(30.0f * std::cos(az), 30.0f * std::sin(az), 30.0f * top));
    c.points.back().ring = kRingUnknown;
  }
  const auto busLabel = [&](const ClassifierConfig& cfg) {
    for (const auto& b : joinedBoxes(c, cfg))
      if (b.box.dimensions.x() > 12.0f)
        return static_cast<int>(b.label);
    return -1;
  };
  ClassifierConfig cfg;
  EXPECT_EQ(busLabel(cfg), kClassBus);
  ClassifierConfig off = cfg;
  off.top_cut_as_bus = false;
  EXPECT_EQ(busLabel(off), kClassUnknown);
  // Without the walls the sweep's highest elevation is the bus's own top, which says nothing
  // of the field of view: unknown.
  c.points.resize(c.points.size() - 360);
  EXPECT_EQ(busLabel(cfg), kClassUnknown);
}

namespace
{
/// The box of every point of @p c, standing on the ground (z = 0) and @p height tall.
FittedBox standingBox(const Cloud& c, float height)
{
  std::vector<int> idx(c.size());
  std::iota(idx.begin(), idx.end(), 0);
  FittedBox b = fitBox(c, idx);
  b.min_z = 0.0f;
  b.dimensions.z() = height;
  return b;
}
}  // namespace

TEST(BoxFitting, AVanSeenAShadeShortIsATruck)
{
  // A 5.3 m van, 2.3 m tall, whose L-shape shows 4.7 m of its side: too tall for a car, and
  // a truck from 4.5 m (with the 5 m minimum it was unknown).
  Cloud van;
  addSlab(van, 20.0f, 24.7f, 0.0f, 0.0f, 0.3f, 2.3f);
  addSlab(van, 20.0f, 20.0f, 0.0f, 2.0f, 0.3f, 2.3f);
  const FittedBox b = standingBox(van, 2.3f);
  ASSERT_NEAR(b.dimensions.x(), 4.7f, 0.05f);
  ClassifierConfig cfg;
  float confidence;
  EXPECT_EQ(classify(b, cfg, confidence), kClassTruck);
  cfg.truck.min_length = 5.0f;
  EXPECT_EQ(classify(b, cfg, confidence), kClassUnknown);
}

TEST(BoxFitting, ATreeHasACarsSizeButNoBase)
{
  // Seen from 20 m, a roadside tree is its trunk (0.3 m wide, from the ground) and the underside
  // of its canopy (2.6 m x 1.8 m, 1.6-2.1 m up): 2.6 x 1.8 x 2.1 m, a car's size. Its base (the
  // lowest 0.8 m) is the trunk alone, so it is not a car; a car's L-shape of the same size is.
  Cloud tree;
  addSlab(tree, 20.0f, 20.3f, 0.0f, 0.3f, 0.0f, 2.1f);
  addSlab(tree, 18.85f, 21.45f, -0.75f, 1.05f, 1.6f, 2.1f);
  std::vector<int> all(tree.size());
  std::iota(all.begin(), all.end(), 0);
  const FittedBox tb = fitBox(tree, all);
  EXPECT_LT(tb.base_fraction, 0.3f);
  ClassifierConfig cfg;
  float confidence;
  EXPECT_EQ(classify(tb, cfg, confidence), kClassUnknown);
  cfg.vehicle_min_base_fraction = 0.0f;  // the test off: the tree passes as a car
  EXPECT_EQ(classify(tb, cfg, confidence), kClassCar);
  Cloud car;
  addSlab(car, 20.0f, 22.6f, 0.0f, 0.0f, 0.3f, 1.5f);
  addSlab(car, 20.0f, 20.0f, 0.0f, 1.8f, 0.3f, 1.5f);
  std::vector<int> car_idx(car.size());
  std::iota(car_idx.begin(), car_idx.end(), 0);
  const FittedBox cb = fitBox(car, car_idx);
  EXPECT_GT(cb.base_fraction, 0.9f);
  EXPECT_EQ(classify(cb, ClassifierConfig(), confidence), kClassCar);
}

TEST(BoxFitting, ABusBehindParkedCarsNeedsNoBase)
{
  // An 11.8 m bus 20 m out behind a row of parked cars: its side from 1.5 m up, and below that
  // only its front 2 m (a gap between the cars). No base along most of its length, but longer
  // than vehicle_base_max_length (8 m): a truck by size. With the limit off it is unknown.
  Cloud bus;
  addSlab(bus, 20.0f, 31.8f, 3.0f, 3.0f, 1.5f, 2.4f);
  addSlab(bus, 29.8f, 31.8f, 3.0f, 3.0f, 0.2f, 1.5f);
  addSlab(bus, 31.8f, 31.8f, 3.0f, 5.5f, 0.2f, 2.4f);
  const FittedBox b = standingBox(bus, 2.4f);
  ASSERT_NEAR(b.dimensions.x(), 11.8f, 0.05f);
  EXPECT_LT(b.base_fraction, 0.3f);
  ClassifierConfig cfg;
  float confidence;
  EXPECT_EQ(classify(b, cfg, confidence), kClassTruck);
  cfg.vehicle_base_max_length = 0.0f;
  EXPECT_EQ(classify(b, cfg, confidence), kClassUnknown);
}

// A car 20 m ahead seen from behind: only its rear face, 1.8 m wide and 0.3 m deep, 1.3 m tall.
// It fits no class as it is (a cyclist at most); with end_face_as_car it is a car heading along
// the ray, end_face_length long, its face where it was. The same face seen edge-on (its long side
// along the ray) and a taller face (a cyclist's height) stay what they were.
namespace
{
/// The one box detectObjects() makes of @p c, a single fixed-threshold cluster.
ClassifiedBox detectOne(const Cloud& c, const ClassifierConfig& cfg)
{
  Clusters clusters = fixedThresholdClusters(c);
  EXPECT_EQ(clusters.size(), 1u);
  std::vector<ClassifiedBox> boxes;
  detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes);
  EXPECT_EQ(boxes.size(), 1u);
  return boxes.empty() ? ClassifiedBox() : boxes[0];
}

/// detectOne with the default classifier but for one member.
template <class T>
ClassifiedBox detectWith(const Cloud& c, T ClassifierConfig::*member, T value)
{
  ClassifierConfig cfg;
  cfg.*member = value;
  return detectOne(c, cfg);
}

/// A box made from a face at x = @p face_x seen from the origin: heading along the ray (x),
/// @p length long and about @p width wide, the face where it was and the box extending away.
void expectAlongTheRay(const ClassifiedBox& b, float face_x, float length, float width)
{
  EXPECT_NEAR(std::remainder(b.box.yaw, static_cast<float>(M_PI)), 0.0f, 0.05f);
  EXPECT_NEAR(b.box.dimensions.x(), length, 1e-3f);
  EXPECT_NEAR(b.box.dimensions.y(), width, 0.1f);
  EXPECT_NEAR(b.box.center.x(), face_x + 0.5f * length, 0.1f);
  EXPECT_NEAR(b.box.center.y(), 0.0f, 0.1f);
}
}  // namespace

TEST(DetectObjects, AnEndFaceIsACarAlongTheRay)
{
  auto detect = [](const Cloud& c, bool end_face) { return detectWith(c, &ClassifierConfig::end_face_as_car, end_face); };
  Cloud rear;
  addSlab(rear, 20.0f, 20.3f, -0.9f, 0.9f, 0.3f, 1.6f);
  const ClassifiedBox off = detect(rear, false), on = detect(rear, true);
  EXPECT_NE(off.label, kClassCar);
  EXPECT_EQ(on.label, kClassCar);
  expectAlongTheRay(on, 20.0f, 4.0f, 1.8f);

  Cloud edge_on;  // the same slab turned 90 deg: its long side points at the sensor
  addSlab(edge_on, 20.0f, 21.8f, -0.15f, 0.15f, 0.3f, 1.6f);
  EXPECT_NE(detect(edge_on, true).label, kClassCar);
  Cloud tall;  // a cyclist seen side-on: as wide, but 1.9 m tall, its rider 0.5 m wide above the wheels
  addSlab(tall, 20.0f, 20.3f, -0.9f, 0.9f, 0.0f, 1.0f);
  addSlab(tall, 20.0f, 20.3f, -0.25f, 0.25f, 1.0f, 1.9f);
  EXPECT_EQ(detect(tall, true).label, detect(tall, false).label);
}

// An SUV 20 m ahead seen from behind: its rear face 1.8 m wide, 0.3 m deep and 1.9 m tall, taller
// than end_face_max_height, but its roof edge runs across the whole face: a car along the ray
// with end_face_flat_top_fraction, not without it (0). Two people side by side make a face as
// wide and as tall, but only their heads reach its top 0.25 m: not a car. Nor a cyclist's rider.
TEST(DetectObjects, ATallFaceWithAFlatTopIsACar)
{
  auto detect = [](const Cloud& c, float fraction) {
    return detectWith(c, &ClassifierConfig::end_face_flat_top_fraction, fraction);
  };
  Cloud suv;
  addSlab(suv, 20.0f, 20.3f, -0.9f, 0.9f, 0.0f, 1.9f);
  const ClassifiedBox on = detect(suv, 0.7f);
  EXPECT_EQ(on.label, kClassCar);
  expectAlongTheRay(on, 20.0f, 4.0f, 1.8f);
  EXPECT_NE(detect(suv, 0.0f).label, kClassCar);

  Cloud people;  // shoulders 1.5 m up across the pair, a 0.25 m head above each
  addSlab(people, 20.0f, 20.3f, -0.9f, 0.9f, 0.0f, 1.5f);
  addSlab(people, 20.0f, 20.3f, -0.6f, -0.35f, 1.5f, 1.85f);
  addSlab(people, 20.0f, 20.3f, 0.35f, 0.6f, 1.5f, 1.85f);
  EXPECT_NE(detect(people, 0.7f).label, kClassCar);
  Cloud cyclist;
  addSlab(cyclist, 20.0f, 20.3f, -0.9f, 0.9f, 0.0f, 1.0f);
  addSlab(cyclist, 20.0f, 20.3f, -0.25f, 0.25f, 1.0f, 1.9f);
  EXPECT_NE(detect(cyclist, 0.7f).label, kClassCar);
}

// A car 40 m ahead seen from behind by three rings: its face 1.6 m wide, 0.3 m deep, points
// spanning 0.8 m (0.5-1.3 m up) on a box standing on the ground. Beyond end_face_far_range its
// points need only end_face_far_min_points_height: a car along the ray. The same face 20 m out,
// or with the far range off, spans less than a car's min height and stays what it was.
TEST(DetectObjects, AFarEndFaceNeedsFewerRings)
{
  auto detect = [](float x, float far_range) {
    Cloud face;
    addSlab(face, x, x + 0.3f, -0.8f, 0.8f, 0.5f, 1.3f);
    ClassifierConfig cfg;
    cfg.end_face_far_range = far_range;
    Clusters clusters = fixedThresholdClusters(face);
    EXPECT_EQ(clusters.size(), 1u);
    // Ground at z = 0 all round: the box stands on it (1.3 m tall, its points 0.8 m).
    GroundHeightGrid ground;
    ground.resolution = 0.5f;
    ground.origin_x = x - 5.0f, ground.origin_y = -5.0f;
    ground.width = ground.height = 20;
    ground.z.assign(400, 0.0f);
    std::vector<ClassifiedBox> boxes;
    detectObjects(face, clusters, cfg, 1.0f, 0.8f, boxes, 0.0f, &ground);
    EXPECT_EQ(boxes.size(), 1u);
    return boxes.empty() ? ClassifiedBox() : boxes[0];
  };
  const ClassifiedBox far = detect(40.0f, 30.0f);
  EXPECT_EQ(far.label, kClassCar);
  EXPECT_NEAR(far.box.dimensions.x(), 4.0f, 1e-3f);
  EXPECT_NE(detect(40.0f, 0.0f).label, kClassCar);
  EXPECT_NE(detect(20.0f, 30.0f).label, kClassCar);
}

// A truck 25 m ahead seen from behind: only its rear doors, 2.4 m wide, 0.1 m deep and 2.8 m
// tall (0.3-3.1 m up). Unknown by size; with truck_face_length it is a truck heading along the
// ray, that long, its face where it was. A face as wide but 2.2 m tall (below
// truck_face_min_height: a van's or a wall's) stays unknown, and 0 turns the rule off. A car's
// rear face with a pole 0.3 m beside it makes a box of that size too, but only the pole reaches
// above a car's height: it stays unknown (without pole_split_max_width, which splits it first).
TEST(DetectObjects, ATallEndFaceIsATruckAlongTheRay)
{
  auto detect = [](const Cloud& c, float length) { return detectWith(c, &ClassifierConfig::truck_face_length, length); };
  Cloud rear;
  addSlab(rear, 25.0f, 25.1f, -1.2f, 1.2f, 0.3f, 3.1f);
  const ClassifiedBox off = detect(rear, 0.0f), on = detect(rear, 8.0f);
  EXPECT_EQ(off.label, kClassUnknown);
  ASSERT_EQ(on.label, kClassTruck);
  expectAlongTheRay(on, 25.0f, 8.0f, 2.4f);

  Cloud low;  // 2.2 m tall
  addSlab(low, 25.0f, 25.1f, -1.2f, 1.2f, 0.3f, 2.5f);
  EXPECT_EQ(detect(low, 8.0f).label, kClassUnknown);
  Cloud edge_on;  // the tall face turned 90 deg: its long side points at the sensor
  addSlab(edge_on, 25.0f, 27.4f, -0.05f, 0.05f, 0.3f, 3.1f);
  EXPECT_NE(detect(edge_on, 8.0f).label, kClassTruck);
  Cloud car_and_pole;
  addSlab(car_and_pole, 25.0f, 25.1f, -0.9f, 0.9f, 0.3f, 1.6f);
  addSlab(car_and_pole, 25.0f, 25.1f, 1.2f, 1.25f, 0.3f, 3.1f);
  ClassifierConfig no_pole_split;  // the pole split would cut the pole off first
  no_pole_split.pole_split_max_width = 0.0f;
  const ClassifiedBox cp = detectOne(car_and_pole, no_pole_split);
  ASSERT_GE(cp.box.dimensions.x(), 1.9f);  // a truck's width and height: only the upper span tells
  ASSERT_GE(cp.box.dimensions.z(), 2.5f);
  EXPECT_EQ(cp.label, kClassUnknown);
}

// A parked car 20 m out (4 x 1.8 m, 0.2-1.5 m up) with a 3.5 m pole 0.3 m beside it: one cluster,
// 4 x 2.4 x 3.5 m, too tall for a car. Only the pole reaches above a car's height, so with
// pole_split_max_width the pole's points are split off and the rest is a car; off (0), one
// unknown box. A van's body (all of it 2.6 m tall) is not split.
TEST(DetectObjects, APoleBesideACarIsSplitOff)
{
  auto detect = [](const Cloud& c, float width) {
    ClassifierConfig cfg;
    cfg.pole_split_max_width = width;
    Clusters clusters = fixedThresholdClusters(c);
    EXPECT_EQ(clusters.size(), 1u);
    std::vector<ClassifiedBox> boxes;
    detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes);
    EXPECT_EQ(boxes.size(), clusters.size());
    return boxes;
  };
  Cloud scene;
  addSlab(scene, 20.0f, 24.0f, -0.9f, 0.9f, 0.2f, 1.5f, 0.1f);
  addSlab(scene, 20.5f, 20.6f, 1.2f, 1.3f, 0.2f, 3.5f);
  const auto off = detect(scene, 0.0f);
  ASSERT_EQ(off.size(), 1u);
  EXPECT_EQ(off[0].label, kClassUnknown);
  const auto on = detect(scene, 0.5f);
  ASSERT_EQ(on.size(), 2u);
  const ClassifiedBox& car = on[0].label == kClassCar ? on[0] : on[1];
  const ClassifiedBox& pole = on[0].label == kClassCar ? on[1] : on[0];
  EXPECT_EQ(car.label, kClassCar);
  EXPECT_NEAR(car.box.dimensions.x(), 4.0f, 0.15f);
  EXPECT_NEAR(car.box.dimensions.y(), 1.8f, 0.15f);
  EXPECT_NEAR(car.box.center.y(), 0.0f, 0.1f);
  EXPECT_EQ(pole.label, kClassUnknown);
  EXPECT_NEAR(pole.box.center.y(), 1.25f, 0.1f);

  Cloud van;  // 4.2 x 1.9 x 2.6 m: too tall for a car, too short for a truck, wide at the top
  addSlab(van, 20.0f, 24.2f, -0.95f, 0.95f, 0.2f, 2.8f, 0.1f);
  const auto v = detect(van, 0.5f);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].label, kClassUnknown);
}

// A car 20 m ahead seen from behind, its trunk lid missed by the beams: its rear face (1.6 m wide,
// 0.3-0.9 m up) and, 1.1 m farther, its rear window and roof (1.4 m wide, 1.0-1.4 m up), two
// clusters that the shadow join makes one 1.6 x 1.4 m unknown box, too deep for an end face.
// With stepped_end_max_depth it is a car along the ray, end_face_length long, from the rear face
// away from the sensor. Off, or with the farther part lower than the face (a low wall behind a
// sign), it stays unknown.
TEST(DetectObjects, ARearFaceAndTheRoofOverTheTrunkAreACar)
{
  auto detect = [](float far_z0, float far_z1, float max_depth) {
    Cloud c;
    addSlab(c, 20.0f, 20.1f, -0.8f, 0.8f, 0.3f, 0.9f);
    addSlab(c, 21.2f, 21.3f, -0.7f, 0.7f, far_z0, far_z1);
    Clusters clusters = fixedThresholdClusters(c);
    EXPECT_EQ(clusters.size(), 2u);
    ClassifierConfig cfg;
    cfg.stepped_end_max_depth = max_depth;
    std::vector<ClassifiedBox> boxes;
    detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes);
    EXPECT_EQ(boxes.size(), 1u);  // joined either way (the shadow join)
    return boxes.empty() ? ClassifiedBox() : boxes[0];
  };
  const ClassifiedBox on = detect(1.0f, 1.4f, 2.0f);
  EXPECT_EQ(on.label, kClassCar);
  EXPECT_NEAR(std::remainder(on.box.yaw, static_cast<float>(M_PI)), 0.0f, 0.05f);  // along the ray (x)
  EXPECT_NEAR(on.box.dimensions.x(), 4.0f, 1e-3f);
  EXPECT_NEAR(on.box.dimensions.y(), 1.6f, 0.1f);
  EXPECT_NEAR(on.box.center.x(), 20.0f + 2.0f, 0.1f);  // from the rear face, away from the sensor
  EXPECT_NEAR(on.box.center.y(), 0.0f, 0.1f);
  EXPECT_EQ(detect(1.0f, 1.4f, 0.0f).label, kClassUnknown);  // off
  EXPECT_EQ(detect(1.0f, 1.3f, 1.2f).label, kClassUnknown);  // deeper than allowed
  EXPECT_EQ(detect(0.3f, 0.8f, 2.0f).label, kClassUnknown);  // the farther part no higher
}

// The same car 40 m ahead, its trunk lid seen, so that the rear face, the lid and the roof make
// one cluster: the rear face (1.6 m wide, 0.3-0.9 m up), the lid 0.9 m up over the next 0.6 m
// and, up to 1.4 m from the face, its rear window and roof (1.0-1.8 m up). One 1.6 x 1.4 m unknown
// box; with stepped_end_one_cluster a car along the ray, from the rear face away from the sensor.
// Off, or with the farther part no higher than the face, unknown.
TEST(DetectObjects, ARearFaceAndItsRoofInOneClusterAreACar)
{
  auto detect = [](float far_z1, bool one_cluster) {
    Cloud c;
    addSlab(c, 40.0f, 40.1f, -0.8f, 0.8f, 0.3f, 0.9f);
    addSlab(c, 40.15f, 40.7f, -0.8f, 0.8f, 0.9f, 0.9f);
    addSlab(c, 40.75f, 41.4f, -0.7f, 0.7f, far_z1 - 0.8f, far_z1, 0.1f);
    ClassifierConfig cfg;
    cfg.stepped_end_one_cluster = one_cluster;
    return detectOne(c, cfg);
  };
  const ClassifiedBox on = detect(1.8f, true);
  EXPECT_EQ(on.label, kClassCar);
  EXPECT_NEAR(std::remainder(on.box.yaw, static_cast<float>(M_PI)), 0.0f, 0.05f);
  EXPECT_NEAR(on.box.dimensions.x(), 4.0f, 1e-3f);
  EXPECT_NEAR(on.box.center.x(), 40.0f + 2.0f, 0.1f);
  EXPECT_NEAR(on.box.center.y(), 0.0f, 0.1f);
  EXPECT_EQ(detect(1.8f, false).label, kClassUnknown);
  EXPECT_EQ(detect(0.85f, true).label, kClassUnknown);  // the farther part no higher than the face
}

// A car parked 15 m behind the sensor, 2.3 m to its right, seen along its near side at a grazing
// angle with a sliver of its end: a 4.3 x 0.6 m box, 1.4 m tall, too thin for a car. With
// grazing_side_as_car it is a car 1.8 m wide whose near side stays where it was (the box extends
// away from the ray); the same box beyond grazing_side_max_range, or square to the ray (a wall
// seen face-on), stays unknown.
TEST(DetectObjects, AGrazingSideIsACarWithinItsRange)
{
  auto detect = [](const Cloud& c, bool on) { return detectWith(c, &ClassifierConfig::grazing_side_as_car, on); };
  auto car_side = [](float x0) {
    Cloud c;
    addSlab(c, x0, x0 + 4.3f, -2.0f, -2.0f, 0.3f, 1.4f);  // the near side
    addSlab(c, x0 + 4.3f, x0 + 4.3f, -2.6f, -2.0f, 0.3f, 1.4f);  // a sliver of the end
    return c;
  };
  const Cloud near = car_side(-19.3f);
  EXPECT_EQ(detect(near, false).label, kClassUnknown);
  const ClassifiedBox on = detect(near, true);
  EXPECT_EQ(on.label, kClassCar);
  EXPECT_NEAR(std::remainder(on.box.yaw, static_cast<float>(M_PI)), 0.0f, 0.05f);
  EXPECT_NEAR(on.box.dimensions.x(), 4.3f, 0.1f);
  EXPECT_NEAR(on.box.dimensions.y(), 1.8f, 1e-3f);
  EXPECT_NEAR(on.box.center.y(), -2.0f - 0.9f, 0.05f);  // from the seen side, away from the ray
  EXPECT_EQ(detect(car_side(-32.0f), true).label, kClassCar);  // 30 m out: within the default range
  {
    ClassifierConfig cfg;
    cfg.grazing_side_max_range = 25.0f;
    EXPECT_EQ(detectOne(car_side(-32.0f), cfg).label, kClassUnknown);  // beyond 25 m
  }

  Cloud face_on;  // the same slab square to the ray, 15 m to the side
  addSlab(face_on, -2.15f, 2.15f, -15.0f, -15.0f, 0.3f, 1.4f);
  addSlab(face_on, 2.15f, 2.15f, -15.6f, -15.0f, 0.3f, 1.4f);
  EXPECT_EQ(detect(face_on, true).label, kClassUnknown);
}

// A car's side seen at a grazing angle (AGrazingSideIsACarWithinItsRange) is a car box reaching
// 1.8 m away from the ray; a piece of its roof 1.4 m off the side, 1.5 m long (no sliver), lies
// inside that box but too far from the side for the fragment joins, and outside its shadow.
// absorb_inside gives its points to the car; a piece reaching 0.7 m out of the box stays apart.
TEST(DetectObjects, APieceInsideAVehicleBoxJoinsIt)
{
  const auto scene = [](float y0) {
    Cloud c;
    addSlab(c, -19.3f, -15.0f, -2.0f, -2.0f, 0.3f, 1.4f);  // the near side
    addSlab(c, -15.0f, -15.0f, -2.6f, -2.0f, 0.3f, 1.4f);  // a sliver of the end
    addSlab(c, -18.5f, -17.0f, y0, -3.4f, 1.2f, 1.4f);      // the piece
    return c;
  };
  ClassifierConfig cfg, off;
  off.absorb_inside = false;
  const Cloud c = scene(-3.4f);
  ASSERT_EQ(fixedThresholdClusters(c).size(), 2u);
  ASSERT_EQ(joinedBoxes(c, off).size(), 2u);
  Clusters clusters = fixedThresholdClusters(c);
  std::vector<ClassifiedBox> boxes;
  detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, 0.0f);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassCar);
  EXPECT_NEAR(boxes[0].box.dimensions.y(), 1.8f, 1e-3f);  // the grazing side's box, kept
  EXPECT_EQ(clusters[0].size(), c.size());
  EXPECT_TRUE(std::is_sorted(clusters[0].begin(), clusters[0].end()));
  const Cloud out_of_box = scene(-4.5f);
  ASSERT_EQ(fixedThresholdClusters(out_of_box).size(), 2u);
  EXPECT_EQ(joinedBoxes(out_of_box, cfg).size(), 2u);
}

// A parked car 10 m ahead (an L, 4.4 x 1.8 m) and a few-point sliver (a pillar seen alone) 0.9 m
// beyond its end: too far for fragment joining (0.8 m), within absorb_margin. The sliver's
// points join the car's cluster and the car keeps its box; a sliver 1.5 m away, a person-sized
// post beside the car and absorb_margin 0 leave separate detections.
TEST(DetectObjects, SliversBesideAVehicleJoinItsCluster)
{
  Cloud c;
  addSlab(c, 10.0f, 14.4f, 0.0f, 0.0f, 0.3f, 1.4f);
  addSlab(c, 10.0f, 10.0f, 0.0f, 1.8f, 0.3f, 1.4f);
  const std::size_t car_points = c.size();
  addSlab(c, 15.3f, 15.3f, 1.0f, 1.0f, 0.3f, 1.3f);  // 21 points, 0.9 m beyond the car's end
  const auto detect = [](const Cloud& cloud, const ClassifierConfig& cfg, Clusters& clusters) {
    clusters = fixedThresholdClusters(cloud);
    std::vector<ClassifiedBox> boxes;
    detectObjects(cloud, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f);
    return boxes;
  };
  ClassifierConfig cfg;
  Clusters clusters;
  auto boxes = detect(c, cfg, clusters);
  ASSERT_EQ(boxes.size(), 1u);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassCar);
  EXPECT_NEAR(boxes[0].box.dimensions.x(), 4.4f, 0.06f);  // the car's own box
  EXPECT_EQ(clusters[0].size(), c.size());
  EXPECT_EQ(boxes[0].box.num_points, c.size());
  EXPECT_TRUE(std::is_sorted(clusters[0].begin(), clusters[0].end()));

  ClassifierConfig off = cfg;
  off.absorb_margin = 0.0f;
  boxes = detect(c, off, clusters);
  EXPECT_EQ(boxes.size(), 2u);

  Cloud far = c;
  far.points.resize(car_points);
  addSlab(far, 15.9f, 15.9f, 1.0f, 1.0f, 0.3f, 1.3f);  // 1.5 m beyond
  EXPECT_EQ(detect(far, cfg, clusters).size(), 2u);

  Cloud post = c;
  post.points.resize(car_points);
  addSlab(post, 15.3f, 15.6f, 0.8f, 1.2f, 0.0f, 1.7f);  // a pedestrian's size: classified, kept
  boxes = detect(post, cfg, clusters);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NE(boxes[1].label, kClassUnknown);
}

// A far parked car seen end-on comes as a cyclist-sized piece (its face and the front of its
// roof) and a sliver of its far corner 1.3 m beyond: outside absorb_margin (1 m). Beyond absorb_far_min_range the piece takes
// the sliver within the margin grown with range (0.05 x 38 m = 1.9 m); the same pair 12 m out, a
// sliver 2.5 m beyond, a fragment wider than absorb_far_max_width and the options off leave two
// detections.
TEST(DetectObjects, AFarPiecesSliverJoinsItsCluster)
{
  const auto scene = [](float x0, float gap) {
    Cloud c;
    addSlab(c, x0, x0 + 1.0f, 0.0f, 1.8f, 0.3f, 1.8f, 0.1f);  // the face and a little of the roof
    addSlab(c, x0 + 1.0f + gap, x0 + 1.0f + gap, 0.9f, 0.9f, 0.3f, 1.8f, 0.1f);  // 16 points
    return c;
  };
  const auto detect = [](const Cloud& cloud, const ClassifierConfig& cfg) {
    Clusters clusters = fixedThresholdClusters(cloud);
    std::vector<ClassifiedBox> boxes;
    detectObjects(cloud, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f);
    return boxes;
  };
  ClassifierConfig off;
  off.absorb_far_min_range = 0.0f;
  off.absorb_margin_range_factor = 0.0f;
  ClassifierConfig on = off;
  on.absorb_far_min_range = 25.0f;
  on.absorb_margin_range_factor = 0.05f;
  const Cloud far = scene(38.0f, 1.3f);
  const auto two = detect(far, off);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_TRUE(isPersonClass(two[0].label) || isPersonClass(two[1].label));
  const auto one = detect(far, on);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_TRUE(isPersonClass(one[0].label));
  EXPECT_EQ(one[0].box.num_points, far.size());
  EXPECT_NEAR(one[0].box.dimensions.x(), 1.8f, 0.05f);  // the piece's own box
  EXPECT_EQ(detect(scene(12.0f, 1.3f), on).size(), 2u);  // near: not a far piece
  EXPECT_EQ(detect(scene(38.0f, 2.5f), on).size(), 2u);  // beyond the grown margin
  // A fragment 0.3 m across (a person cut to 20 points, beside the far piece) is no sliver.
  Cloud person;
  addSlab(person, 38.0f, 39.0f, 0.0f, 1.8f, 0.3f, 1.8f, 0.1f);
  addSlab(person, 40.3f, 40.6f, 0.8f, 1.05f, 0.3f, 1.8f, 0.25f);
  ASSERT_EQ(detect(person, off).size(), 2u);
  EXPECT_EQ(detect(person, on).size(), 2u);
  ClassifierConfig wide = on;
  wide.absorb_far_max_width = 0.5f;
  EXPECT_EQ(detect(person, wide).size(), 1u);
}

namespace
{
/// Ground points on the plane z = -1.7 + 0.05 x over x in [x0, x1], y in [-10, 10] (25 cm
/// apart), none inside the hole [hx0, hx1] x [hy0, hy1] (the ground an object hides); all
/// marked as ground in @p mask.
void addSlopedGround(Cloud& c, std::vector<uint8_t>& mask, float x0, float x1, float hx0, float hx1, float hy0,
                     float hy1)
{
  for (float x = x0; x <= x1; x += 0.25f)
    for (float y = -10.0f; y <= 10.0f; y += 0.25f)
      if (!(x >= hx0 && x <= hx1 && y >= hy0 && y <= hy1))
      {
        c.points.push_back(pt(x, y, -1.7f + 0.05f * x));
        mask.push_back(1);
      }
}
}  // namespace

// The grid holds the mean ground height per cell; around a hole it gives the plane's height
// there from the cells beside it; far from any ground, nothing; non-ground points do not count.
TEST(GroundGrid, LocalHeightAroundAHole)
{
  Cloud c;
  std::vector<uint8_t> mask;
  addSlopedGround(c, mask, 0.0f, 40.0f, 18.0f, 22.0f, -1.0f, 1.0f);
  c.points.push_back(pt(20.0f, 0.0f, 5.0f));  // a non-ground point in the hole
  mask.push_back(0);
  GroundHeightGrid grid;
  buildGroundGrid(c, mask, 1.0f, 120.0f, grid);
  ASSERT_FALSE(grid.empty());
  EXPECT_TRUE(std::isnan(grid.z[static_cast<std::size_t>(-grid.origin_y) * grid.width + 20]));  // cell [20, 21) x [0, 1)
  const float h = grid.heightNear(Eigen::Vector2f(18.5f, -0.5f), Eigen::Vector2f(21.5f, 0.5f), 2.0f);
  EXPECT_NEAR(h, -1.7f + 0.05f * 20.0f, 0.06f);
  // On the slope the local height differs from the sensor's: 2 m higher at x = 40 than at 0.
  EXPECT_NEAR(grid.heightNear(Eigen::Vector2f(38.0f, -1.0f), Eigen::Vector2f(39.0f, 1.0f), 1.0f), -1.7f + 0.05f * 38.5f,
              0.1f);
  EXPECT_TRUE(std::isnan(grid.heightNear(Eigen::Vector2f(60.0f, 30.0f), Eigen::Vector2f(62.0f, 31.0f), 2.0f)));
  std::vector<uint8_t> short_mask(3, 1);
  EXPECT_THROW(buildGroundGrid(c, short_mask, 1.0f, 120.0f, grid), std::invalid_argument);
  std::vector<uint8_t> none(c.size(), 0);
  buildGroundGrid(c, none, 1.0f, 120.0f, grid);
  EXPECT_TRUE(grid.empty());
  EXPECT_TRUE(std::isnan(grid.heightNear(Eigen::Vector2f(0.0f, 0.0f), Eigen::Vector2f(1.0f, 1.0f), 2.0f)));
  EXPECT_THROW(buildGroundGrid(c, mask, 1.0f, 120.0f, grid, 0), std::invalid_argument);
}

// With a stride, every stride-th point of the cloud counts: in a cell holding heights 0, 1, 2,
// 3 (in cloud order) the mean is 1.5 with stride 1 and (0 + 2) / 2 = 1 with stride 2; the
// grid's extent comes from the counted points only, and a second call starts from scratch.
TEST(GroundGrid, StrideTakesEveryNthPoint)
{
  Cloud c;
  for (int k = 0; k < 4; ++k)
    c.points.push_back(pt(10.2f + 0.1f * k, -3.5f, static_cast<float>(k)));
  c.points.push_back(pt(-20.5f, 7.5f, 0.0f));  // index 4: counted by strides 1, 2 and 4
  c.points.push_back(pt(30.5f, 30.5f, 9.0f));  // index 5: by stride 1 only
  std::vector<uint8_t> mask(c.size(), 1);
  GroundHeightGrid grid;
  const auto at = [&](float x, float y) {
    const int ix = static_cast<int>(std::floor((x - grid.origin_x) / grid.resolution));
    const int iy = static_cast<int>(std::floor((y - grid.origin_y) / grid.resolution));
    return grid.z[static_cast<std::size_t>(iy) * grid.width + ix];
  };
  buildGroundGrid(c, mask, 1.0f, 120.0f, grid, 1);
  EXPECT_FLOAT_EQ(at(10.5f, -3.5f), 1.5f);
  EXPECT_EQ(grid.width, 52);  // x cells -21 .. 30
  buildGroundGrid(c, mask, 1.0f, 120.0f, grid, 2);
  EXPECT_FLOAT_EQ(at(10.5f, -3.5f), 1.0f);
  EXPECT_EQ(grid.width, 32);  // x cells -21 .. 10
  EXPECT_FLOAT_EQ(grid.origin_x, -21.0f);
  EXPECT_FLOAT_EQ(grid.origin_y, -4.0f);
  EXPECT_EQ(grid.height, 12);  // y cells -4 .. 7
  buildGroundGrid(c, mask, 1.0f, 120.0f, grid, 1);  // nothing left over from the calls before
  EXPECT_FLOAT_EQ(at(10.5f, -3.5f), 1.5f);
  EXPECT_FLOAT_EQ(at(30.5f, 30.5f), 9.0f);
}

// Far off on a hill, rows of ground left in the cloud (a flat strip 4.5 m by 1.8 m) with a pole
// standing at one end of them make one cluster with a car's box, height and base: its points
// above 0.3 m from the lowest are the pole's, a twentieth of them. With vehicle_min_high_fraction
// (0.3) it is no vehicle (0 = off: a car); a car's body of the same footprint is a car.
TEST(DetectObjects, GroundRowsWithAPoleAreNoCar)
{
  Cloud strip;
  addSlab(strip, 20.0f, 24.5f, -0.9f, 0.9f, 0.0f, 0.0f, 0.1f);
  addSlab(strip, 24.5f, 24.6f, 0.0f, 0.1f, 0.05f, 1.6f, 0.1f);
  const ClassifiedBox on = detectWith(strip, &ClassifierConfig::vehicle_min_high_fraction, 0.3f);
  EXPECT_GT(on.box.dimensions.x(), 4.4f);
  EXPECT_LT(on.box.high_fraction, 0.1f);
  EXPECT_FALSE(isVehicleClass(on.label));
  EXPECT_EQ(detectWith(strip, &ClassifierConfig::vehicle_min_high_fraction, 0.0f).label, kClassCar);
  Cloud car;
  addSlab(car, 20.0f, 24.5f, -0.9f, 0.9f, 0.3f, 1.5f, 0.1f);
  EXPECT_EQ(detectWith(car, &ClassifierConfig::vehicle_min_high_fraction, 0.3f).label, kClassCar);
}

// A far car seen through two rings of its body only (0.4-0.9 m above a sloped road): by its
// points it is 0.5 m tall and no car; standing on the local ground it is 0.9 m tall, a car. A
// flat patch of roof 1.4 m up (seen over an occluder) stands on the ground too but shows no
// height of its own and is no vehicle, nor is a window pillar a pedestrian; without ground near,
// heights stay the points' extent.
TEST(DetectObjects, BoxesStandOnTheLocalGround)
{
  const float gx = -1.7f + 0.05f * 30.0f;  // ground height at x = 30
  Cloud car;
  addSlab(car, 28.0f, 32.2f, 0.0f, 0.0f, gx + 0.4f, gx + 0.9f);   // side
  addSlab(car, 28.0f, 28.0f, 0.0f, 1.7f, gx + 0.4f, gx + 0.9f);   // rear
  Cloud ground;
  std::vector<uint8_t> mask;
  addSlopedGround(ground, mask, 0.0f, 50.0f, 27.5f, 33.0f, -0.5f, 2.5f);
  GroundHeightGrid grid;
  buildGroundGrid(ground, mask, 1.0f, 120.0f, grid);
  auto detect = [](const Cloud& c, const GroundHeightGrid* g, float min_points_height = 0.25f,
                   float min_high_fraction = 0.3f) {
    Clusters clusters = fixedThresholdClusters(c);
    EXPECT_EQ(clusters.size(), 1u);
    std::vector<ClassifiedBox> boxes;
    ClassifierConfig cfg;
    cfg.vehicle_min_points_height = min_points_height;
    cfg.vehicle_min_high_fraction = min_high_fraction;
    detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f, g);
    EXPECT_EQ(boxes.size(), 1u);
    return boxes.empty() ? ClassifiedBox() : boxes[0];
  };
  const ClassifiedBox by_points = detect(car, nullptr), grounded = detect(car, &grid);
  EXPECT_NEAR(by_points.box.dimensions.z(), 0.5f, 0.02f);
  EXPECT_EQ(by_points.label, kClassUnknown);
  EXPECT_EQ(grounded.label, kClassCar);
  EXPECT_NEAR(grounded.box.dimensions.z(), 0.9f, 0.06f);
  EXPECT_NEAR(grounded.box.min_z, gx, 0.06f);
  EXPECT_NEAR(grounded.box.lowest_z, gx + 0.4f, 1e-3f);
  EXPECT_NEAR(grounded.box.center.z(), gx + 0.45f, 0.03f);
  EXPECT_NEAR(grounded.box.dimensions.x(), by_points.box.dimensions.x(), 1e-4f);  // footprint unchanged

  Cloud roof;
  addSlab(roof, 29.0f, 31.4f, 0.2f, 1.4f, gx + 1.4f, gx + 1.4f);
  const ClassifiedBox patch = detect(roof, &grid);
  EXPECT_NEAR(patch.box.dimensions.z(), 1.4f, 0.06f);
  EXPECT_FALSE(isVehicleClass(patch.label));
  EXPECT_EQ(detect(roof, &grid, 0.0f, 0.0f).label, kClassCar);  // what the points-height rule prevents
  EXPECT_FALSE(isVehicleClass(detect(roof, &grid, 0.0f).label));  // and vehicle_min_high_fraction too

  // A window pillar, 0.4 m of points under the roof, stands on the ground as tall as a person:
  // no pedestrian, unless person_min_points_height is off.
  Cloud pillar;
  addSlab(pillar, 30.0f, 30.4f, 0.0f, 0.15f, gx + 1.0f, gx + 1.4f);
  for (float min_height : { 0.7f, 0.0f })
  {
    Clusters clusters = fixedThresholdClusters(pillar);
    ClassifierConfig cfg;
    cfg.person_min_points_height = min_height;
    std::vector<ClassifiedBox> boxes;
    detectObjects(pillar, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f, &grid);
    ASSERT_EQ(boxes.size(), 1u);
    EXPECT_NEAR(boxes[0].box.dimensions.z(), 1.4f, 0.06f);
    EXPECT_EQ(boxes[0].label == kClassPedestrian, min_height == 0.0f) << "person_min_points_height " << min_height;
  }

  Cloud far_car = car;  // the same car where the grid has no ground within 2 m
  for (auto& p : far_car.points)
    p.y += 40.0f;
  EXPECT_NEAR(detect(far_car, &grid).box.dimensions.z(), 0.5f, 0.02f);
}

// A tree's crown seen over parked cars from 45 m: its underside and one side, 1.9-3.2 m above a
// road whose ground is hidden for 3 m around it. By its points it is a 2.7 x 1.4 x 1.3 m car;
// the fallback search finds the ground 4 m away and makes it 3.2 m tall, and a box whose ground
// came from that search keeps only the class its points alone give: unknown. A car behind the
// same hole, its body 0.3-1.5 m up, is a car either way and stays one, standing on the ground.
TEST(DetectObjects, AFloatingCrownWithItsGroundHiddenIsNoCar)
{
  const float gx = -1.7f + 0.05f * 30.0f;  // ground height at x = 30
  Cloud ground;
  std::vector<uint8_t> mask;
  addSlopedGround(ground, mask, 0.0f, 50.0f, 26.0f, 35.0f, -4.0f, 4.0f);
  GroundHeightGrid grid;
  buildGroundGrid(ground, mask, 1.0f, 120.0f, grid);
  const auto detect = [&](const Cloud& c, float fallback) {
    Clusters clusters = fixedThresholdClusters(c);
    EXPECT_EQ(clusters.size(), 1u);
    ClassifierConfig cfg;
    cfg.ground_fallback_radius = fallback;
    std::vector<ClassifiedBox> boxes;
    detectObjects(c, clusters, cfg, 1.0f, 0.8f, boxes, 0.04f, &grid);
    EXPECT_EQ(boxes.size(), 1u);
    return boxes.empty() ? ClassifiedBox() : boxes[0];
  };
  Cloud crown;
  addSlab(crown, 29.0f, 31.7f, -0.7f, 0.7f, gx + 1.9f, gx + 1.9f);  // underside
  addSlab(crown, 29.0f, 31.7f, -0.7f, -0.7f, gx + 1.95f, gx + 3.2f);  // near side
  const ClassifiedBox own = detect(crown, 0.0f), far = detect(crown, 6.0f);
  EXPECT_NEAR(own.box.dimensions.z(), 1.3f, 0.02f);
  EXPECT_FALSE(own.box.ground_far);
  EXPECT_EQ(own.label, kClassCar);  // what the fallback search mends
  EXPECT_TRUE(far.box.ground_far);
  EXPECT_NEAR(far.box.min_z, gx, 0.2f);
  EXPECT_NEAR(far.box.dimensions.z(), 3.2f, 0.2f);
  EXPECT_EQ(far.label, kClassUnknown);

  Cloud car;
  addSlab(car, 29.0f, 33.2f, -0.85f, -0.85f, gx + 0.3f, gx + 1.5f);  // side
  addSlab(car, 29.0f, 29.0f, -0.85f, 0.85f, gx + 0.3f, gx + 1.5f);   // rear
  const ClassifiedBox car_own = detect(car, 0.0f), car_far = detect(car, 6.0f);
  EXPECT_EQ(car_own.label, kClassCar);
  EXPECT_EQ(car_far.label, kClassCar);
  EXPECT_TRUE(car_far.box.ground_far);
  EXPECT_NEAR(car_far.box.dimensions.z(), 1.5f, 0.2f);
}

// A car ahead seen end-on through sparse rings: its rear face (bumper and body, 0.6 m of points)
// and the line of its roof 0.5 m beyond, 1.7 m wide. Neither alone is an end face (too little
// height of points); joined they have a cyclist's size seen side-on, and as an end face the
// joined box becomes one car along the ray.
TEST(DetectObjects, RearFaceAndRoofLineJoinIntoAnEndFace)
{
  const float gz = -1.73f;
  Cloud c;
  addSlab(c, 20.0f, 20.0f, -0.85f, 0.85f, gz + 0.3f, gz + 0.9f);
  addSlab(c, 20.5f, 20.5f, -0.8f, 0.8f, gz + 1.3f, gz + 1.45f);
  Cloud ground;
  std::vector<uint8_t> mask;
  for (float x = 2.0f; x <= 40.0f; x += 0.25f)
    for (float y = -6.0f; y <= 6.0f; y += 0.25f)
      if (!(x > 19.5f && x < 25.0f && std::fabs(y) < 1.2f))
        ground.points.push_back(pt(x, y, gz)), mask.push_back(1);
  GroundHeightGrid grid;
  buildGroundGrid(ground, mask, 1.0f, 120.0f, grid);
  Clusters clusters = fixedThresholdClusters(c);
  ASSERT_EQ(clusters.size(), 2u);
  std::vector<ClassifiedBox> boxes;
  detectObjects(c, clusters, ClassifierConfig(), 1.0f, 0.8f, boxes, 0.04f, &grid);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassCar);
  EXPECT_NEAR(std::remainder(boxes[0].box.yaw, static_cast<float>(M_PI)), 0.0f, 0.05f);  // along the ray
  EXPECT_NEAR(boxes[0].box.dimensions.x(), 4.0f, 1e-3f);
  EXPECT_NEAR(boxes[0].box.center.x(), 20.0f + 2.0f, 0.1f);
  EXPECT_EQ(boxes[0].box.num_points, c.size());
}

TEST(DetectObjects, TwoParkedCarsStayTwo)
{
  // Two car-sized L-shapes 0.6 m apart nose to tail: both are cars already, never merged.
  Cloud c;
  addSlab(c, 0.0f, 4.4f, 0.0f, 0.0f, 0.3f, 1.4f);
  addSlab(c, 0.0f, 0.0f, 0.0f, 1.8f, 0.3f, 1.4f);
  addSlab(c, 5.0f, 9.4f, 0.0f, 0.0f, 0.3f, 1.4f);
  addSlab(c, 5.0f, 5.0f, 0.0f, 1.8f, 0.3f, 1.4f);
  Clusters clusters = fixedThresholdClusters(c);
  ASSERT_EQ(clusters.size(), 2u);
  std::vector<ClassifiedBox> boxes;
  detectObjects(c, clusters, ClassifierConfig(), 1.0f, 0.8f, boxes);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].label, kClassCar);
  EXPECT_EQ(boxes[1].label, kClassCar);
}

namespace
{
/// A person facing across the x axis at x = @p cx: a body 0.44 m wide (shoulders at 1.35 m) and
/// a head 0.16 m wide up to 1.75 m.
void addPerson(Cloud& c, float cx)
{
  addSlab(c, cx - 0.22f, cx + 0.22f, -0.1f, 0.1f, 0.0f, 1.35f);
  addSlab(c, cx - 0.08f, cx + 0.08f, -0.08f, 0.08f, 1.4f, 1.75f);
}
}  // namespace

// Three people standing 0.75 m apart (0.31 m between shoulders) are one cluster; the height
// profile's three heads cut it into three pedestrians. Not with the cut off, not a flat-topped
// slab of the same footprint (a hedge, a car's side), not a cyclist (one rider above its frame).
TEST(DetectObjects, APersonGroupIsCutBetweenHeads)
{
  Cloud group;
  for (float cx : { 0.0f, 0.75f, 1.5f })
    addPerson(group, cx);
  Clusters clusters = fixedThresholdClusters(group);
  ASSERT_EQ(clusters.size(), 1u);
  std::vector<ClassifiedBox> boxes;
  detectObjects(group, clusters, ClassifierConfig(), 1.0f, 0.8f, boxes);
  ASSERT_EQ(boxes.size(), 3u);
  std::vector<float> xs;
  for (const auto& b : boxes)
  {
    EXPECT_EQ(b.label, kClassPedestrian);
    xs.push_back(b.box.center.x());
  }
  std::sort(xs.begin(), xs.end());
  EXPECT_NEAR(xs[0], 0.0f, 0.1f);
  EXPECT_NEAR(xs[1], 0.75f, 0.1f);
  EXPECT_NEAR(xs[2], 1.5f, 0.1f);
  std::size_t points = 0;
  for (const auto& k : clusters)
    points += k.size();
  EXPECT_EQ(points, group.size());  // every point in one of the parts

  ClassifierConfig off;
  off.person_group_min_dip = 0.0f;
  clusters = fixedThresholdClusters(group);
  detectObjects(group, clusters, off, 1.0f, 0.8f, boxes);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NE(boxes[0].label, kClassPedestrian);

  Cloud flat;
  addSlab(flat, -0.22f, 1.72f, -0.1f, 0.1f, 0.0f, 1.6f);
  clusters = fixedThresholdClusters(flat);
  detectObjects(flat, clusters, ClassifierConfig(), 1.0f, 0.8f, boxes);
  EXPECT_EQ(boxes.size(), 1u);

  Cloud cyclist;
  addSlab(cyclist, -0.85f, 0.85f, -0.03f, 0.03f, 0.0f, 0.9f);  // wheels and frame
  addSlab(cyclist, -0.2f, 0.2f, -0.15f, 0.15f, 0.9f, 1.45f);    // rider
  addSlab(cyclist, -0.08f, 0.08f, -0.08f, 0.08f, 1.5f, 1.75f);  // head
  clusters = fixedThresholdClusters(cyclist);
  detectObjects(cyclist, clusters, ClassifierConfig(), 1.0f, 0.8f, boxes);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].label, kClassCyclist);
}

// ---- map_server-style map file ------------------------------------------------------------
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>

TEST(MapFile, LoadsYamlAndPgmAsMapServerDoes)
{
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lt_map_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // 4 x 3 image: top row white (free), middle row black (occupied), bottom row mid-grey (unknown)
  // except its first pixel, which is white.
  cv::Mat img(3, 4, CV_8UC1);
  img.row(0).setTo(254);
  img.row(1).setTo(0);
  img.row(2).setTo(128);
  img.at<uint8_t>(2, 0) = 255;
  ASSERT_TRUE(cv::imwrite((dir / "map.pgm").string(), img));
  {
    std::ofstream y(dir / "map.yaml");
    y << "image: map.pgm\nresolution: 0.5\norigin: [10.0, -2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
         "free_thresh: 0.196\n";
  }
  MapFile map;
  std::string error;
  ASSERT_TRUE(loadMapFile((dir / "map.yaml").string(), map, error)) << error;
  EXPECT_EQ(map.width, 4u);
  EXPECT_EQ(map.height, 3u);
  EXPECT_FLOAT_EQ(map.resolution, 0.5f);
  // Grid row 0 is the image's bottom row.
  const std::vector<int8_t> expected = { 0, -1, -1, -1, 100, 100, 100, 100, 0, 0, 0, 0 };
  EXPECT_EQ(map.cells, expected);
  DrivableArea area;
  ASSERT_TRUE(area.set(map.width, map.height, map.resolution, map.origin, map.cells, 0.0f, 50, error));
  EXPECT_TRUE(area.drivable(10.1, -1.9));   // bottom-left free pixel
  EXPECT_FALSE(area.drivable(10.6, -1.9));  // unknown
  EXPECT_FALSE(area.drivable(10.1, -1.4));  // occupied
  EXPECT_TRUE(area.drivable(11.9, -0.6));   // top row, free
  EXPECT_FALSE(area.drivable(9.9, -1.9));   // outside the map

  // negate: 1 turns black into free; a missing image and a missing key are errors.
  {
    std::ofstream y(dir / "neg.yaml");
    y << "image: map.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  ASSERT_TRUE(loadMapFile((dir / "neg.yaml").string(), map, error)) << error;
  EXPECT_EQ(map.cells[4], 0);
  EXPECT_EQ(map.cells[8], 100);
  {
    std::ofstream y(dir / "bad.yaml");
    y << "image: nothere.pgm\nresolution: 0.5\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  EXPECT_FALSE(loadMapFile((dir / "bad.yaml").string(), map, error));
  EXPECT_NE(error.find("nothere.pgm"), std::string::npos);
  {
    std::ofstream y(dir / "nokey.yaml");
    y << "image: map.pgm\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  EXPECT_FALSE(loadMapFile((dir / "nokey.yaml").string(), map, error));
  EXPECT_NE(error.find("resolution"), std::string::npos);
  fs::remove_all(dir);
}

TEST(DetectObjects, AHedgeCutByAPostsShadowIsOneLine)
{
  // A hedge's face 7.6 m to the side, 10 to 40 m along, 1.4 m tall, behind a post 0.3 m across:
  // the hedge's points on the post's bearings are hidden.
  const auto scene = [](float post_x, float post_y, std::size_t* hidden) {
    Cloud c;
    addSlab(c, post_x - 0.15f, post_x + 0.15f, post_y - 0.15f, post_y - 0.15f, 0.0f, 2.5f);
    addSlab(c, post_x - 0.15f, post_x - 0.15f, post_y - 0.15f, post_y + 0.15f, 0.0f, 2.5f);
    float lo = 10.0f, hi = -10.0f;
    for (const auto& p : c.points)
      lo = std::min(lo, std::atan2(p.y, p.x)), hi = std::max(hi, std::atan2(p.y, p.x));
    Cloud hedge;
    addSlab(hedge, 10.0f, 40.0f, 7.6f, 7.6f, 0.0f, 1.4f);
    *hidden = 0;
    for (const auto& p : hedge.points)
    {
      const float b = std::atan2(p.y, p.x);
      if (b >= lo && b <= hi)
        ++*hidden;
      else
        c.points.push_back(p);
    }
    return c;
  };
  const auto unknownLengths = [](const std::vector<ClassifiedBox>& boxes) {
    std::vector<float> l;
    for (const auto& b : boxes)
      if (b.label == kClassUnknown && b.box.dimensions.x() > 3.0f)
        l.push_back(b.box.dimensions.x());
    std::sort(l.begin(), l.end());
    return l;
  };
  // The post 4 m to the side, 15 m along: its shadow is 27.2 to 29.9 m along the hedge, a gap
  // wider than the merge gap.
  std::size_t hidden = 0;
  const Cloud c = scene(15.0f, 4.0f, &hidden);
  ASSERT_GT(hidden, 1000u);
  ClassifierConfig cfg, off;
  off.line_join_max_gap = 0.0f;
  ASSERT_EQ(fixedThresholdClusters(c).size(), 3u);
  auto boxes = joinedBoxes(c, cfg);
  ASSERT_EQ(boxes.size(), 2u);  // the post and one hedge
  ASSERT_EQ(unknownLengths(boxes).size(), 1u);
  EXPECT_NEAR(unknownLengths(boxes)[0], 30.0f, 0.1f);
  EXPECT_EQ(joinedBoxes(c, off).size(), 3u);
  // A tuft of the hedge seen inside the shadow, 25 points alone 0.8 m from the nearer piece,
  // joins the hedge too (absorbSlivers: it lies on the line's box), but not without the line
  // (the far boxes' absorption off too: 28 m out, the hedge's piece would take it as a sliver).
  Cloud tufted = c;
  addSlab(tufted, 28.0f, 28.2f, 7.6f, 7.6f, 1.0f, 1.2f);
  ASSERT_EQ(fixedThresholdClusters(tufted).size(), 4u);
  EXPECT_EQ(joinedBoxes(tufted, cfg).size(), 2u);
  ClassifierConfig no_far = off;
  no_far.absorb_far_min_range = 0.0f;
  EXPECT_EQ(joinedBoxes(tufted, no_far).size(), 4u);
  EXPECT_EQ(joinedBoxes(tufted, off).size(), 3u);
  // The same two pieces with nothing in front of the gap: it is seen to be empty, they stay two.
  Cloud bare;
  for (const auto& p : c.points)
    if (p.y > 5.0f)
      bare.points.push_back(p);
  EXPECT_EQ(unknownLengths(joinedBoxes(bare, cfg)).size(), 2u);
  // A post 0.8 m in front of the hedge (less than kLineOccluderOffset off its line, as the
  // cars of a parked row are off theirs) casts a shadow that says nothing: two pieces.
  const Cloud close = scene(25.4f, 6.8f, &hidden);
  ASSERT_GT(hidden, 200u);
  ASSERT_EQ(fixedThresholdClusters(close).size(), 3u);
  EXPECT_EQ(unknownLengths(joinedBoxes(close, cfg)).size(), 2u);
  // A wall 3.5 m long, 4 m to the side, hides 6.6 m of the hedge (26.6 to 33.2 m along): pieces
  // of 16.6 and 6.8 m whose centres lie 18 m apart, though their gap is within
  // line_join_max_gap, join (the pairs too far apart for any join are skipped first).
  {
    Cloud wide;
    addSlab(wide, 14.0f, 17.5f, 4.0f, 4.0f, 0.0f, 2.5f);
    Cloud hedge;
    addSlab(hedge, 10.0f, 40.0f, 7.6f, 7.6f, 0.0f, 1.4f);
    const float lo = std::atan2(4.0f, 17.5f), hi = std::atan2(4.0f, 14.0f);
    for (const auto& p : hedge.points)
      if (std::atan2(p.y, p.x) < lo || std::atan2(p.y, p.x) > hi)
        wide.points.push_back(p);
    ASSERT_EQ(fixedThresholdClusters(wide).size(), 3u);
    const std::vector<float> lengths = unknownLengths(joinedBoxes(wide, cfg));
    ASSERT_EQ(lengths.size(), 2u);  // the wall and one hedge
    EXPECT_NEAR(lengths[1], 30.0f, 0.1f);
    EXPECT_EQ(unknownLengths(joinedBoxes(wide, off)).size(), 3u);
  }
}

namespace
{
/// The points of @p scene outside the bearings of @p occluder's points (its shadow, as seen
/// from the origin), appended to @p out.
void addOutsideShadow(const Cloud& occluder, const Cloud& scene, Cloud& out)
{
  float lo = 10.0f, hi = -10.0f;
  for (const auto& p : occluder.points)
    lo = std::min(lo, std::atan2(p.y, p.x)), hi = std::max(hi, std::atan2(p.y, p.x));
  for (const auto& p : scene.points)
  {
    const float b = std::atan2(p.y, p.x);
    if (b < lo || b > hi)
      out.points.push_back(p);
  }
}

/// The points of @p hedge not hidden behind a post 4 m to the side and 15 m along (0.3 m across,
/// 2.5 m tall; two faces seen), with the post's own points when @p post.
Cloud behindAPost(const Cloud& hedge, bool post)
{
  Cloud c, post_points;
  addSlab(post_points, 14.85f, 15.15f, 3.85f, 3.85f, 0.0f, 2.5f);
  addSlab(post_points, 14.85f, 14.85f, 3.85f, 4.15f, 0.0f, 2.5f);
  if (post)
    c = post_points;
  addOutsideShadow(post_points, hedge, c);
  return c;
}

/// The longest side among @p boxes.
float longestBox(const std::vector<ClassifiedBox>& boxes)
{
  float l = 0.0f;
  for (const auto& b : boxes)
    l = std::max(l, b.box.dimensions.x());
  return l;
}
}  // namespace

TEST(DetectObjects, AHedgesEndSeenPastAShadowJoinsItsLine)
{
  // A hedge's face 7.6 m to the side, 10 to 30.6 m along, 1.4 m tall, behind a post 4 m to the
  // side and 15 m along: the post's shadow hides it from 27.2 to 29.9 m, so what is seen past
  // the shadow is a 0.7 m stub, too short for a line piece (ClassifierConfig::line_join_stubs).
  const auto scene = [](bool post, float stub_offset = 0.0f) {
    Cloud hedge;
    addSlab(hedge, 10.0f, 30.6f, 7.6f, 7.6f, 0.0f, 1.4f);
    for (auto& p : hedge.points)
      if (p.x > 29.0f)
        p.y += stub_offset;
    return behindAPost(hedge, post);
  };
  ClassifierConfig cfg, off;
  off.line_join_stubs = false;
  const Cloud c = scene(true);
  ASSERT_EQ(fixedThresholdClusters(c).size(), 3u);  // the post, the hedge up to its shadow, the stub
  auto boxes = joinedBoxes(c, cfg);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NEAR(longestBox(boxes), 20.6f, 0.1f);
  // Without stubs the line join leaves the end alone.
  boxes = joinedBoxes(c, off);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_NEAR(longestBox(boxes), 17.2f, 0.1f);
  // The same gap with nothing in front of it is seen to be empty: the stub stays apart.
  const Cloud bare = scene(false);
  ASSERT_EQ(fixedThresholdClusters(bare).size(), 2u);
  EXPECT_EQ(joinedBoxes(bare, cfg).size(), 2u);
  // The stub 0.6 m off the line's axis (farther than kLineMaxOffset, 0.5 m) but 15 m along it
  // from the line's centre, where a fitted axis 3 deg off is 0.75 m off: it still joins.
  const Cloud off_axis = scene(true, 0.6f);
  ASSERT_EQ(fixedThresholdClusters(off_axis).size(), 3u);
  EXPECT_EQ(joinedBoxes(off_axis, cfg).size(), 2u);
}

TEST(DetectObjects, AHedgesEndDownAClimbSeenPastAShadowJoinsItsLine)
{
  // The scene of AHedgesEndSeenPastAShadowJoinsItsLine on ground falling 15 % along the hedge
  // (the hedge 1.4 m tall all along): the long piece's top is its uphill end's, 3.0 m above the
  // stub's, more than the tops' step allowed between the boxes' centres. The tops of the ends
  // either side of the shadow are within it: one line. A kerb-high stub there stays apart.
  const auto scene = [](float stub_height) {
    Cloud hedge;
    for (float x = 10.0f; x <= 30.6f + 1e-4f; x += 0.05f)
    {
      const float ground = 0.15f * (30.6f - x);
      addSlab(hedge, x, x, 7.6f, 7.6f, ground, ground + (x > 29.0f ? stub_height : 1.4f));
    }
    return behindAPost(hedge, true);
  };
  ClassifierConfig cfg;
  const Cloud c = scene(1.4f);
  ASSERT_EQ(fixedThresholdClusters(c).size(), 3u);  // the post, the hedge up to its shadow, the stub
  {
    ClassifierConfig off = cfg;
    off.line_join_max_gap = 0.0f;
    const auto apart = joinedBoxes(c, off);
    ASSERT_EQ(apart.size(), 3u);
    const auto line = std::max_element(apart.begin(), apart.end(), [](const ClassifiedBox& a, const ClassifiedBox& b) {
      return a.box.dimensions.x() < b.box.dimensions.x();
    });
    const ClassifiedBox* stub = nullptr;
    for (const auto& b : apart)
      if (b.box.center.x() > 29.0f)
        stub = &b;
    ASSERT_TRUE(stub);
    const float step = line->box.top() - stub->box.top();
    const float centres = (line->box.center.head<2>() - stub->box.center.head<2>()).norm();
    EXPECT_GT(step, 0.4f + 0.15f * centres);  // the boxes' tops alone keep them apart
  }
  auto boxes = joinedBoxes(c, cfg);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NEAR(longestBox(boxes), 20.6f, 0.1f);
  const Cloud kerb = scene(0.3f);
  ASSERT_EQ(fixedThresholdClusters(kerb).size(), 3u);
  EXPECT_EQ(joinedBoxes(kerb, cfg).size(), 3u);
}

TEST(DetectObjects, AWideHedgesEndSeenPastAShadowJoinsItsLine)
{
  // The scene of AHedgesEndSeenPastAShadowJoinsItsLine, but the hedge's piece up to the post's
  // shadow is 1.8 m deep (its top seen from 10 m to 27 m along), wider than line_join_max_width:
  // on a slope the ground points at a hedge's foot tilt its box as wide. A piece of no class
  // longer than the largest car is a line piece up to line_join_long_max_width wide.
  Cloud hedge;
  addSlab(hedge, 10.0f, 30.6f, 7.6f, 7.6f, 0.0f, 1.4f);
  addSlab(hedge, 10.0f, 27.0f, 7.6f, 9.4f, 1.4f, 1.4f, 0.1f);
  ClassifierConfig cfg, off;
  off.line_join_long_max_width = 0.0f;  // no wider than line_join_max_width
  const Cloud c = behindAPost(hedge, true);
  ASSERT_EQ(fixedThresholdClusters(c).size(), 3u);  // the post, the wide piece, the stub
  auto boxes = joinedBoxes(c, off);
  ASSERT_EQ(boxes.size(), 3u);
  float widest = 0.0f;
  for (const auto& b : boxes)
    widest = std::max(widest, b.box.dimensions.y());
  ASSERT_GT(widest, cfg.line_join_max_width);
  boxes = joinedBoxes(c, cfg);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NEAR(longestBox(boxes), 20.6f, 0.1f);
}

namespace
{
/// A vehicle 7 m to the side, 20 to 24.4 m along, 1.8 m wide: its side facing the sensor (up to
/// @p side_top), its end face at 20 m (up to @p end_top), its roof seen over its rear half; a
/// post 15 m along, nearer the sensor, hides the side from 21.1 to 22.2 m. The vehicle's points
/// outside the post's shadow into @p seen; returns them with the post's.
Cloud carBehindAPost(float side_top, float end_top, Cloud& seen)
{
  Cloud car, post;
  addSlab(car, 20.0f, 24.4f, 7.0f, 7.0f, 0.2f, side_top);
  addSlab(car, 20.0f, 20.0f, 7.05f, 8.8f, 0.2f, end_top);
  addSlab(car, 22.2f, 24.4f, 7.05f, 8.8f, side_top, side_top);
  addSlab(post, 14.85f, 14.85f, 4.73f, 4.93f, 0.0f, 2.5f);
  addSlab(post, 14.85f, 15.0f, 4.73f, 4.73f, 0.0f, 2.5f);
  seen.points.clear();
  addOutsideShadow(post, car, seen);
  Cloud c = post;
  c.points.insert(c.points.end(), seen.points.begin(), seen.points.end());
  return c;
}
}  // namespace

TEST(DetectObjects, ACarsEndCutOffByAPostsShadowJoinsTheCar)
{
  // carBehindAPost: the end face and 1.1 m of side are a cyclist's size (too deep for an end
  // face), the rest a car's box; the gap between them lies in the post's shadow.
  Cloud seen;
  const Cloud c = carBehindAPost(1.5f, 1.5f, seen);
  ASSERT_EQ(fixedThresholdClusters(c).size(), 3u);  // the post, the end, the rest of the car
  ClassifierConfig cfg, off;
  off.hidden_end_max_gap = 0.0f;
  const auto count = [](const std::vector<ClassifiedBox>& boxes, uint8_t label) {
    return std::count_if(boxes.begin(), boxes.end(), [&](const ClassifiedBox& b) { return b.label == label; });
  };
  auto boxes = joinedBoxes(c, off);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(count(boxes, kClassCyclist), 1);
  EXPECT_EQ(count(boxes, kClassCar), 1);
  boxes = joinedBoxes(c, cfg);
  ASSERT_EQ(boxes.size(), 2u);
  ASSERT_EQ(count(boxes, kClassCar), 1);
  EXPECT_NEAR(longestBox(boxes), 4.4f, 0.1f);
  // The same two pieces with nothing in front of the gap (a cyclist 1 m past a car's end,
  // seen to be apart): they stay two.
  ASSERT_EQ(fixedThresholdClusters(seen).size(), 2u);
  boxes = joinedBoxes(seen, cfg);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(count(boxes, kClassCyclist), 1);
  // A piece beside the car's side rather than beyond its end (a cyclist riding past) is no end.
  Cloud beside = c;
  for (auto& p : beside.points)
    if (p.x < 21.15f && p.y > 6.0f)
      p.x += 2.0f, p.y -= 2.5f;
  ASSERT_EQ(fixedThresholdClusters(beside).size(), 3u);
  EXPECT_EQ(joinedBoxes(beside, cfg).size(), 3u);
  // A piece half a metre taller than the car (a person walking past its end) is no end of it; a
  // lower one of no class (the bonnet, 0.9 m high) is.
  const Cloud taller = carBehindAPost(1.5f, 2.0f, seen);
  ASSERT_EQ(fixedThresholdClusters(taller).size(), 3u);
  EXPECT_EQ(joinedBoxes(taller, cfg).size(), 3u);
  Cloud bonnet;
  for (const auto& p : c.points)
    if (!(p.x < 21.15f && p.y > 6.0f && p.z > 0.9f))
      bonnet.points.push_back(p);
  ASSERT_EQ(fixedThresholdClusters(bonnet).size(), 3u);
  EXPECT_EQ(joinedBoxes(bonnet, off).size(), 3u);
  boxes = joinedBoxes(bonnet, cfg);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NEAR(longestBox(boxes), 4.4f, 0.1f);
}

TEST(DetectObjects, AVansEndCutOffByAPostsShadowJoinsIt)
{
  // carBehindAPost as a van: its side 2.05 m tall (a car's box), its end face 2.2 m. Joined, it
  // is taller than a car and, 1.8 m wide, narrower than a truck: within the vehicle envelope
  // it keeps the car's class.
  Cloud seen;
  const Cloud c = carBehindAPost(2.25f, 2.4f, seen);
  ASSERT_EQ(fixedThresholdClusters(c).size(), 3u);
  ClassifierConfig cfg;
  const auto boxes = joinedBoxes(c, cfg);
  ASSERT_EQ(boxes.size(), 2u);
  const auto van = std::max_element(boxes.begin(), boxes.end(), [](const ClassifiedBox& a, const ClassifiedBox& b) {
    return a.box.dimensions.x() < b.box.dimensions.x();
  });
  EXPECT_EQ(van->label, kClassCar);
  EXPECT_NEAR(van->box.dimensions.x(), 4.4f, 0.1f);
  EXPECT_GT(van->box.dimensions.z(), cfg.car.max_height);
  EXPECT_LT(van->box.dimensions.y(), cfg.truck.min_width);
}

#include <sys/resource.h>

namespace
{
long minorFaults()
{
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

/// Minor page faults of one sweep-like cycle: three 8 MB blocks allocated, written and freed
/// together (a stage's input, mask and output clouds).
long faultsOfOneCycle()
{
  const long before = minorFaults();
  {
    std::vector<std::vector<char>> blocks;
    for (int k = 0; k < 3; ++k)
      blocks.emplace_back(8u << 20, static_cast<char>(k + 1));
    volatile char sink = 0;
    for (const auto& b : blocks)
      sink = sink + b[b.size() / 2];
  }
  return minorFaults() - before;
}
}  // namespace

TEST(MemoryTuning, FreedSweepBuffersAreReusedWithoutFaults)
{
  // 24 MB is about 6000 pages of 4 kB. With glibc's defaults such a cycle faults its pages in
  // again and again, 6100 faults each (its trim threshold follows the largest block, 16 MB
  // here); once freed memory is retained, the cycles after the heap's growth reuse its pages.
  std::string what;
#if defined(__GLIBC__)
  ASSERT_TRUE(retainFreedMemory(&what)) << what;
  EXPECT_NE(what.find("M_TRIM_THRESHOLD"), std::string::npos);
  faultsOfOneCycle();  // the heap grows to its peak in the first cycles
  faultsOfOneCycle();
  long worst = 0;
  for (int k = 0; k < 5; ++k)
    worst = std::max(worst, faultsOfOneCycle());
  EXPECT_LT(worst, 300) << "page faults per 24 MB cycle once the heap has grown";
  EXPECT_TRUE(retainFreedMemory());  // idempotent
#else
  EXPECT_FALSE(retainFreedMemory(&what));
#endif
}
