/**
 * @file test_hungarian.cpp
 * @brief solveAssignment() against exhaustive search on random square and rectangular matrices.
 */
#include "lidar_tracking/tracking/hungarian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <set>

using lidar_tracking::Assignment;
using lidar_tracking::solveAssignment;

namespace
{
constexpr double kForbidden = 1e6;

struct Score
{
  int matches = 0;
  double cost = 0;
};

/// Best (most allowed matches, then least cost) over every partial injective row -> column map.
Score bruteForce(const Eigen::MatrixXd& c)
{
  const int n = c.rows(), m = c.cols();
  Score best{-1, 0};
  std::vector<char> used(m, 0);
  std::function<void(int, Score)> rec = [&](int i, Score s) {
    if (i == n)
    {
      if (s.matches > best.matches || (s.matches == best.matches && s.cost < best.cost))
        best = s;
      return;
    }
    rec(i + 1, s);  // row i left unmatched
    for (int j = 0; j < m; ++j)
      if (!used[j] && c(i, j) < kForbidden)
      {
        used[j] = 1;
        rec(i + 1, Score{s.matches + 1, s.cost + c(i, j)});
        used[j] = 0;
      }
  };
  rec(0, Score{});
  return best;
}

/// Checks that the result is a valid partition and returns its score.
Score check(const Eigen::MatrixXd& c, const Assignment& a)
{
  std::set<int> rows, cols;
  Score s;
  for (const auto& mt : a.matches)
  {
    EXPECT_TRUE(rows.insert(mt.first).second);
    EXPECT_TRUE(cols.insert(mt.second).second);
    EXPECT_LT(c(mt.first, mt.second), kForbidden);
    ++s.matches;
    s.cost += c(mt.first, mt.second);
  }
  for (int r : a.unmatched_rows)
    EXPECT_TRUE(rows.insert(r).second);
  for (int col : a.unmatched_cols)
    EXPECT_TRUE(cols.insert(col).second);
  EXPECT_EQ(static_cast<int>(rows.size()), c.rows());
  EXPECT_EQ(static_cast<int>(cols.size()), c.cols());
  return s;
}

void randomTrials(int max_rows, int max_cols, double forbid_prob, bool integer_costs)
{
  for (int seed = 0; seed < 400; ++seed)
  {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> nr(1, max_rows), nc(1, max_cols), small(0, 4);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = nr(rng), m = nc(rng);
    Eigen::MatrixXd c(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j)
      {
        // Integer costs create many ties; real (also negative) costs probe the potentials.
        c(i, j) = integer_costs ? small(rng) : u(rng) * 20.0 - 5.0;
        if (u(rng) < forbid_prob)
          c(i, j) = (u(rng) < 0.5) ? kForbidden : kForbidden * 10;
      }
    const Score ref = bruteForce(c);
    const Score got = check(c, solveAssignment(c, kForbidden));
    ASSERT_EQ(got.matches, ref.matches) << "seed " << seed << "\n" << c;
    ASSERT_NEAR(got.cost, ref.cost, 1e-9) << "seed " << seed << "\n" << c;
  }
}
}  // namespace

TEST(Hungarian, SquareDenseMatchesBruteForce) { randomTrials(6, 6, 0.0, false); }
TEST(Hungarian, SquareSparseMatchesBruteForce) { randomTrials(6, 6, 0.5, false); }
TEST(Hungarian, WideMatchesBruteForce) { randomTrials(4, 8, 0.3, false); }
TEST(Hungarian, TallMatchesBruteForce) { randomTrials(8, 3, 0.3, false); }
TEST(Hungarian, TiesMatchBruteForce) { randomTrials(7, 7, 0.4, true); }
TEST(Hungarian, MostlyForbiddenMatchesBruteForce) { randomTrials(7, 7, 0.85, false); }

TEST(Hungarian, EmptyAndAllForbidden)
{
  Assignment a = solveAssignment(Eigen::MatrixXd(0, 3), kForbidden);
  EXPECT_TRUE(a.matches.empty());
  EXPECT_EQ(a.unmatched_cols.size(), 3u);
  a = solveAssignment(Eigen::MatrixXd(2, 0), kForbidden);
  EXPECT_EQ(a.unmatched_rows.size(), 2u);
  a = solveAssignment(Eigen::MatrixXd::Constant(3, 2, kForbidden), kForbidden);
  EXPECT_TRUE(a.matches.empty());
  EXPECT_EQ(a.unmatched_rows.size(), 3u);
  EXPECT_EQ(a.unmatched_cols.size(), 2u);
}

TEST(Hungarian, PrefersMoreMatchesOverLowerSum)
{
  // The diagonal is expensive but the only way to match both rows.
  Eigen::MatrixXd c(2, 2);
  c << 5, 1, kForbidden, 5;
  const Assignment a = solveAssignment(c, kForbidden);
  ASSERT_EQ(a.matches.size(), 2u);
  EXPECT_EQ(a.matches[0], std::make_pair(0, 0));
  EXPECT_EQ(a.matches[1], std::make_pair(1, 1));
}

TEST(Hungarian, NonFiniteIsForbidden)
{
  Eigen::MatrixXd c(2, 2);
  c << std::numeric_limits<double>::infinity(), 1, 2, std::nan("");
  const Assignment a = solveAssignment(c, kForbidden);
  ASSERT_EQ(a.matches.size(), 2u);
  EXPECT_EQ(a.matches[0], std::make_pair(0, 1));
  EXPECT_EQ(a.matches[1], std::make_pair(1, 0));
}

TEST(Hungarian, LargeBlockIsOptimalAgainstPermutationSwaps)
{
  // 60 x 60 dense: too big for brute force, so check 2-opt optimality (no pair swap helps).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd c(60, 60);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j)
      c(i, j) = u(rng);
  const Assignment a = solveAssignment(c, kForbidden);
  ASSERT_EQ(a.matches.size(), 60u);
  for (const auto& p : a.matches)
    for (const auto& q : a.matches)
      EXPECT_LE(c(p.first, p.second) + c(q.first, q.second),
                c(p.first, q.second) + c(q.first, p.second) + 1e-12);
}
