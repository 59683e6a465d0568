/**
 * @file disjoint_set.h
 * @brief Union-find with path halving; the smaller index becomes the root, so the root of a set
 * is its smallest member and results do not depend on the order of the unions.
 */
#pragma once

#include <algorithm>
#include <numeric>
#include <vector>

namespace lidar_tracking
{
struct DisjointSet
{
  std::vector<int> parent;
  explicit DisjointSet(std::size_t n) { reset(n); }
  /// @p n singletons again, keeping the storage.
  void reset(std::size_t n)
  {
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int a)
  {
    while (parent[a] != a)
      a = parent[a] = parent[parent[a]];
    return a;
  }
  /// Every member's parent becomes its root, in one pass in index order: a parent is never
  /// larger than its child (unions root at the smaller index and find() only shortens paths), so
  /// each parent is flattened before its children are. find() is then one look-up.
  void flatten()
  {
    for (std::size_t a = 0; a < parent.size(); ++a)
      parent[a] = parent[parent[a]];
  }
  /// Joins the sets of @p a and @p b; false when they were one set already.
  bool unite(int a, int b)
  {
    a = find(a);
    b = find(b);
    if (a == b)
      return false;
    parent[std::max(a, b)] = std::min(a, b);
    return true;
  }
};
}  // namespace lidar_tracking
