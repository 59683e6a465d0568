#include "lidar_tracking/core/clustering.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace lidar_tracking
{
bool parseClusterMethod(const std::string& name, ClusterMethod& out)
{
  if (name == "euclidean_grid")
    out = ClusterMethod::EuclideanGrid;
  else if (name == "dbscan")
    out = ClusterMethod::Dbscan;
  else
    return false;
  return true;
}

std::string validate(const ClusterConfig& cfg)
{
  if (!(cfg.tolerance > 0.0f))
    return "tolerance must be > 0";
  if (cfg.min_points < 1)
    return "min_points must be >= 1";
  if (cfg.max_points < cfg.min_points)
    return "max_points must be >= min_points";
  if (!(cfg.dbscan_eps > 0.0f))
    return "dbscan_eps must be > 0";
  if (cfg.dbscan_min_points < 1)
    return "dbscan_min_points must be >= 1";
  return "";
}

namespace
{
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

using CellKey = uint64_t;
CellKey packCell(int64_t x, int64_t y, int64_t z)
{
  return (static_cast<uint64_t>(x + (1 << 20)) << 42) | (static_cast<uint64_t>(y + (1 << 20)) << 21) |
         static_cast<uint64_t>(z + (1 << 20));
}

/// Cell key -> cell index, open addressing with linear probing: several times faster than
/// std::unordered_map for the millions of neighbour look-ups of one sweep.
class CellTable
{
public:
  explicit CellTable(std::size_t expected)
  {
    std::size_t capacity = 16;
    while (capacity < 2 * expected)
      capacity <<= 1;
    keys_.assign(capacity, kEmpty);
    values_.resize(capacity);
    mask_ = capacity - 1;
  }

  /// The index stored for @p key, inserting @p value first when the key is new.
  int insert(CellKey key, int value)
  {
    for (std::size_t slot = hash(key) & mask_;; slot = (slot + 1) & mask_)
    {
      if (keys_[slot] == key)
        return values_[slot];
      if (keys_[slot] == kEmpty)
      {
        keys_[slot] = key;
        values_[slot] = value;
        return value;
      }
    }
  }

  /// The index stored for @p key, or -1.
  int find(CellKey key) const
  {
    for (std::size_t slot = hash(key) & mask_;; slot = (slot + 1) & mask_)
    {
      if (keys_[slot] == key)
        return values_[slot];
      if (keys_[slot] == kEmpty)
        return -1;
    }
  }

private:
  static constexpr CellKey kEmpty = ~CellKey(0);  // packCell uses 63 bits, never all ones
  static std::size_t hash(CellKey k)
  {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<std::size_t>(k);
  }
  std::vector<CellKey> keys_;
  std::vector<int> values_;
  std::size_t mask_ = 0;
};

/**
 * Cells have side tolerance / sqrt(3), so any two points of one cell are within the tolerance
 * and belong together; two cells are joined when any pair of their points is. A point's
 * neighbours within the tolerance lie at most 2 cells away along each axis, and each unordered
 * pair of cells is examined once (the half of the 5x5x5 stencil after the cell itself).
 */
void clusterEuclideanGrid(const Cloud& cloud, const ClusterConfig& cfg, Clusters& out)
{
  const std::size_t n = cloud.points.size();
  const float inv = std::sqrt(3.0f) / cfg.tolerance;
  const float tol2 = cfg.tolerance * cfg.tolerance;

  // Cell of every point; cells numbered in order of first appearance.
  CellTable table(n);
  std::vector<int> point_cell(n);
  std::vector<std::array<int32_t, 3>> cell_coord;
  cell_coord.reserve(n / 2 + 1);
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = cloud.points[i];
    const std::array<int32_t, 3> c{ static_cast<int32_t>(std::floor(p.x * inv)), static_cast<int32_t>(std::floor(p.y * inv)),
                                    static_cast<int32_t>(std::floor(p.z * inv)) };
    const int idx = table.insert(packCell(c[0], c[1], c[2]), static_cast<int>(cell_coord.size()));
    if (idx == static_cast<int>(cell_coord.size()))
      cell_coord.push_back(c);
    point_cell[i] = idx;
  }
  // Points grouped by cell (counting sort), coordinates copied alongside for cache locality.
  const std::size_t cells = cell_coord.size();
  std::vector<int> start(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    ++start[point_cell[i] + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<float> xyz(3 * n);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
    {
      const int k = fill[point_cell[i]]++;
      xyz[3 * k] = cloud.points[i].x;
      xyz[3 * k + 1] = cloud.points[i].y;
      xyz[3 * k + 2] = cloud.points[i].z;
    }
  }
  static constexpr int kHalfStencil = 62;
  std::array<std::array<int, 3>, kHalfStencil> stencil;
  {
    int k = 0;
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz)
          if (dx > 0 || (dx == 0 && (dy > 0 || (dy == 0 && dz > 0))))
            stencil[k++] = { dx, dy, dz };
  }

  DisjointSet sets(cells);
  for (std::size_t c = 0; c < cells; ++c)
  {
    const auto& base = cell_coord[c];
    for (const auto& d : stencil)
    {
      const int other = table.find(packCell(base[0] + d[0], base[1] + d[1], base[2] + d[2]));
      if (other < 0 || sets.find(other) == sets.find(static_cast<int>(c)))
        continue;
      bool linked = false;
      for (int i = start[c]; i < start[c + 1] && !linked; ++i)
      {
        const float* a = &xyz[3 * i];
        for (int j = start[other]; j < start[other + 1]; ++j)
        {
          const float* b = &xyz[3 * j];
          const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
          if (dx * dx + dy * dy + dz * dz <= tol2)
          {
            linked = true;
            break;
          }
        }
      }
      if (linked)
        sets.unite(static_cast<int>(c), other);
    }
  }

  // Clusters in order of their smallest point index.
  std::vector<int> root_to_cluster(cells, -1);
  Clusters all;
  for (std::size_t i = 0; i < n; ++i)
  {
    const int root = sets.find(point_cell[i]);
    if (root_to_cluster[root] < 0)
    {
      root_to_cluster[root] = static_cast<int>(all.size());
      all.emplace_back();
    }
    all[root_to_cluster[root]].push_back(static_cast<int>(i));
  }
  out.clear();
  for (auto& c : all)
    if (static_cast<int>(c.size()) >= cfg.min_points && static_cast<int>(c.size()) <= cfg.max_points)
      out.push_back(std::move(c));
}

/// DBSCAN labels to clusters (noise dropped; labels already follow the smallest point index),
/// then the same size filter as the grid method.
void clusterDbscan(const Cloud& cloud, const ClusterConfig& cfg, Clusters& out)
{
  std::vector<int> labels;
  dbscanLabels(cloud, cfg.dbscan_eps, cfg.dbscan_min_points, labels);
  Clusters all;
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    if (labels[i] == kDbscanNoise)
      continue;
    if (labels[i] >= static_cast<int>(all.size()))
      all.resize(labels[i] + 1);
    all[labels[i]].push_back(static_cast<int>(i));
  }
  out.clear();
  for (auto& c : all)
    if (static_cast<int>(c.size()) >= cfg.min_points && static_cast<int>(c.size()) <= cfg.max_points)
      out.push_back(std::move(c));
}
}  // namespace

void cluster(const Cloud& cloud, const ClusterConfig& cfg, Clusters& out)
{
  switch (cfg.method)
  {
    case ClusterMethod::EuclideanGrid:
      clusterEuclideanGrid(cloud, cfg, out);
      break;
    case ClusterMethod::Dbscan:
      clusterDbscan(cloud, cfg, out);
      break;
    default:
      throw std::logic_error("cluster: method not implemented");
  }
}
}  // namespace lidar_tracking
