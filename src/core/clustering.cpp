#include "lidar_tracking/core/clustering.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace lidar_tracking
{
bool parseClusterMethod(const std::string& name, ClusterMethod& out)
{
  if (name == "euclidean_grid")
    out = ClusterMethod::EuclideanGrid;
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

/**
 * Cells have side tolerance / sqrt(3), so any two points of one cell are within the tolerance
 * and belong together; two cells are joined when any pair of their points is. A point's
 * neighbours within the tolerance lie at most 2 cells away along each axis.
 */
void clusterEuclideanGrid(const Cloud& cloud, const ClusterConfig& cfg, Clusters& out)
{
  const std::size_t n = cloud.points.size();
  const float cell = cfg.tolerance / std::sqrt(3.0f);
  const float inv = 1.0f / cell;
  const float tol2 = cfg.tolerance * cfg.tolerance;

  std::vector<std::array<int64_t, 3>> coord(n);
  std::unordered_map<CellKey, int> cell_index;
  cell_index.reserve(n);
  std::vector<std::vector<int>> cell_points;
  std::vector<int> point_cell(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = cloud.points[i];
    coord[i] = { static_cast<int64_t>(std::floor(p.x * inv)), static_cast<int64_t>(std::floor(p.y * inv)),
                 static_cast<int64_t>(std::floor(p.z * inv)) };
    const auto it = cell_index.emplace(packCell(coord[i][0], coord[i][1], coord[i][2]), static_cast<int>(cell_points.size()));
    if (it.second)
      cell_points.emplace_back();
    cell_points[it.first->second].push_back(static_cast<int>(i));
    point_cell[i] = it.first->second;
  }

  DisjointSet sets(cell_points.size());
  for (std::size_t c = 0; c < cell_points.size(); ++c)
  {
    const auto& base = coord[cell_points[c][0]];
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz)
        {
          const auto it = cell_index.find(packCell(base[0] + dx, base[1] + dy, base[2] + dz));
          if (it == cell_index.end() || it->second <= static_cast<int>(c))
            continue;  // each unordered pair once
          const int other = it->second;
          if (sets.find(other) == sets.find(static_cast<int>(c)))
            continue;
          bool linked = false;
          for (int i : cell_points[c])
          {
            for (int j : cell_points[other])
            {
              const auto& a = cloud.points[i];
              const auto& b = cloud.points[j];
              const float ddx = a.x - b.x, ddy = a.y - b.y, ddz = a.z - b.z;
              if (ddx * ddx + ddy * ddy + ddz * ddz <= tol2)
              {
                linked = true;
                break;
              }
            }
            if (linked)
              break;
          }
          if (linked)
            sets.unite(static_cast<int>(c), other);
        }
  }

  std::unordered_map<int, int> root_to_cluster;
  Clusters all;
  for (std::size_t i = 0; i < n; ++i)
  {
    const int root = sets.find(point_cell[i]);
    const auto it = root_to_cluster.emplace(root, static_cast<int>(all.size()));
    if (it.second)
      all.emplace_back();
    all[it.first->second].push_back(static_cast<int>(i));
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
  }
}
}  // namespace lidar_tracking
