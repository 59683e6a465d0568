// Exact DBSCAN (dbscanLabels and cluster() with ClusterMethod::Dbscan) against a brute-force
// O(n^2) reference written here with the same rules (border point -> cluster of its
// lowest-index core neighbour, clusters numbered by smallest point index).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "lidar_tracking/bench/sweep_io.h"
#include "lidar_tracking/core/clustering.h"

using namespace lidar_tracking;

namespace
{
PointXYZIRL makePoint(float x, float y, float z)
{
  PointXYZIRL p;
  p.x = x;
  p.y = y;
  p.z = z;
  p.intensity = 0.0f;
  p.label = 0;
  p.ring = kRingUnknown;
  return p;
}

Cloud cloudOf(const std::vector<std::array<float, 3>>& xyz)
{
  Cloud c;
  for (const auto& p : xyz)
    c.points.push_back(makePoint(p[0], p[1], p[2]));
  c.width = c.points.size();
  c.height = 1;
  return c;
}

bool finitePoint(const PointXYZIRL& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// Same float expression as the library, so "distance <= eps" is decided identically.
bool within(const PointXYZIRL& a, const PointXYZIRL& b, float r2)
{
  const float dx = a.x - b.x;
  const float dy = a.y - b.y;
  const float dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz <= r2;
}

/// Brute-force reference: explicit neighbour lists, BFS over core points.
std::vector<int> bruteDbscan(const Cloud& cloud, float eps, int min_points)
{
  const int n = static_cast<int>(cloud.points.size());
  const float r2 = eps * eps;
  std::vector<std::vector<int>> nbrs(n);
  for (int i = 0; i < n; ++i)
  {
    if (!finitePoint(cloud.points[i]))
      continue;
    for (int j = 0; j < n; ++j)
      if (finitePoint(cloud.points[j]) && within(cloud.points[i], cloud.points[j], r2))
        nbrs[i].push_back(j);  // ascending j, i itself included
  }
  std::vector<bool> core(n, false);
  for (int i = 0; i < n; ++i)
    core[i] = finitePoint(cloud.points[i]) && static_cast<int>(nbrs[i].size()) >= std::max(min_points, 1);

  // Components of core points (component id = arbitrary, renumbered below).
  std::vector<int> comp(n, -1);
  int comps = 0;
  for (int i = 0; i < n; ++i)
  {
    if (!core[i] || comp[i] >= 0)
      continue;
    std::vector<int> queue{ i };
    comp[i] = comps;
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (int j : nbrs[queue[q]])
        if (core[j] && comp[j] < 0)
        {
          comp[j] = comps;
          queue.push_back(j);
        }
    ++comps;
  }
  std::vector<int> raw(n, -1);
  for (int i = 0; i < n; ++i)
  {
    if (core[i])
      raw[i] = comp[i];
    else
      for (int j : nbrs[i])  // ascending: first core hit is the lowest-index core neighbour
        if (core[j])
        {
          raw[i] = comp[j];
          break;
        }
  }
  std::vector<int> renum(comps, -1);
  std::vector<int> labels(n, kDbscanNoise);
  int next = 0;
  for (int i = 0; i < n; ++i)
  {
    if (raw[i] < 0)
      continue;
    if (renum[raw[i]] < 0)
      renum[raw[i]] = next++;
    labels[i] = renum[raw[i]];
  }
  return labels;
}

/// True when @p a and @p b are the same partition (noise kept as noise) under some relabelling.
bool samePartition(const std::vector<int>& a, const std::vector<int>& b)
{
  if (a.size() != b.size())
    return false;
  std::map<int, int> ab, ba;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    if ((a[i] == kDbscanNoise) != (b[i] == kDbscanNoise))
      return false;
    if (a[i] == kDbscanNoise)
      continue;
    auto ia = ab.emplace(a[i], b[i]).first;
    auto ib = ba.emplace(b[i], a[i]).first;
    if (ia->second != b[i] || ib->second != a[i])
      return false;
  }
  return true;
}

Cloud uniformBox(unsigned seed, int n, float sx, float sy, float sz)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(0.0f, sx), uy(0.0f, sy), uz(0.0f, sz);
  Cloud c;
  for (int i = 0; i < n; ++i)
  {
    const float x = ux(rng), y = uy(rng), z = uz(rng);
    c.points.push_back(makePoint(x, y, z));
  }
  c.width = c.points.size();
  c.height = 1;
  return c;
}

Cloud blobsWithNoise(unsigned seed, int blobs, int per_blob, int noise)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> centre(-15.0f, 15.0f), zc(0.0f, 2.0f), sigma(0.2f, 0.8f);
  Cloud c;
  for (int b = 0; b < blobs; ++b)
  {
    const float cx = centre(rng), cy = centre(rng), cz = zc(rng), s = sigma(rng);
    std::normal_distribution<float> g(0.0f, s);
    for (int k = 0; k < per_blob; ++k)
    {
      const float x = cx + g(rng), y = cy + g(rng), z = cz + 0.5f * g(rng);
      c.points.push_back(makePoint(x, y, z));
    }
  }
  std::uniform_real_distribution<float> u(-18.0f, 18.0f), uz(-0.5f, 3.0f);
  for (int k = 0; k < noise; ++k)
  {
    const float x = u(rng), y = u(rng), z = uz(rng);
    c.points.push_back(makePoint(x, y, z));
  }
  std::shuffle(c.points.begin(), c.points.end(), rng);  // blobs interleaved in index order
  c.width = c.points.size();
  c.height = 1;
  return c;
}

/// Coordinates on a 0.25 m lattice: many ties at split values, exact-eps distances, duplicates.
Cloud quantized(unsigned seed, int n)
{
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 16), uz(0, 4);
  Cloud c;
  for (int i = 0; i < n; ++i)
  {
    const int x = u(rng), y = u(rng), z = uz(rng);
    c.points.push_back(makePoint(0.25f * x, 0.25f * y, 0.25f * z));
  }
  c.width = c.points.size();
  c.height = 1;
  return c;
}

void expectMatchesBrute(const Cloud& cloud, float eps, int min_points, const std::string& what)
{
  std::vector<int> labels;
  dbscanLabels(cloud, eps, min_points, labels);
  const std::vector<int> ref = bruteDbscan(cloud, eps, min_points);
  ASSERT_EQ(labels.size(), cloud.points.size()) << what;
  EXPECT_EQ(labels, ref) << what << " eps=" << eps << " min_points=" << min_points;
  EXPECT_TRUE(samePartition(labels, ref)) << what << " eps=" << eps << " min_points=" << min_points;
}
}  // namespace

TEST(Dbscan, MatchesBruteForceOnUniformBoxes)
{
  for (unsigned seed : { 1u, 2u, 3u, 4u })
  {
    const Cloud cloud = uniformBox(seed, 1500, 12.0f, 12.0f, 2.0f);
    for (float eps : { 0.3f, 0.6f, 1.0f })
      for (int mp : { 1, 3, 5, 12, 40 })
        expectMatchesBrute(cloud, eps, mp, "uniform seed " + std::to_string(seed));
  }
}

TEST(Dbscan, MatchesBruteForceOnGaussianBlobsWithNoise)
{
  for (unsigned seed : { 11u, 12u, 13u, 14u })
  {
    const Cloud cloud = blobsWithNoise(seed, 8, 200, 400);
    for (float eps : { 0.25f, 0.5f, 0.9f })
      for (int mp : { 1, 2, 5, 10, 60 })
        expectMatchesBrute(cloud, eps, mp, "blobs seed " + std::to_string(seed));
  }
}

TEST(Dbscan, MatchesBruteForceOnLatticeWithTiesAndDuplicates)
{
  for (unsigned seed : { 21u, 22u, 23u })
  {
    const Cloud cloud = quantized(seed, 1200);
    for (float eps : { 0.25f, 0.5f, 0.75f })  // exactly representable: lattice distances hit eps
      for (int mp : { 1, 4, 8, 30 })
        expectMatchesBrute(cloud, eps, mp, "lattice seed " + std::to_string(seed));
  }
}

TEST(Dbscan, LabelsAreNonNegativeAndDenseInOrderOfFirstIndex)
{
  const Cloud cloud = blobsWithNoise(5, 6, 150, 300);
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 5, labels);
  int next = 0;
  for (int l : labels)
  {
    if (l == kDbscanNoise)
      continue;
    ASSERT_GE(l, 0);
    ASSERT_LE(l, next);  // a new cluster label appears only as the next number
    if (l == next)
      ++next;
  }
  EXPECT_GT(next, 1);
}

TEST(Dbscan, ChainOfCorePointsIsOneCluster)
{
  // Spacing 0.4, eps 0.5: interior points have 3 neighbours (self included), ends have 2.
  std::vector<std::array<float, 3>> xyz;
  for (int k = 0; k < 20; ++k)
    xyz.push_back({ 0.4f * k, 0.0f, 0.0f });
  const Cloud cloud = cloudOf(xyz);
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 3, labels);  // interior core, both ends border of the same chain
  EXPECT_EQ(labels, std::vector<int>(20, 0));
  dbscanLabels(cloud, 0.5f, 4, labels);  // nothing core
  EXPECT_EQ(labels, std::vector<int>(20, kDbscanNoise));
  dbscanLabels(cloud, 0.3f, 2, labels);  // spacing above eps: all alone, all noise
  EXPECT_EQ(labels, std::vector<int>(20, kDbscanNoise));
}

TEST(Dbscan, BorderPointGoesToTheClusterOfItsLowestIndexCoreNeighbour)
{
  // eps 0.5, min_points 4. Left cluster L at x -0.45..-0.75, right cluster R at 0.45..0.75,
  // X at 0 reaches only the two innermost points (3 neighbours with itself: border, not core).
  // R has the smaller first index (0), so R is cluster 0 and L cluster 1; but X's lowest-index
  // core neighbour is L's index 3 (R's inner point is index 7), so X belongs to L.
  const Cloud cloud = cloudOf({ { 0.75f, 0, 0 },    // 0 R
                                { -0.75f, 0, 0 },   // 1 L
                                { -0.65f, 0, 0 },   // 2 L
                                { -0.45f, 0, 0 },   // 3 L, X's neighbour
                                { -0.55f, 0, 0 },   // 4 L
                                { 0.65f, 0, 0 },    // 5 R
                                { 0.55f, 0, 0 },    // 6 R
                                { 0.45f, 0, 0 },    // 7 R, X's neighbour
                                { 0.0f, 0, 0 } });  // 8 X
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 4, labels);
  EXPECT_EQ(labels, (std::vector<int>{ 0, 1, 1, 1, 1, 0, 0, 0, 1 }));
  EXPECT_EQ(labels, bruteDbscan(cloud, 0.5f, 4));

  // Swap the roles: R's inner point gets the lower index, X follows it.
  const Cloud swapped = cloudOf({ { 0.75f, 0, 0 }, { -0.75f, 0, 0 }, { -0.65f, 0, 0 }, { 0.45f, 0, 0 },
                                  { -0.55f, 0, 0 }, { 0.65f, 0, 0 }, { 0.55f, 0, 0 }, { -0.45f, 0, 0 },
                                  { 0.0f, 0, 0 } });
  dbscanLabels(swapped, 0.5f, 4, labels);
  EXPECT_EQ(labels, (std::vector<int>{ 0, 1, 1, 0, 1, 0, 0, 1, 0 }));
}

TEST(Dbscan, BorderPointWithTheSmallestIndexNumbersItsCluster)
{
  // Index 0 is a border point of the cluster whose core points come last: that cluster is 0.
  const Cloud cloud = cloudOf({ { 0.9f, 0, 0 },                                       // 0 border of A
                                { 10.0f, 0, 0 }, { 10.1f, 0, 0 }, { 10.2f, 0, 0 },   // B
                                { 0.0f, 0, 0 }, { 0.1f, 0, 0 }, { 0.5f, 0, 0 } });    // A
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 3, labels);
  EXPECT_EQ(labels, (std::vector<int>{ 0, 1, 1, 1, 0, 0, 0 }));
}

TEST(Dbscan, IsolatedPointIsNoise)
{
  const Cloud cloud = cloudOf({ { 0, 0, 0 }, { 0.1f, 0, 0 }, { 0, 0.1f, 0 }, { 50.0f, 50.0f, 1.0f }, { 0.1f, 0.1f, 0 } });
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 3, labels);
  EXPECT_EQ(labels, (std::vector<int>{ 0, 0, 0, kDbscanNoise, 0 }));
}

TEST(Dbscan, PointsExactlyAtEpsAreNeighbours)
{
  // 0.5 and 0.25 are exact in float: |0.5 - 0|^2 == 0.25 == eps^2.
  const Cloud cloud = cloudOf({ { 0.0f, 0, 0 }, { 0.5f, 0, 0 }, { 1.0f, 0, 0 } });
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 2, labels);
  EXPECT_EQ(labels, (std::vector<int>{ 0, 0, 0 }));
  dbscanLabels(cloud, 0.5f, 3, labels);  // middle point core (3 with itself), ends border
  EXPECT_EQ(labels, (std::vector<int>{ 0, 0, 0 }));
  // Just beyond eps: not neighbours.
  const float beyond = std::nextafter(0.5f, 1.0f);
  const Cloud apart = cloudOf({ { 0.0f, 0, 0 }, { beyond, 0, 0 } });
  dbscanLabels(apart, 0.5f, 2, labels);
  EXPECT_EQ(labels, (std::vector<int>{ kDbscanNoise, kDbscanNoise }));
  // Diagonal exact distance: (0.3, 0.4, 0) is not exact in float, so check against the reference.
  const Cloud diag = cloudOf({ { 0, 0, 0 }, { 0.3f, 0.4f, 0 }, { 0, 0, 0.5f } });
  dbscanLabels(diag, 0.5f, 2, labels);
  EXPECT_EQ(labels, bruteDbscan(diag, 0.5f, 2));
}

TEST(Dbscan, MinPointsOneOrLessMakesEveryPointCore)
{
  const Cloud cloud = cloudOf({ { 0, 0, 0 }, { 5, 0, 0 }, { 5.2f, 0, 0 }, { 10, 0, 0 } });
  std::vector<int> labels;
  for (int mp : { 1, 0, -3 })
  {
    dbscanLabels(cloud, 0.5f, mp, labels);
    EXPECT_EQ(labels, (std::vector<int>{ 0, 1, 1, 2 })) << "min_points " << mp;
  }
}

TEST(Dbscan, EmptyCloudAndBadEps)
{
  Cloud empty;
  std::vector<int> labels{ 7, 7 };
  dbscanLabels(empty, 0.5f, 5, labels);
  EXPECT_TRUE(labels.empty());
  const Cloud cloud = cloudOf({ { 0, 0, 0 } });
  EXPECT_THROW(dbscanLabels(cloud, 0.0f, 5, labels), std::invalid_argument);
  EXPECT_THROW(dbscanLabels(cloud, -1.0f, 5, labels), std::invalid_argument);
  EXPECT_THROW(dbscanLabels(cloud, std::numeric_limits<float>::quiet_NaN(), 5, labels), std::invalid_argument);
  EXPECT_THROW(dbscanLabels(empty, 0.0f, 5, labels), std::invalid_argument);
}

TEST(Dbscan, NonFinitePointsAreNoise)
{
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Cloud cloud = cloudOf({ { 0, 0, 0 }, { nan, nan, nan }, { 0.1f, 0, 0 }, { 0.2f, 0, 0 } });
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 1, labels);
  EXPECT_EQ(labels, (std::vector<int>{ 0, kDbscanNoise, 0, 0 }));
}

TEST(Dbscan, ManyIdenticalPoints)
{
  std::vector<std::array<float, 3>> xyz(500, { 1.0f, 2.0f, 3.0f });
  xyz.push_back({ 1.4f, 2.0f, 3.0f });
  xyz.push_back({ 9.0f, 2.0f, 3.0f });
  const Cloud cloud = cloudOf(xyz);
  std::vector<int> labels;
  dbscanLabels(cloud, 0.5f, 100, labels);
  std::vector<int> expected(500, 0);
  expected.push_back(0);
  expected.push_back(kDbscanNoise);
  EXPECT_EQ(labels, expected);
}

TEST(Dbscan, ParseAndValidate)
{
  ClusterMethod m = ClusterMethod::EuclideanGrid;
  EXPECT_TRUE(parseClusterMethod("dbscan", m));
  EXPECT_EQ(m, ClusterMethod::Dbscan);
  EXPECT_FALSE(parseClusterMethod("DBSCAN!", m));
  ClusterConfig cfg;
  cfg.method = ClusterMethod::Dbscan;
  EXPECT_EQ(validate(cfg), "");
  cfg.dbscan_eps = 0.0f;
  EXPECT_NE(validate(cfg), "");
  cfg.dbscan_eps = 0.5f;
  cfg.dbscan_min_points = 0;
  EXPECT_NE(validate(cfg), "");
}

TEST(Dbscan, ClusterAppliesSizeFiltersAndOrder)
{
  // Blobs of 3, 12, 30 and 8 tight points, interleaved in index order; a few isolated points.
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 0.05f);
  const float centres[4] = { 0.0f, 10.0f, 20.0f, 30.0f };
  const int sizes[4] = { 3, 12, 30, 8 };
  std::vector<int> blob_of;
  Cloud cloud;
  for (int round = 0; round < 30; ++round)
    for (int b = 3; b >= 0; --b)  // blob 3 gets index 0
      if (round < sizes[b])
      {
        cloud.points.push_back(makePoint(centres[b] + g(rng), g(rng), g(rng)));
        blob_of.push_back(b);
      }
  for (int k = 0; k < 5; ++k)
  {
    cloud.points.push_back(makePoint(100.0f + 10.0f * k, 0, 0));
    blob_of.push_back(-1);
  }
  ClusterConfig cfg;
  cfg.method = ClusterMethod::Dbscan;
  cfg.dbscan_eps = 0.5f;
  cfg.dbscan_min_points = 2;
  cfg.min_points = 5;
  cfg.max_points = 20;
  Clusters clusters;
  cluster(cloud, cfg, clusters);
  ASSERT_EQ(clusters.size(), 2u);  // blob 0 (3 < 5) and blob 2 (30 > 20) dropped
  auto blobOfCluster = [&](const std::vector<int>& c) {
    for (int i : c)
      EXPECT_EQ(blob_of[i], blob_of[c.front()]);
    return blob_of[c.front()];
  };
  EXPECT_EQ(blobOfCluster(clusters[0]), 3);  // index 0
  EXPECT_EQ(blobOfCluster(clusters[1]), 1);
  EXPECT_EQ(clusters[0].size(), 8u);
  EXPECT_EQ(clusters[1].size(), 12u);
  EXPECT_LT(clusters[0].front(), clusters[1].front());
  for (const auto& c : clusters)
    EXPECT_TRUE(std::is_sorted(c.begin(), c.end()));

  // No upper filter: all three blobs with >= 5 points, still in order of smallest index.
  cfg.max_points = 1000;
  cluster(cloud, cfg, clusters);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(blobOfCluster(clusters[0]), 3);
  EXPECT_EQ(blobOfCluster(clusters[1]), 2);
  EXPECT_EQ(blobOfCluster(clusters[2]), 1);

  // Same partition as the labels.
  std::vector<int> labels;
  dbscanLabels(cloud, cfg.dbscan_eps, cfg.dbscan_min_points, labels);
  cfg.min_points = 1;
  cluster(cloud, cfg, clusters);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (int i : clusters[c])
      EXPECT_EQ(labels[i], static_cast<int>(c));
}

TEST(Dbscan, CompletesOn120kRandomPoints)
{
  // Speed sanity, not a timing assertion: uniform street-sized box plus dense blobs.
  Cloud cloud = uniformBox(99, 90000, 80.0f, 80.0f, 3.0f);
  const Cloud blobs = blobsWithNoise(98, 30, 1000, 0);
  cloud.points.insert(cloud.points.end(), blobs.points.begin(), blobs.points.end());
  ASSERT_EQ(cloud.points.size(), 120000u);
  std::vector<int> labels;
  const auto t0 = std::chrono::steady_clock::now();
  dbscanLabels(cloud, 0.5f, 5, labels);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(labels.size(), cloud.points.size());
  const int clusters = 1 + *std::max_element(labels.begin(), labels.end());
  std::printf("dbscan 120k random points: %.1f ms, %d clusters\n", ms, clusters);
  EXPECT_GT(clusters, 0);
}

// Timing on a real KITTI sweep (not run by default; data not in the repo):
//   LT_KITTI_BIN=<sweep.bin> test_dbscan --gtest_also_run_disabled_tests --gtest_filter='*Kitti*'
TEST(Dbscan, DISABLED_KittiSweepTiming)
{
  const char* env = std::getenv("LT_KITTI_BIN");
  const std::string path = env ? env : "/work/shared/data/kitti_tracking_0000/velodyne/0000/000000.bin";
  Cloud raw;
  std::string error;
  if (!bench::loadKittiBin(path, raw, error))
    GTEST_SKIP() << "no sweep: " << error;
  Cloud cloud;
  for (const auto& p : raw.points)
    if (p.z >= -1.4f)  // rough ground cut, sensor 1.73 m above the road
      cloud.points.push_back(p);
  std::vector<int> labels;
  std::vector<double> times;
  for (int rep = 0; rep < 7; ++rep)
  {
    const auto t0 = std::chrono::steady_clock::now();
    dbscanLabels(cloud, 0.5f, 5, labels);
    times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(times.begin(), times.end());
  // Reference on the same machine and cloud: the grid method at tolerance 0.5.
  ClusterConfig grid;
  grid.tolerance = 0.5f;
  grid.min_points = 1;
  Clusters grid_clusters;
  std::vector<double> grid_times;
  for (int rep = 0; rep < 7; ++rep)
  {
    const auto t0 = std::chrono::steady_clock::now();
    cluster(cloud, grid, grid_clusters);
    grid_times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(grid_times.begin(), grid_times.end());
  std::printf("euclidean_grid (tolerance 0.5) on the same cloud: min %.1f ms, median %.1f ms\n", grid_times.front(),
              grid_times[grid_times.size() / 2]);
  const int clusters = 1 + *std::max_element(labels.begin(), labels.end());
  const long noise = std::count(labels.begin(), labels.end(), kDbscanNoise);
  std::printf("dbscan KITTI %s: %zu of %zu points (z >= -1.4), eps 0.5, min_points 5: "
              "min %.1f ms, median %.1f ms, max %.1f ms; %d clusters, %ld noise\n",
              path.c_str(), cloud.points.size(), raw.points.size(), times.front(), times[times.size() / 2],
              times.back(), clusters, noise);
}
