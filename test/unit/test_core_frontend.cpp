// Core front-end algorithms without ROS: pre-filter, plane RANSAC ground removal, clustering
// (against brute-force single linkage) and oriented box fitting.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>

#include "lidar_tracking/core/box_fitting.h"
#include "lidar_tracking/core/clustering.h"
#include "lidar_tracking/core/drivable_area.h"
#include "lidar_tracking/core/ground_segmentation.h"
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
  Cloud out;
  prefilter(in, cfg, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out.points[0].x, 5.0f);
  EXPECT_FLOAT_EQ(out.points[1].x, 10.0f);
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
  std::vector<uint8_t> mask;
  segmentGround(cloud, GroundConfig(), mask);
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

TEST(EuclideanGridClustering, MatchesBruteForceOnRandomClouds)
{
  for (uint32_t seed = 0; seed < 10; ++seed)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-5.0f, 5.0f);
    Cloud c;
    for (int i = 0; i < 400; ++i)
      c.points.push_back(pt(u(rng), u(rng), 0.3f * u(rng)));
    ClusterConfig cfg;
    cfg.tolerance = 0.6f;
    cfg.min_points = 1;
    Clusters clusters;
    cluster(c, cfg, clusters);
    const std::vector<int> ref = bruteForceLabels(c, cfg.tolerance);
    std::vector<int> got(c.size(), -1);
    for (std::size_t k = 0; k < clusters.size(); ++k)
      for (int i : clusters[k])
        got[i] = static_cast<int>(k);
    // Equal up to relabelling: a bijection between the two labelings.
    std::map<int, int> a2b, b2a;
    for (std::size_t i = 0; i < c.size(); ++i)
    {
      ASSERT_GE(got[i], 0);
      auto ia = a2b.emplace(ref[i], got[i]);
      auto ib = b2a.emplace(got[i], ref[i]);
      ASSERT_EQ(ia.first->second, got[i]) << "seed " << seed;
      ASSERT_EQ(ib.first->second, ref[i]) << "seed " << seed;
    }
  }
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
