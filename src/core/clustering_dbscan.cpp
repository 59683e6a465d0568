/**
 * @file clustering_dbscan.cpp
 * @brief Exact DBSCAN with a small static KD-tree for the radius searches.
 *
 * Pass 1 counts each point's neighbourhood (stopping at min_points) to find the core points.
 * Pass 2 joins core points within eps of each other (disjoint sets) and gives every non-core
 * point the lowest-index core point of its neighbourhood. Labels are then numbered in order of
 * each cluster's smallest point index. See dbscanLabels() in clustering.h for the exact rules.
 *
 * The tree keeps a bounding box per node, so a search can skip a node that is out of reach and
 * take a node that lies entirely within eps as a whole: its size for the count, its smallest
 * core index for a border point, and for a core point one union with a representative of the
 * node once the node's core points are known to be one set. Nodes whose box diagonal is within
 * eps are merged up front (their points are pairwise within eps), a node all of whose core
 * points already share the querying point's set is skipped, and each core point only looks for
 * core points at later tree positions (each pair is seen from its earlier end). That keeps
 * dense lidar near-field neighbourhoods (hundreds of points within eps) from being scanned
 * point by point.
 */
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "lidar_tracking/core/clustering.h"
#include "lidar_tracking/core/disjoint_set.h"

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


constexpr int kNoCore = std::numeric_limits<int>::max();

/**
 * Static KD-tree over the finite points, with the DBSCAN searches built in. Points are stored in
 * tree order ("positions"): every node covers a contiguous range of positions, and a position's
 * original cloud index is id_[position].
 *
 * Exactness of the box tests: float subtraction, squaring and the addition of non-negative
 * terms are monotone, so for every point p of a box the computed squaredDistance(q, p) lies
 * between the box's computed minimum and maximum squared distance (same expression order).
 * Skipping a box with min > r2 and taking a box with max <= r2 whole therefore gives exactly
 * the points a brute-force scan with squaredDistance() <= r2 would.
 */
class DbscanTree
{
public:
  static constexpr int kLeafSize = 16;

  DbscanTree(const std::vector<float>& xyz, const std::vector<int>& ids)
  {
    const int n = static_cast<int>(ids.size());
    // Built on packed records (no indirection: nth_element then moves contiguous memory).
    std::vector<Record> records(n);
    for (int k = 0; k < n; ++k)
      records[k] = Record{ { xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2] }, ids[k] };
    nodes_.reserve(2 * (n / kLeafSize) + 2);
    leaf_of_.assign(n, 0);
    if (n > 0)
      build(records, 0, n);
    xyz_.resize(3 * static_cast<std::size_t>(n));
    id_.resize(n);
    for (int k = 0; k < n; ++k)
    {
      for (int a = 0; a < 3; ++a)
        xyz_[3 * k + a] = records[k].p[a];
      id_[k] = records[k].id;
    }
    core_.assign(n, 0);
  }

  int size() const { return static_cast<int>(id_.size()); }
  const float* point(int pos) const { return &xyz_[3 * pos]; }
  int id(int pos) const { return id_[pos]; }
  bool core(int pos) const { return core_[pos] != 0; }

  /// Number of points within reach of position @p pos, counted up to @p limit.
  int countUpTo(int pos, float r2, int limit) const
  {
    const float* q = point(pos);
    int count = 0;
    int stack[kStack];
    int top = 0;
    stack[top++] = startNode(pos, r2);
    while (top > 0 && count < limit)
    {
      const Node& node = nodes_[stack[--top]];
      if (maxDist2(q, node) <= r2)
        count += node.end - node.begin;
      else if (node.left < 0)
      {
        for (int k = node.begin; k < node.end && count < limit; ++k)
          if (squaredDistance(q, point(k)) <= r2)
            ++count;
      }
      else
        pushChildren(q, r2, node, stack, top);
    }
    return count;
  }

  /**
   * Marks core every point of a node with at least @p min_points points whose box diagonal is
   * within eps: its points are pairwise within eps, so each has the whole node as neighbours.
   */
  void markDenseSmallNodes(float r2, int min_points, std::vector<uint8_t>& core) const
  {
    if (nodes_.empty())
      return;
    std::vector<int> stack{ 0 };
    while (!stack.empty())
    {
      const Node& node = nodes_[stack.back()];
      stack.pop_back();
      if (node.end - node.begin < min_points)
        continue;
      if (diagonal2(node) <= r2)
        std::fill(core.begin() + node.begin, core.begin() + node.end, 1);
      else if (node.left >= 0)
      {
        stack.push_back(node.left);
        stack.push_back(node.right);
      }
    }
  }

  /// Sets the core flags and each node's smallest core original index.
  void setCore(const std::vector<uint8_t>& core_by_pos)
  {
    core_ = core_by_pos;
    for (int i = static_cast<int>(nodes_.size()) - 1; i >= 0; --i)  // children after parents
    {
      Node& node = nodes_[i];
      node.min_core_id = kNoCore;
      node.rep = -1;
      if (node.left < 0)
      {
        for (int k = node.begin; k < node.end; ++k)
          if (core_[k])
            node.min_core_id = std::min(node.min_core_id, id_[k]);
      }
      else
        node.min_core_id = std::min(nodes_[node.left].min_core_id, nodes_[node.right].min_core_id);
    }
  }

  /**
   * Joins core position @p pos with every core point within reach at a later position (the
   * earlier ones have already been joined from their own call; joining some of them again is
   * harmless).
   */
  void linkCore(int pos, float r2, DisjointSet& sets)
  {
    const float* q = point(pos);
    int stack[kStack];
    int top = 0;
    stack[top++] = startNode(pos, r2);
    while (top > 0)
    {
      const int index = stack[--top];
      const Node& node = nodes_[index];
      if (node.end <= pos + 1 || node.min_core_id == kNoCore || minDist2(q, node) > r2)
        continue;
      if (node.rep >= 0 && sets.find(node.rep) == sets.find(pos))
        continue;  // all core points of the node already share pos's set
      if (maxDist2(q, node) <= r2)
        sets.unite(pos, mergeNode(index, sets));
      else if (node.rep >= 0)
      {
        // The node's core points are one set already: one core point within reach joins it.
        for (int k = std::max(node.begin, pos + 1); k < node.end; ++k)
          if (core_[k] && squaredDistance(q, point(k)) <= r2)
          {
            sets.unite(pos, node.rep);
            break;
          }
      }
      else if (node.left < 0)
      {
        for (int k = std::max(node.begin, pos + 1); k < node.end; ++k)
          if (core_[k] && squaredDistance(q, point(k)) <= r2)
            sets.unite(pos, k);
      }
      else
      {
        // Both children already one set with pos: so is the node, mark it (sets only grow).
        const int root = sets.find(pos);
        auto joined = [&](const Node& child) {
          return child.min_core_id == kNoCore || (child.rep >= 0 && sets.find(child.rep) == root);
        };
        if (joined(nodes_[node.left]) && joined(nodes_[node.right]))
        {
          nodes_[index].rep = pos;
          continue;
        }
        stack[top++] = node.right;
        stack[top++] = node.left;
      }
    }
  }

  /**
   * Unites the core points of every node whose box diagonal is within eps: any two of its
   * points are within eps (same monotonicity argument), so they are one cluster.
   */
  void mergeSmallNodes(float r2, DisjointSet& sets)
  {
    if (nodes_.empty())
      return;
    std::vector<int> stack{ 0 };
    while (!stack.empty())
    {
      const int index = stack.back();
      stack.pop_back();
      const Node& node = nodes_[index];
      if (node.min_core_id == kNoCore)
        continue;
      if (diagonal2(node) <= r2)
        mergeNode(index, sets);
      else if (node.left >= 0)
      {
        stack.push_back(node.left);
        stack.push_back(node.right);
      }
    }
  }

  /// Smallest original index of a core point within reach of position @p pos, or kNoCore.
  int lowestCoreWithin(int pos, float r2) const
  {
    const float* q = point(pos);
    int best = kNoCore;
    int stack[kStack];
    int top = 0;
    stack[top++] = startNode(pos, r2);
    while (top > 0)
    {
      const Node& node = nodes_[stack[--top]];
      if (node.min_core_id >= best || minDist2(q, node) > r2)
        continue;
      if (maxDist2(q, node) <= r2)
        best = node.min_core_id;
      else if (node.left < 0)
      {
        for (int k = node.begin; k < node.end; ++k)
          if (core_[k] && id_[k] < best && squaredDistance(q, point(k)) <= r2)
            best = id_[k];
      }
      else
      {
        // The child with the smaller core index first: it tightens the bound sooner.
        const bool left_first = nodes_[node.left].min_core_id <= nodes_[node.right].min_core_id;
        stack[top++] = left_first ? node.right : node.left;
        stack[top++] = left_first ? node.left : node.right;
      }
    }
    return best;
  }

private:
  static constexpr int kStack = 128;  // depth <= log2(n) + 1, at most depth + 1 entries

  struct Node
  {
    float lo[3], hi[3];
    int left = -1, right = -1;  ///< -1: leaf
    int begin = 0, end = 0;     ///< positions covered
    int min_core_id = kNoCore;  ///< smallest original index of a core point in the node
    int rep = -1;               ///< once >= 0: a core position whose set holds all the node's core points
    int parent = -1;
  };

  /**
   * The smallest subtree around position @p pos holding every point within reach of it: the
   * leaf of pos, widened while the reach crosses the node's box on some side. Points outside a
   * node lie beyond its box along some axis (ties included), so when fl(q - lo)^2 > r2 and
   * fl(hi - q)^2 > r2 on every axis none of them can be within reach (monotonicity again).
   */
  int startNode(int pos, float r2) const
  {
    const float* q = point(pos);
    int index = leaf_of_[pos];
    while (index > 0)
    {
      const Node& node = nodes_[index];
      bool inside = true;
      for (int a = 0; a < 3 && inside; ++a)
      {
        const float below = q[a] - node.lo[a], above = node.hi[a] - q[a];
        inside = below * below > r2 && above * above > r2;
      }
      if (inside)
        break;
      index = node.parent;
    }
    return index;
  }

  /// Pushes the children of @p node within reach of @p q, the nearer one on top.
  void pushChildren(const float* q, float r2, const Node& node, int* stack, int& top) const
  {
    const float dl = minDist2(q, nodes_[node.left]);
    const float dr = minDist2(q, nodes_[node.right]);
    const int near_child = dl <= dr ? node.left : node.right;
    const int far_child = dl <= dr ? node.right : node.left;
    if (std::max(dl, dr) <= r2)
      stack[top++] = far_child;
    if (std::min(dl, dr) <= r2)
      stack[top++] = near_child;
  }

  /// Squared box diagonal: no two points of the node have a larger computed squared distance.
  static float diagonal2(const Node& node)
  {
    const float d0 = node.hi[0] - node.lo[0], d1 = node.hi[1] - node.lo[1], d2 = node.hi[2] - node.lo[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
  }

  static float minDist2(const float* q, const Node& node)
  {
    float d[3];
    for (int a = 0; a < 3; ++a)
      d[a] = q[a] < node.lo[a] ? node.lo[a] - q[a] : (q[a] > node.hi[a] ? q[a] - node.hi[a] : 0.0f);
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  }

  static float maxDist2(const float* q, const Node& node)
  {
    float d[3];
    for (int a = 0; a < 3; ++a)
      d[a] = std::max(q[a] - node.lo[a], node.hi[a] - q[a]);
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  }

  /// Unites all core points of node @p index (which has some) and returns one of them.
  int mergeNode(int index, DisjointSet& sets)
  {
    Node& node = nodes_[index];
    if (node.rep >= 0)
      return node.rep;
    int rep = -1;
    if (node.left < 0)
    {
      for (int k = node.begin; k < node.end; ++k)
        if (core_[k])
        {
          if (rep < 0)
            rep = k;
          else
            sets.unite(rep, k);
        }
    }
    else
    {
      for (int child : { node.left, node.right })
        if (nodes_[child].min_core_id != kNoCore)
        {
          const int r = mergeNode(child, sets);
          if (rep < 0)
            rep = r;
          else
            sets.unite(rep, r);
        }
    }
    nodes_[index].rep = rep;
    return rep;
  }

  struct Record
  {
    float p[3];
    int id;
  };

  int build(std::vector<Record>& records, int begin, int end)
  {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Node node;
    node.begin = begin;
    node.end = end;
    for (int a = 0; a < 3; ++a)
    {
      node.lo[a] = std::numeric_limits<float>::infinity();
      node.hi[a] = -std::numeric_limits<float>::infinity();
    }
    for (int k = begin; k < end; ++k)
      for (int a = 0; a < 3; ++a)
      {
        node.lo[a] = std::min(node.lo[a], records[k].p[a]);
        node.hi[a] = std::max(node.hi[a], records[k].p[a]);
      }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (node.hi[a] - node.lo[a] > node.hi[axis] - node.lo[axis])
        axis = a;
    // Leaf when small, or when all points coincide (nothing to split).
    if (end - begin > kLeafSize && node.hi[axis] > node.lo[axis])
    {
      const int mid = begin + (end - begin) / 2;
      std::nth_element(records.begin() + begin, records.begin() + mid, records.begin() + end,
                       [axis](const Record& a, const Record& b) { return a.p[axis] < b.p[axis]; });
      node.left = build(records, begin, mid);
      node.right = build(records, mid, end);
      nodes_[node.left].parent = index;
      nodes_[node.right].parent = index;
    }
    else
      std::fill(leaf_of_.begin() + begin, leaf_of_.begin() + end, index);
    node.parent = nodes_[index].parent;
    nodes_[index] = node;
    return index;
  }

  std::vector<Node> nodes_;
  std::vector<float> xyz_;
  std::vector<int> id_;
  std::vector<uint8_t> core_;
  std::vector<int> leaf_of_;  ///< leaf node of each position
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
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max() - 1))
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
  DbscanTree tree(xyz, ids);
  const int m = tree.size();
  const float r2 = eps * eps;

  // Pass 1: core points (neighbourhood, the point itself included, of at least min_points).
  std::vector<uint8_t> core(m, 1);
  if (min_points > 1)
  {
    std::fill(core.begin(), core.end(), 0);
    tree.markDenseSmallNodes(r2, min_points, core);
    for (int k = 0; k < m; ++k)
      if (!core[k])
        core[k] = tree.countUpTo(k, r2, min_points) >= min_points;
  }
  tree.setCore(core);

  // Pass 2: join core neighbours; border points take their lowest-index core neighbour.
  std::vector<int> pos_of(n, -1);
  for (int k = 0; k < m; ++k)
    pos_of[tree.id(k)] = k;
  DisjointSet sets(m);
  tree.mergeSmallNodes(r2, sets);
  std::vector<int> anchor(n, -1);  // position whose set the point belongs to
  for (int k = 0; k < m; ++k)
  {
    if (core[k])
    {
      tree.linkCore(k, r2, sets);
      anchor[tree.id(k)] = k;
    }
    else
    {
      const int best = tree.lowestCoreWithin(k, r2);
      if (best != kNoCore)
        anchor[tree.id(k)] = pos_of[best];
    }
  }

  // Labels in order of each cluster's smallest point index (border points included).
  std::vector<int> root_label(m, -1);
  int next = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (anchor[i] < 0)
      continue;
    const int root = sets.find(anchor[i]);
    if (root_label[root] < 0)
      root_label[root] = next++;
    labels[i] = root_label[root];
  }
}
}  // namespace lidar_tracking
