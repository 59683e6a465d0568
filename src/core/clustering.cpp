#include "lidar_tracking/core/clustering.h"

#include "lidar_tracking/core/disjoint_set.h"
#include "lidar_tracking/core/floor_to_int.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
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
  if (!(cfg.range_factor >= 0.0f) || cfg.range_factor > 1.0f)
    return "range_factor must be in [0, 1]";
  if (!(cfg.scan_line_max_step >= 0.0f))
    return "scan_line_max_step must be >= 0 (0 = off)";
  if (!(cfg.scan_line_range_factor >= 0.0f) || cfg.scan_line_range_factor > 1.0f)
    return "scan_line_range_factor must be in [0, 1] (0 = off)";
  if (!(cfg.scan_line_step_tolerance >= 0.0f) || cfg.scan_line_step_tolerance > 1.0f)
    return "scan_line_step_tolerance must be in [0, 1]";
  if (cfg.scan_line_max_points < 1)
    return "scan_line_max_points must be >= 1";
  if (!(cfg.dbscan_eps > 0.0f))
    return "dbscan_eps must be > 0";
  if (cfg.dbscan_min_points < 1)
    return "dbscan_min_points must be >= 1";
  return "";
}

namespace
{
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

/// Working memory of joinScanLines.
struct ScanLineScratch
{
  std::vector<std::array<int, 2>> last;  // the last two points of each ring
  std::vector<std::array<int, 3>> triples;  // the evenly spaced triples found
};

/// Working memory of the grid clustering, kept per thread from sweep to sweep: a sweep's dozen
/// arrays of tens of thousands of entries are otherwise allocated, zeroed and page-faulted anew.
struct GridWorkspace
{
  struct Cell
  {
    int begin, end, z;
    float lo[3], hi[3];
  };
  struct Neighbour
  {
    int from, end;  // the neighbour column's cells still in reach, [from, end)
    int reach;      // the column offset's Chebyshev radius: reached by cells of that radius or more
  };
  std::vector<int> point_col, point_z, col_start, order, by_z, zstart, fill, col_first_cell, point_cell, cell_radius,
      cell_z, cell_of, slot, neighbour_col;
  std::vector<uint8_t> whole;
  std::vector<int*> next;
  std::vector<std::array<int32_t, 2>> col_xy;
  std::vector<float> xyz, cell_threshold;
  std::vector<Cell> cells;
  std::vector<Neighbour> neighbours;
  ScanLineScratch scan_line;
  std::vector<int> dense_index;       // DenseColumns' array, all -1 between sweeps
  std::vector<uint64_t> dense_bits;  // and its occupancy bits, all 0 between sweeps
  bool dense_clean = true;            // false while a sweep is using dense_index
  DisjointSet sets{ 0 };
};

GridWorkspace& gridWorkspace()
{
  thread_local GridWorkspace ws;
  return ws;
}

/**
 * Column (x-y cell) -> column index as a dense array over the cloud's bounding rectangle in
 * cells, padded by the largest neighbour reach so that a look-up needs no bounds test: one read
 * per look-up instead of a hashed probe. Used when the padded rectangle holds at most
 * kMaxDenseCells cells or 16 per point (the hash table takes over for clouds spread wider). The
 * array lives in the workspace; the columns used are reset to -1 afterwards.
 */
class DenseColumns
{
public:
  static constexpr int64_t kMaxDenseCells = int64_t(1) << 22;
  static bool fits(int64_t nx, int64_t ny, std::size_t points)
  {
    return nx * ny <= std::max<int64_t>(kMaxDenseCells, 16 * static_cast<int64_t>(points));
  }
  DenseColumns(int32_t x0, int32_t y0, int32_t nx, int32_t ny, std::vector<int>& index, std::vector<uint64_t>& bits,
               bool& clean)
    : x0_(x0), y0_(y0), nx_(nx), ny_(ny), index_(index), bits_(bits), clean_(clean)
  {
    if (!clean_)  // a sweep before this one did not finish: start from scratch
    {
      std::fill(index_.begin(), index_.end(), -1);
      std::fill(bits_.begin(), bits_.end(), 0);
    }
    clean_ = false;
    const std::size_t size = static_cast<std::size_t>(nx) * ny;
    if (index_.size() < size)
      index_.resize(size, -1);
    const std::size_t words = size / 64 + 2;  // a word to spare for forEachInRow()'s unaligned read
    if (bits_.size() < words)
      bits_.resize(words, 0);
  }
  int insert(int32_t x, int32_t y, int value)
  {
    const std::size_t at = slot(x, y);
    int& entry = index_[at];
    if (entry < 0)
    {
      entry = value;
      bits_[at >> 6] |= uint64_t(1) << (at & 63);
    }
    return entry;
  }
  /// Only for cells within the padding of an inserted one (see the constructor's caller).
  int find(int32_t x, int32_t y) const { return index_[slot(x, y)]; }
  /**
   * f(k, column) for every occupied cell (x, y0 + k), k in [0, count), in order of k: the
   * occupancy of up to 57 cells of a row is one unaligned 64-bit read of the bits, and a
   * column's neighbourhood is mostly empty. Same padding rule as find().
   */
  template <class F>
  void forEachInRow(int32_t x, int32_t y0, int count, F&& f) const
  {
    const std::size_t at = slot(x, y0);
    if (count > 57)
    {
      for (int k = 0; k < count; ++k)
        if (index_[at + k] >= 0)
          f(k, index_[at + k]);
      return;
    }
    // Bit i of the bitmap is bit i % 8 of its byte i / 8 on a little-endian machine, so eight
    // bytes read from byte at / 8 hold bits at - at % 8 onwards in order.
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the occupancy bits are read as little-endian words");
    uint64_t word;
    std::memcpy(&word, reinterpret_cast<const unsigned char*>(bits_.data()) + (at >> 3), sizeof word);
    word = (word >> (at & 7)) & ((uint64_t(1) << count) - 1);
    for (; word; word &= word - 1)
    {
      const int k = __builtin_ctzll(word);
      f(k, index_[at + k]);
    }
  }
  /// Back to all -1 (and no bits) for the next sweep: only the inserted columns were set.
  void reset(const std::vector<std::array<int32_t, 2>>& inserted)
  {
    for (const auto& xy : inserted)
    {
      const std::size_t at = slot(xy[0], xy[1]);
      index_[at] = -1;
      bits_[at >> 6] = 0;
    }
    clean_ = true;
  }

private:
  std::size_t slot(int32_t x, int32_t y) const { return static_cast<std::size_t>(x - x0_) * ny_ + (y - y0_); }
  int32_t x0_, y0_, nx_, ny_;
  std::vector<int>& index_;
  std::vector<uint64_t>& bits_;
  bool& clean_;
};

/// The hash table with the same interface, for clouds too spread out for DenseColumns.
class HashedColumns
{
public:
  explicit HashedColumns(std::size_t expected) : table_(expected) {}
  int insert(int32_t x, int32_t y, int value) { return table_.insert(packCell(x, y, 0), value); }
  int find(int32_t x, int32_t y) const { return table_.find(packCell(x, y, 0)); }
  template <class F>
  void forEachInRow(int32_t x, int32_t y0, int count, F&& f) const
  {
    for (int k = 0; k < count; ++k)
    {
      const int found = find(x, y0 + k);
      if (found >= 0)
        f(k, found);
    }
  }
  void reset(const std::vector<std::array<int32_t, 2>>&) {}

private:
  CellTable table_;
};

/**
 * The scan-line join: a surface seen at a grazing angle (a parked car's side 2 m beside the
 * sensor's line of sight) is sampled along the beam, the points of one ring lying farther apart
 * than the tolerance (0.65 m at 20 m, 2 m at 35 m with a 0.17 deg column step) while every ring
 * repeats the same spacing; each column then becomes a cluster of its own. Three points that
 * follow each other in one ring (cloud order: the driver's firing order, which the stages keep)
 * join when the steps a -> b and b -> c are longer than the tolerance, at most
 * max(scan_line_max_step, scan_line_range_factor * b's horizontal range: the column spacing grows
 * with range), and equal within scan_line_step_tolerance of the longer: the points lie
 * evenly on a straight line, which is what a flat surface gives at equal angle steps. A depth
 * jump (the far end of a car to the car behind it, an object to the wall behind) is one long
 * step between two short ones and is not joined. Evenly spaced points on a line are joined even
 * with removed points between them (a car side's dark, missed returns; also a row of evenly
 * spaced posts, which then is one object, a fence). Requiring adjacent columns as well changed
 * nothing on the simulator and lost some of KITTI's joins (HOTA 0.689 -> 0.665 at 1.5 column steps, 0.669 at 2.5). Each join
 * keeps the joined set within scan_line_max_points. Points without a ring (kRingUnknown) are
 * skipped. @p cell_of is every point's cell, whose set in @p sets is joined; @p set_size holds
 * the point count of every set at its root and is kept so.
 */
void joinScanLines(const Cloud& cloud, const ClusterConfig& cfg, ScanLineScratch& scratch, const std::vector<int>& cell_of,
                   std::vector<int>& set_size, DisjointSet& sets)
{
  const std::size_t n = cloud.points.size();
  const float min2 = cfg.tolerance * cfg.tolerance;
  const float max2 = cfg.scan_line_max_step * cfg.scan_line_max_step;
  const float rel2 = cfg.scan_line_step_tolerance * cfg.scan_line_step_tolerance;
  const float range2 = cfg.scan_line_range_factor * cfg.scan_line_range_factor;
  // The evenly spaced triples first: few per sweep, most points fail the first test.
  auto& last = scratch.last;
  auto& triples = scratch.triples;
  last.clear();
  triples.clear();
  // The last two points of the current ring are kept in la, lb (a cloud by ring, as KITTI's,
  // changes ring once a ring; one in firing order, every point), last[] holds the other rings'.
  uint16_t ring = kRingUnknown;
  int la = -1, lb = -1;
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& c = cloud.points[i];
    if (c.ring != ring)
    {
      if (c.ring == kRingUnknown)
        continue;
      if (ring != kRingUnknown)
        last[ring] = { la, lb };
      if (c.ring >= last.size())
        last.resize(static_cast<std::size_t>(c.ring) + 1, { -1, -1 });
      ring = c.ring;
      la = last[ring][0], lb = last[ring][1];
    }
    const int a = la, b = lb;
    la = lb, lb = static_cast<int>(i);
    if (a < 0)
      continue;
    const auto& pb = cloud.points[b];
    const float s2x = c.x - pb.x, s2y = c.y - pb.y, s2z = c.z - pb.z;
    const float l2 = s2x * s2x + s2y * s2y + s2z * s2z;
    const float step2 = std::max(max2, range2 * (pb.x * pb.x + pb.y * pb.y));  // longest step at b's range
    if (l2 <= min2 || l2 > step2)
      continue;
    const auto& pa = cloud.points[a];
    const float s1x = pb.x - pa.x, s1y = pb.y - pa.y, s1z = pb.z - pa.z;
    const float l1 = s1x * s1x + s1y * s1y + s1z * s1z;
    if (l1 <= min2 || l1 > step2)
      continue;
    const float dx = s2x - s1x, dy = s2y - s1y, dz = s2z - s1z;
    if (dx * dx + dy * dy + dz * dz > rel2 * std::max(l1, l2))
      continue;
    triples.push_back({ a, b, static_cast<int>(i) });
  }
  // The joins: each keeps the joined set within scan_line_max_points, so that a car's side is
  // joined up but a wall is not extended through its gaps to whatever lies along its line.
  const auto join = [&](int p, int q) {
    const int rp = sets.find(cell_of[p]), rq = sets.find(cell_of[q]);
    if (rp == rq || set_size[rp] + set_size[rq] > cfg.scan_line_max_points)
      return;
    sets.unite(rp, rq);
    set_size[std::min(rp, rq)] += set_size[std::max(rp, rq)];
  };
  for (const auto& t : triples)
  {
    join(t[0], t[1]);
    join(t[1], t[2]);
  }
}

/**
 * Clusters of point groups in one pass over the points: @p group_of(i) is point i's group (< 0:
 * none) and @p size[g] the point count of group g. Clusters come out ordered by their smallest
 * point index, each with its points in increasing order; groups outside [min_points, max_points]
 * are dropped. @p slot and @p next are scratch.
 */
template <class GroupOf>
void clustersOfGroups(std::size_t n, GroupOf group_of, const std::vector<int>& size, int min_points, int max_points,
                      std::vector<int>& slot, std::vector<int*>& next, Clusters& out)
{
  constexpr int kUnseen = -1, kDropped = -2;
  slot.assign(size.size(), kUnseen);
  next.clear();
  out.clear();
  for (std::size_t i = 0; i < n; ++i)
  {
    const int g = group_of(i);
    if (g < 0)
      continue;
    int s = slot[g];
    if (s == kUnseen)
    {
      s = kDropped;
      if (size[g] >= min_points && size[g] <= max_points)
      {
        s = static_cast<int>(out.size());
        out.emplace_back(static_cast<std::size_t>(size[g]));  // each kept cluster allocated once
        next.push_back(out.back().data());
      }
      slot[g] = s;
    }
    if (s >= 0)
      *next[s]++ = static_cast<int>(i);
  }
}

/// The clusters of the cell sets: every point's cell (@p cell_of), the sets' point counts at
/// their roots (@p set_size).
void clustersFromCells(const std::vector<int>& cell_of, const std::vector<int>& set_size, DisjointSet& sets,
                       int min_points, int max_points, std::vector<int>& slot, std::vector<int*>& next, Clusters& out)
{
  sets.flatten();  // every cell's parent is its root
  const std::vector<int>& root = sets.parent;
  clustersOfGroups(cell_of.size(), [&](std::size_t i) { return root[cell_of[i]]; }, set_size, min_points, max_points,
                   slot, next, out);
}

/**
 * Cells have side tolerance / sqrt(3), so any two points of one cell are within the tolerance
 * and belong together; two cells are joined when any pair of their points is. Cells are kept
 * per vertical column (x-y cell) sorted by z, so a neighbourhood costs one look-up per column
 * (in @p columns: a dense array or a hash table) instead of one per cell, and the occupied
 * neighbour columns are listed once per column for all of its cells. A point's neighbours
 * within a threshold t lie at most ceil(t / side) cells away along each axis (2 at the base
 * tolerance, more for far cells when the threshold grows with range); each unordered pair of
 * cells is examined once. The cells' bounding boxes settle most pairs without looking at their
 * points: too far apart, or so close that every pair of points is within the threshold. The
 * cells of successive points of the cloud within the tolerance are joined first, then each
 * column's own cells; two columns that are then each one set and already in the same set (a
 * wall's, a car's neighbouring columns, joined through others) are not looked at cell by cell.
 * The partition does not depend on the order of the unions, so none of this changes the
 * clusters.
 */
template <class Columns>
void clusterEuclideanGrid(const Cloud& cloud, const ClusterConfig& cfg, float cell_inv, Columns& columns,
                          GridWorkspace& ws, Clusters& out)
{
  using Cell = GridWorkspace::Cell;
  using Neighbour = GridWorkspace::Neighbour;
  const std::size_t n = cloud.points.size();
  const float side = cfg.tolerance / std::sqrt(3.0f);
  const float inv = 1.0f / side;

  // Column of every point (numbered in order of first appearance) and its z cell.
  auto& point_col = ws.point_col;
  auto& point_z = ws.point_z;
  auto& col_xy = ws.col_xy;
  point_col.resize(n), point_z.resize(n);
  col_xy.clear();
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = cloud.points[i];
    const int32_t cx = floorToInt(p.x * cell_inv), cy = floorToInt(p.y * cell_inv);
    const int idx = columns.insert(cx, cy, static_cast<int>(col_xy.size()));
    if (idx == static_cast<int>(col_xy.size()))
      col_xy.push_back({ cx, cy });
    point_col[i] = idx;
    point_z[i] = floorToInt(p.z * cell_inv);
  }
  // Points sorted by column, then by z cell inside a column: two counting sorts (z first, then a
  // stable one by column), coordinates and z cells copied alongside for cache locality.
  const std::size_t ncol = col_xy.size();
  auto& col_start = ws.col_start;  // first sorted position of every column
  col_start.assign(ncol + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    ++col_start[point_col[i] + 1];
  std::partial_sum(col_start.begin(), col_start.end(), col_start.begin());
  auto& order = ws.order;
  order.resize(n);
  {
    int zmin = 0, zmax = -1;
    if (n > 0)
    {
      const auto mm = std::minmax_element(point_z.begin(), point_z.end());
      zmin = *mm.first;
      zmax = *mm.second;
    }
    auto& by_z = ws.by_z;
    by_z.resize(n);
    if (static_cast<int64_t>(zmax) - zmin < (1 << 20))
    {
      auto& zstart = ws.zstart;
      zstart.assign(static_cast<std::size_t>(zmax - zmin) + 2, 0);
      for (std::size_t i = 0; i < n; ++i)
        ++zstart[point_z[i] - zmin + 1];
      std::partial_sum(zstart.begin(), zstart.end(), zstart.begin());
      for (std::size_t i = 0; i < n; ++i)
        by_z[zstart[point_z[i] - zmin]++] = static_cast<int>(i);
    }
    else  // absurd z extent: a comparison sort instead of a huge histogram
    {
      std::iota(by_z.begin(), by_z.end(), 0);
      std::stable_sort(by_z.begin(), by_z.end(), [&](int a, int b) { return point_z[a] < point_z[b]; });
    }
    auto& fill = ws.fill;
    fill.assign(col_start.begin(), col_start.end() - 1);
    for (int i : by_z)
      order[fill[point_col[i]]++] = i;
  }
  auto& xyz = ws.xyz;
  xyz.resize(3 * n);
  auto& sorted_z = ws.by_z;  // by_z is done with: the z cell of every sorted point
  for (std::size_t k = 0; k < n; ++k)
  {
    const int i = order[k];
    const auto& p = cloud.points[i];
    xyz[3 * k] = p.x, xyz[3 * k + 1] = p.y, xyz[3 * k + 2] = p.z;
    sorted_z[k] = point_z[i];
  }
  // Cells: runs of equal z inside a column, with their bounding boxes. The storage holds a cell
  // per point at most and only grows (no per-cell push_back); ncells are used.
  auto& cell_store = ws.cells;
  if (cell_store.size() < n)
    cell_store.resize(n);
  Cell* const cells = cell_store.data();
  int ncells = 0;
  auto& col_first_cell = ws.col_first_cell;
  col_first_cell.resize(ncol + 2);
  auto& sorted_cell = ws.point_cell;  // cell of every sorted point
  sorted_cell.resize(n);
  for (std::size_t c = 0; c < ncol; ++c)
  {
    col_first_cell[c] = ncells;
    for (int k = col_start[c]; k < col_start[c + 1]; ++k)
    {
      const int z = sorted_z[k];
      const float* q = &xyz[3 * k];
      if (ncells == col_first_cell[c] || cells[ncells - 1].z != z)
        cells[ncells++] = { k, k, z, { q[0], q[1], q[2] }, { q[0], q[1], q[2] } };
      Cell& cell = cells[ncells - 1];
      cell.end = k + 1;
      for (int a = 0; a < 3; ++a)
        cell.lo[a] = std::min(cell.lo[a], q[a]), cell.hi[a] = std::max(cell.hi[a], q[a]);
      sorted_cell[k] = ncells - 1;
    }
  }
  col_first_cell[ncol] = col_first_cell[ncol + 1] = ncells;  // ncol: an empty sentinel

  // Threshold of a cell: max(tolerance, range_factor * range of the cell's nearest corner).
  const auto threshold = [&](const Cell& cell) {
    if (cfg.range_factor <= 0.0f)
      return cfg.tolerance;
    const float x = std::max(0.0f, std::max(cell.lo[0], -cell.hi[0]));
    const float y = std::max(0.0f, std::max(cell.lo[1], -cell.hi[1]));
    return std::max(cfg.tolerance, cfg.range_factor * std::sqrt(x * x + y * y));
  };
  DisjointSet& sets = ws.sets;
  sets.reset(static_cast<std::size_t>(ncells));
  const auto linked = [&](const Cell& a, const Cell& b, float t2) {
    float dmin = 0.0f, dmax = 0.0f;
    for (int k = 0; k < 3; ++k)
    {
      const float gap = std::max(0.0f, std::max(a.lo[k] - b.hi[k], b.lo[k] - a.hi[k]));
      const float span = std::max(a.hi[k] - b.lo[k], b.hi[k] - a.lo[k]);
      dmin += gap * gap;
      dmax += span * span;
    }
    if (dmin > t2)
      return false;
    if (dmax <= t2)
      return true;
    for (int i = a.begin; i < a.end; ++i)
    {
      const float* p = &xyz[3 * i];
      for (int j = b.begin; j < b.end; ++j)
      {
        const float* q = &xyz[3 * j];
        const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        if (dx * dx + dy * dy + dz * dz <= t2)
          return true;
      }
    }
    return false;
  };
  auto& cell_threshold = ws.cell_threshold;
  auto& cell_radius = ws.cell_radius;
  auto& cell_z = ws.cell_z;  // the cells' z, apart from the rest for the scans below
  cell_threshold.resize(ncells), cell_radius.resize(ncells), cell_z.resize(ncells);
  for (int c = 0; c < ncells; ++c)
  {
    cell_z[c] = cells[c].z;
    cell_threshold[c] = threshold(cells[c]);
    cell_radius[c] = std::max(2, static_cast<int>(std::ceil(cell_threshold[c] * inv - 1e-4f)));
  }
  // A pair of cells a, b (b in a's half neighbourhood): joined when linked. root_a is a's root,
  // kept current by the caller: only this pair's union changes a's set while a is processed.
  // True when the pair joined two sets.
  const auto tryPair = [&](int ci, int cj, int& root_a) {
    // Most candidates are in a's set already, most of those one step below its root.
    if (sets.parent[cj] == root_a)
      return false;
    const int root_b = sets.find(cj);
    if (root_b == root_a)
      return false;
    const float t = std::min(cell_threshold[ci], cell_threshold[cj]);
    if (!linked(cells[ci], cells[cj], t * t))
      return false;
    sets.unite(root_a, root_b);
    root_a = std::min(root_a, root_b);  // unite() roots the set at its smallest member
    return true;
  };
  // Every point's cell. Two points that follow each other in the cloud (a ring's neighbours in a
  // driver's firing order) within the tolerance are linked at any threshold: their cells are
  // joined before any cell pair is looked at, which leaves more columns whole and already in
  // one set below (half the pair tests of a KITTI sweep). Any cloud order gives the same
  // clusters, only more slowly when successive points are not neighbours.
  auto& cell_of = ws.cell_of;
  cell_of.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    cell_of[order[k]] = sorted_cell[k];
  {
    const float t2 = cfg.tolerance * cfg.tolerance;
    int root = -1;  // the set of point i - 1 while the chain of links goes on, else -1
    for (std::size_t i = 1; i < n; ++i)
    {
      const auto& p = cloud.points[i - 1];
      const auto& q = cloud.points[i];
      const float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
      if (!(dx * dx + dy * dy + dz * dz <= t2))
      {
        root = -1;
        continue;
      }
      if (root < 0)
        root = sets.find(cell_of[i - 1]);
      const int b = cell_of[i];
      if (b == root || sets.parent[b] == root)  // most often: the same cell, or one below the root
        continue;
      const int root_b = sets.find(b);
      sets.unite(root, root_b);
      root = std::min(root, root_b);  // unite() roots the set at its smallest member
    }
  }
  // Each column's own cells first (a cell and those above it in reach). A column whose cells are
  // then one set (most: a wall's, a car's) is "whole": a pair of whole columns already in one
  // set needs no look at their cells.
  auto& whole = ws.whole;
  whole.assign(ncol + 2, 0);
  for (std::size_t col = 0; col < ncol; ++col)
  {
    const int first = col_first_cell[col], last = col_first_cell[col + 1];
    for (int ci = first; ci < last; ++ci)
    {
      int root_a = sets.find(ci);
      for (int cj = ci + 1; cj < last && cell_z[cj] <= cells[ci].z + cell_radius[ci]; ++cj)
        tryPair(ci, cj, root_a);
    }
    const int root = sets.find(first);
    bool one = true;
    for (int ci = first + 1; ci < last && one; ++ci)
      one = sets.find(ci) == root;
    whole[col] = one;
  }
  // Then per column, its occupied neighbour columns in the half neighbourhood within the
  // largest radius of its cells (rows dx = 0 .. radius, dy > 0 in row 0): the column's cells,
  // the offset's Chebyshev radius (reached by cells of that radius or more) and the first cell
  // of that column still in reach. The order of the pairs does not change the sets.
  auto& neighbours = ws.neighbours;
  auto& neighbour_col = ws.neighbour_col;
  for (std::size_t col = 0; col < ncol; ++col)
  {
    const auto& xy = col_xy[col];
    const int first = col_first_cell[col], last = col_first_cell[col + 1];
    const int col_radius = *std::max_element(cell_radius.begin() + first, cell_radius.begin() + last);
    const std::size_t half = static_cast<std::size_t>(col_radius) * (2 * col_radius + 2);
    if (neighbours.size() < half)
      neighbours.resize(half), neighbour_col.resize(half);
    // A whole column skips the whole neighbour columns already in its set.
    const bool col_whole = whole[col];
    const int col_root = col_whole ? sets.find(first) : -1;
    std::size_t occupied = 0;
    for (int dx = 0; dx <= col_radius; ++dx)
    {
      const int dy0 = dx == 0 ? 1 : -col_radius;
      columns.forEachInRow(xy[0] + dx, xy[1] + dy0, col_radius - dy0 + 1, [&](int k, int other) {
        const int from = col_first_cell[other];
        if (col_whole && whole[other] &&
            (from == col_root || sets.parent[from] == col_root || sets.find(from) == col_root))
          return;
        neighbours[occupied] = { from, col_first_cell[other + 1], std::max(dx, std::abs(dy0 + k)) };
        neighbour_col[occupied++] = other;
      });
    }
    for (int ci = first; ci < last && occupied > 0; ++ci)
    {
      const int z = cells[ci].z, radius = cell_radius[ci];
      int root_a = sets.find(ci);
      for (std::size_t m = 0; m < occupied; ++m)
      {
        Neighbour& nb = neighbours[m];
        if (nb.reach > radius)
          continue;
        // Both columns are sorted by z and a's z only grows: the neighbour column's cells below
        // reach of this column's cells are skipped once, not once per cell of a tall column.
        const int end = nb.end;
        while (nb.from < end && cell_z[nb.from] < z - col_radius)
          ++nb.from;
        bool joined = false;
        for (int cj = nb.from; cj < end && cell_z[cj] <= z + radius; ++cj)
          joined |= tryPair(ci, cj, root_a);
        // Two whole columns just joined: every pair of their cells is in one set now.
        if (joined && col_whole && whole[neighbour_col[m]])
          nb.end = nb.from;
      }
    }
  }
  columns.reset(col_xy);
  // The sets' point counts at their roots, the scan-line joins, the clusters.
  auto& set_size = ws.cell_z;  // done with
  set_size.assign(ncells, 0);
  sets.flatten();
  for (int c = 0; c < ncells; ++c)
    set_size[sets.parent[c]] += cells[c].end - cells[c].begin;
  if (cfg.scan_line_max_step > 0.0f)
    joinScanLines(cloud, cfg, ws.scan_line, cell_of, set_size, sets);
  clustersFromCells(cell_of, set_size, sets, cfg.min_points, cfg.max_points, ws.slot, ws.next, out);
}

/// The x-y bounds of the cells, then the grid clustering with a dense column index when the
/// cloud's extent allows, else the hash table; the cells are computed with the same scale.
void clusterEuclideanGrid(const Cloud& cloud, const ClusterConfig& cfg, Clusters& out)
{
  const std::size_t n = cloud.points.size();
  const float inv = std::sqrt(3.0f) / cfg.tolerance;
  GridWorkspace& ws = gridWorkspace();
  // The cells' x-y bounds from the points' (floor of a product is monotone in the point).
  float x0 = std::numeric_limits<float>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& p : cloud.points)
  {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  // The dense index reaches `pad` cells beyond them on every side: no neighbour look-up leaves it
  // (a cell's reach is ceil(threshold / side), its threshold at most range_factor times the
  // farthest point's horizontal range, or the tolerance).
  const double far = std::hypot(std::max<double>(std::abs(x0), std::abs(x1)), std::max<double>(std::abs(y0), std::abs(y1)));
  const double max_threshold = std::max<double>(cfg.tolerance, cfg.range_factor > 0.0f ? cfg.range_factor * far : 0.0);
  const int64_t pad = static_cast<int64_t>(std::min(std::ceil(max_threshold * inv) + 1.0, double(1 << 24)));
  const int64_t lo[2] = { n ? static_cast<int64_t>(std::floor(x0 * inv)) - pad : 0, n ? static_cast<int64_t>(std::floor(y0 * inv)) - pad : 0 };
  const int64_t hi[2] = { n ? static_cast<int64_t>(std::floor(x1 * inv)) + pad : 0, n ? static_cast<int64_t>(std::floor(y1 * inv)) + pad : 0 };
  const int64_t nx = n ? hi[0] - lo[0] + 1 : 0, ny = n ? hi[1] - lo[1] + 1 : 0;
  if (n && DenseColumns::fits(nx, ny, n) && lo[0] >= INT32_MIN && lo[1] >= INT32_MIN && hi[0] <= INT32_MAX && hi[1] <= INT32_MAX)
  {
    DenseColumns columns(static_cast<int32_t>(lo[0]), static_cast<int32_t>(lo[1]), static_cast<int32_t>(nx),
                         static_cast<int32_t>(ny), ws.dense_index, ws.dense_bits, ws.dense_clean);
    clusterEuclideanGrid(cloud, cfg, inv, columns, ws, out);
  }
  else
  {
    HashedColumns columns(n);
    clusterEuclideanGrid(cloud, cfg, inv, columns, ws, out);
  }
}
}  // namespace

void clustersFromLabels(const std::vector<int>& labels, int min_points, int max_points, Clusters& out)
{
  int max_label = -1;
  for (int l : labels)
    max_label = std::max(max_label, l);
  std::vector<int> count(static_cast<std::size_t>(max_label + 1), 0);
  for (int l : labels)
    if (l >= 0)
      ++count[l];
  std::vector<int> slot;
  std::vector<int*> next;
  clustersOfGroups(labels.size(), [&](std::size_t i) { return labels[i]; }, count, min_points, max_points, slot, next,
                   out);
}

/// DBSCAN labels to clusters (noise dropped), then the same size filter as the grid method.
static void clusterDbscan(const Cloud& cloud, const ClusterConfig& cfg, Clusters& out)
{
  std::vector<int> labels;
  dbscanLabels(cloud, cfg.dbscan_eps, cfg.dbscan_min_points, labels);
  clustersFromLabels(labels, cfg.min_points, cfg.max_points, out);
}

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
  }
}
}  // namespace lidar_tracking
