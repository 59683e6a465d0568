/**
 * @file clustering_dbscan.cpp
 * @brief Exact DBSCAN with a small static KD-tree for the radius searches.
 *
 * Two passes of radius searches over the tree: the first counts each point's neighbourhood
 * (stopping at min_points) to find the core points, the second joins core points that are
 * within eps of each other (disjoint sets) and gives every non-core point the lowest-index core
 * point of its neighbourhood. Labels are then numbered in order of each cluster's smallest
 * point index. See dbscanLabels() in clustering.h for the exact rules.
 */
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "lidar_tracking/core/clustering.h"

namespace lidar_tracking
{
namespace
{
/// Squared distance, spelled the same way everywhere so that "<= eps" is decided identically.
inline float squaredDistance(const float* a, const float* b)
{
  const float dx = a[0] - b[0];
  const float dy = a[1] - b[1];
  const float dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

/**
 * Static KD-tree over a fixed set of 3-D points. Points are stored reordered (leaf by leaf) with
 * their original index alongside, so a leaf scan reads contiguous memory.
 *
 * Splits are at the median along the axis of largest extent: the left child holds the points
 * with coordinate <= split, the right child those with coordinate >= split. The far child is
 * skipped only when (split - q)^2 > r^2 computed in float; because float subtraction,
 * multiplication and addition of non-negative terms are monotone, every point of the far child
 * then also has a computed squared distance > r^2, so the search returns exactly the points a
 * brute-force scan with squaredDistance() would.
 */
class StaticKdTree
{
public:
  static constexpr int kLeafSize = 16;

  /// @p xyz holds 3 floats per point; @p ids the original index of each point.
  StaticKdTree(std::vector<float> xyz, std::vector<int> ids) : ids_(std::move(ids))
  {
    const int n = static_cast<int>(ids_.size());
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    nodes_.reserve(n / kLeafSize * 2 + 2);
    if (n > 0)
      build(xyz, order, 0, n);
    // Reorder coordinates and ids by tree order.
    xyz_.resize(3 * static_cast<std::size_t>(n));
    std::vector<int> reordered_ids(n);
    for (int k = 0; k < n; ++k)
    {
      const int src = order[k];
      xyz_[3 * k] = xyz[3 * src];
      xyz_[3 * k + 1] = xyz[3 * src + 1];
      xyz_[3 * k + 2] = xyz[3 * src + 2];
      reordered_ids[k] = ids_[src];
    }
    ids_ = std::move(reordered_ids);
  }

  /**
   * Calls @p visit(original_index) for every point with squaredDistance(q, p) <= r2 until it
   * returns false.
   */
  template <typename Visitor>
  void radiusSearch(const float* q, float r2, Visitor&& visit) const
  {
    if (nodes_.empty())
      return;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0)
    {
      const Node& node = nodes_[stack[--top]];
      if (node.axis < 0)
      {
        for (int k = node.begin; k < node.end; ++k)
          if (squaredDistance(q, &xyz_[3 * k]) <= r2 && !visit(ids_[k]))
            return;
        continue;
      }
      const float diff = node.split - q[node.axis];  // > 0: q on the left side
      const bool far_needed = diff * diff <= r2;
      const int near_child = diff > 0.0f ? node.left : node.right;
      const int far_child = diff > 0.0f ? node.right : node.left;
      // diff == 0 is "q on the right"; the left child is then within reach anyway (0 <= r2).
      if (far_needed)
        stack[top++] = far_child;
      stack[top++] = near_child;
    }
  }

private:
  struct Node
  {
    int axis = -1;  ///< -1 for a leaf
    float split = 0.0f;
    int left = -1, right = -1;
    int begin = 0, end = 0;  ///< leaf: range of tree-ordered points
  };

  int build(const std::vector<float>& xyz, std::vector<int>& order, int begin, int end)
  {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    if (end - begin <= kLeafSize)
    {
      nodes_[index].begin = begin;
      nodes_[index].end = end;
      return index;
    }
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::numeric_limits<float>::infinity();
      hi[a] = -std::numeric_limits<float>::infinity();
    }
    for (int k = begin; k < end; ++k)
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = std::min(lo[a], xyz[3 * order[k] + a]);
        hi[a] = std::max(hi[a], xyz[3 * order[k] + a]);
      }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (hi[a] - lo[a] > hi[axis] - lo[axis])
        axis = a;
    if (!(hi[axis] > lo[axis]))  // all points identical: keep them in one (large) leaf
    {
      nodes_[index].begin = begin;
      nodes_[index].end = end;
      return index;
    }
    const int mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) { return xyz[3 * a + axis] < xyz[3 * b + axis]; });
    const float split = xyz[3 * order[mid] + axis];
    const int left = build(xyz, order, begin, mid);
    const int right = build(xyz, order, mid, end);
    Node& node = nodes_[index];
    node.axis = axis;
    node.split = split;
    node.left = left;
    node.right = right;
    return index;
  }

  std::vector<Node> nodes_;
  std::vector<float> xyz_;
  std::vector<int> ids_;
};

struct DisjointSet
{
  std::vector<int> parent;
  explicit DisjointSet(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a)
  {
    while (parent[a] != a)
      a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b)
  {
    a = find(a);
    b = find(b);
    if (a != b)
      parent[std::max(a, b)] = std::min(a, b);
  }
};
}  // namespace

void dbscanLabels(const Cloud& cloud, float eps, int min_points, std::vector<int>& labels)
{
  if (!(eps > 0.0f))
    throw std::invalid_argument("dbscanLabels: eps must be > 0");
  const std::size_t n = cloud.points.size();
  labels.assign(n, kDbscanNoise);
  if (n == 0)
    return;
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("dbscanLabels: too many points");

  // Finite points only; the others stay noise.
  std::vector<float> xyz;
  std::vector<int> ids;
  xyz.reserve(3 * n);
  ids.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = cloud.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    xyz.push_back(p.x);
    xyz.push_back(p.y);
    xyz.push_back(p.z);
    ids.push_back(static_cast<int>(i));
  }
  std::vector<float> query(xyz);  // kept in input order for the queries
  const std::vector<int> finite(ids);
  const StaticKdTree tree(std::move(xyz), std::move(ids));
  const float r2 = eps * eps;
  const int m = static_cast<int>(finite.size());

  // Pass 1: core points (neighbourhood, the point itself included, of at least min_points).
  std::vector<uint8_t> core(n, 0);
  for (int k = 0; k < m; ++k)
  {
    if (min_points <= 1)
    {
      core[finite[k]] = 1;
      continue;
    }
    int count = 0;
    tree.radiusSearch(&query[3 * k], r2, [&](int) { return ++count < min_points; });
    if (count >= min_points)
      core[finite[k]] = 1;
  }

  // Pass 2: join core neighbours; border points remember their lowest-index core neighbour.
  DisjointSet sets(n);
  std::vector<int> border_core(n, -1);
  for (int k = 0; k < m; ++k)
  {
    const int i = finite[k];
    if (core[i])
    {
      tree.radiusSearch(&query[3 * k], r2, [&](int j) {
        if (j > i && core[j])
          sets.unite(i, j);
        return true;
      });
    }
    else
    {
      int best = -1;
      tree.radiusSearch(&query[3 * k], r2, [&](int j) {
        if (core[j] && (best < 0 || j < best))
          best = j;
        return true;
      });
      border_core[i] = best;
    }
  }

  // Labels in order of each cluster's smallest point index (border points included).
  std::vector<int> root_label(n, -1);
  int next = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    int anchor = -1;
    if (core[i])
      anchor = static_cast<int>(i);
    else if (border_core[i] >= 0)
      anchor = border_core[i];
    if (anchor < 0)
      continue;
    const int root = sets.find(anchor);
    if (root_label[root] < 0)
      root_label[root] = next++;
    labels[i] = root_label[root];
  }
}
}  // namespace lidar_tracking
