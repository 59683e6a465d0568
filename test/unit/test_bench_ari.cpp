// The benchmark's agreement and statistics helpers: adjusted Rand index on hand-made labelings
// with known values (worked out by hand, matching scikit-learn's adjusted_rand_score), against a
// brute-force pair count on random labelings, and the noise-as-singletons labeling.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "lidar_tracking/bench/adjusted_rand_index.h"
#include "lidar_tracking/bench/stats.h"
#include "lidar_tracking/bench/sweep_io.h"

using lidar_tracking::bench::adjustedRandIndex;
using lidar_tracking::bench::labelsFromClusters;
using L = std::vector<int64_t>;

TEST(AdjustedRandIndex, IdenticalUpToRelabelling)
{
  EXPECT_DOUBLE_EQ(adjustedRandIndex({ 0, 0, 1, 1 }, { 0, 0, 1, 1 }), 1.0);
  EXPECT_DOUBLE_EQ(adjustedRandIndex({ 0, 0, 1, 1 }, { 1, 1, 0, 0 }), 1.0);
  EXPECT_DOUBLE_EQ(adjustedRandIndex({ 5, 5, 9, 2, 2, 2 }, { -1, -1, 7, 3, 3, 3 }), 1.0);
}

TEST(AdjustedRandIndex, KnownValues)
{
  // Contingency {2,1,1} vs {2,2}: index 1, row pairs 1, column pairs 2, 6 pairs in all:
  // (1 - 1*2/6) / ((1+2)/2 - 1*2/6) = 4/7.
  EXPECT_NEAR(adjustedRandIndex({ 0, 0, 1, 2 }, { 0, 0, 1, 1 }), 4.0 / 7.0, 1e-12);
  // One cluster against all singletons: no agreement beyond chance.
  EXPECT_NEAR(adjustedRandIndex({ 0, 0, 0, 0 }, { 0, 1, 2, 3 }), 0.0, 1e-12);
  // Crossed halves: index 0, expected 2*2/6: (0 - 2/3) / (2 - 2/3) = -1/2.
  EXPECT_NEAR(adjustedRandIndex({ 0, 0, 1, 1 }, { 0, 1, 0, 1 }), -0.5, 1e-12);
  // Splitting one of two clusters of 3 into 2 + 1: index 1 + 3 = 4, row pairs 6, column pairs
  // 4, 15 pairs: (4 - 24/15) / (5 - 24/15) = 2.4 / 3.4 = 12/17.
  EXPECT_NEAR(adjustedRandIndex({ 0, 0, 0, 1, 1, 1 }, { 0, 0, 1, 2, 2, 2 }), 12.0 / 17.0, 1e-12);
}

TEST(AdjustedRandIndex, LimitCases)
{
  EXPECT_DOUBLE_EQ(adjustedRandIndex({}, {}), 1.0);
  EXPECT_DOUBLE_EQ(adjustedRandIndex({ 3 }, { 4 }), 1.0);
  EXPECT_DOUBLE_EQ(adjustedRandIndex({ 1, 1, 1 }, { 2, 2, 2 }), 1.0);  // both one cluster
  EXPECT_DOUBLE_EQ(adjustedRandIndex({ 1, 2, 3 }, { 6, 5, 4 }), 1.0);  // both all singletons
  EXPECT_THROW(adjustedRandIndex({ 1, 2 }, { 1 }), std::invalid_argument);
}

namespace
{
/// ARI from pair counts by enumerating every pair: independent of the contingency-table code.
double bruteForceAri(const L& a, const L& b)
{
  double both = 0, in_a = 0, in_b = 0, total = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = i + 1; j < a.size(); ++j)
    {
      const bool sa = a[i] == a[j], sb = b[i] == b[j];
      both += sa && sb;
      in_a += sa;
      in_b += sb;
      total += 1;
    }
  const double expected = in_a * in_b / total;
  const double max_index = 0.5 * (in_a + in_b);
  return max_index == expected ? 1.0 : (both - expected) / (max_index - expected);
}
}  // namespace

TEST(AdjustedRandIndex, MatchesBruteForcePairCounting)
{
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial)
  {
    const int n = 2 + static_cast<int>(rng() % 200);
    const int ka = 1 + static_cast<int>(rng() % 12), kb = 1 + static_cast<int>(rng() % 12);
    L a(n), b(n);
    for (int i = 0; i < n; ++i)
    {
      a[i] = static_cast<int64_t>(rng() % ka);
      // b mostly follows a, so values cover the whole range, not only ~0
      b[i] = (rng() % 4 == 0) ? static_cast<int64_t>(rng() % kb) : a[i] * 31 + 7;
    }
    EXPECT_NEAR(adjustedRandIndex(a, b), bruteForceAri(a, b), 1e-9) << "trial " << trial;
  }
}

TEST(LabelsFromClusters, UnclusteredPointsAreSingletons)
{
  const std::vector<std::vector<int>> clusters{ { 0, 2 }, { 3, 4, 5 } };
  const L labels = labelsFromClusters(7, clusters);
  ASSERT_EQ(labels.size(), 7u);
  EXPECT_EQ(labels[0], labels[2]);
  EXPECT_EQ(labels[3], labels[4]);
  EXPECT_EQ(labels[4], labels[5]);
  EXPECT_NE(labels[0], labels[3]);
  // points 1 and 6 belong to no cluster: each its own label, distinct from everything else
  EXPECT_NE(labels[1], labels[6]);
  for (int i : { 0, 3 })
  {
    EXPECT_NE(labels[1], labels[i]);
    EXPECT_NE(labels[6], labels[i]);
  }
  // Same clusters listed in another order and dropping the same points: perfect agreement.
  const L other = labelsFromClusters(7, { { 5, 3, 4 }, { 2, 0 } });
  EXPECT_DOUBLE_EQ(adjustedRandIndex(labels, other), 1.0);
  // One side keeps point 6 in a cluster the other drops: agreement below 1.
  const L keeps = labelsFromClusters(7, { { 0, 2, 6 }, { 3, 4, 5 } });
  EXPECT_LT(adjustedRandIndex(labels, keeps), 1.0);
  EXPECT_THROW(labelsFromClusters(3, { { 0, 3 } }), std::out_of_range);
}

TEST(BenchStats, QuantilesInterpolateLikeNumpy)
{
  using lidar_tracking::bench::quantile;
  using lidar_tracking::bench::summarize;
  const std::vector<double> v{ 4, 1, 3, 2 };  // sorted 1 2 3 4
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 2.5);
  EXPECT_NEAR(quantile(v, 0.95), 3.85, 1e-12);  // numpy.percentile([1,2,3,4], 95)
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 4.0);
  const auto s = summarize(v);
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_TRUE(std::isnan(summarize({}).median));
}

// KITTI lists the lasers one after another, each sweeping a full turn from the front
// counter-clockwise (the -pi/+pi wrap inside the turn): the rings are recovered from the order,
// as scripts/lidar_tracking_eval/kitti.py's rings_from_order does for the bags.
TEST(SweepIo, RingsFromPointOrder)
{
  lidar_tracking::Cloud c;
  const int per_ring = 720;
  for (int ring = 0; ring < 3; ++ring)
    for (int k = 0; k < per_ring; ++k)
    {
      // Start a little right of the front, so each turn passes the wrap at the back; each
      // laser starts a little after the previous one's full turn, as the firing goes on.
      const double az = -0.01 + 0.002 * ring + 2.0 * M_PI * k / per_ring;
      lidar_tracking::PointXYZIRL p{};
      p.x = static_cast<float>(10.0 * std::cos(az));
      p.y = static_cast<float>(10.0 * std::sin(az));
      p.z = static_cast<float>(-1.0 + 0.1 * ring);
      c.points.push_back(p);
    }
  lidar_tracking::bench::assignRingsFromOrder(c);
  for (int ring = 0; ring < 3; ++ring)
    for (int k = 0; k < per_ring; ++k)
      ASSERT_EQ(c.points[ring * per_ring + k].ring, ring) << "point " << k << " of ring " << ring;
  lidar_tracking::Cloud empty;
  lidar_tracking::bench::assignRingsFromOrder(empty);
  EXPECT_TRUE(empty.points.empty());
}
