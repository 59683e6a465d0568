#include "lidar_tracking/bench/adjusted_rand_index.h"

#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace lidar_tracking
{
namespace bench
{
namespace
{
/// n choose 2, exact in 64 bits for any cloud that fits in memory.
inline int64_t pairs(int64_t n) { return n * (n - 1) / 2; }

struct PairHash
{
  std::size_t operator()(const std::pair<int64_t, int64_t>& p) const
  {
    return std::hash<int64_t>()(p.first * 0x9E3779B97F4A7C15ULL ^ static_cast<uint64_t>(p.second));
  }
};
}  // namespace

double adjustedRandIndex(const std::vector<int64_t>& a, const std::vector<int64_t>& b)
{
  if (a.size() != b.size())
    throw std::invalid_argument("adjustedRandIndex: labelings have different lengths");
  const int64_t n = static_cast<int64_t>(a.size());
  if (n < 2)
    return 1.0;

  // Contingency table (sparse) and its margins.
  std::unordered_map<std::pair<int64_t, int64_t>, int64_t, PairHash> cells;
  std::unordered_map<int64_t, int64_t> rows, cols;
  cells.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    ++cells[{ a[i], b[i] }];
    ++rows[a[i]];
    ++cols[b[i]];
  }
  int64_t index = 0, sum_rows = 0, sum_cols = 0;
  for (const auto& c : cells)
    index += pairs(c.second);
  for (const auto& r : rows)
    sum_rows += pairs(r.second);
  for (const auto& c : cols)
    sum_cols += pairs(c.second);

  // Products of pair counts overflow 64 bits for large clouds: do the rest in long double.
  const long double total = static_cast<long double>(pairs(n));
  const long double expected = static_cast<long double>(sum_rows) * static_cast<long double>(sum_cols) / total;
  const long double max_index = 0.5L * (static_cast<long double>(sum_rows) + static_cast<long double>(sum_cols));
  const long double denom = max_index - expected;
  if (denom == 0.0L)
    return 1.0;  // both trivial in the same way (see header)
  return static_cast<double>((static_cast<long double>(index) - expected) / denom);
}

std::vector<int64_t> labelsFromClusters(std::size_t num_points, const std::vector<std::vector<int>>& clusters)
{
  std::vector<int64_t> labels(num_points, -1);
  for (std::size_t k = 0; k < clusters.size(); ++k)
    for (int i : clusters[k])
    {
      if (i < 0 || static_cast<std::size_t>(i) >= num_points)
        throw std::out_of_range("labelsFromClusters: point index outside the cloud");
      labels[i] = static_cast<int64_t>(k);
    }
  const int64_t first_singleton = static_cast<int64_t>(clusters.size());
  for (std::size_t i = 0; i < num_points; ++i)
    if (labels[i] < 0)
      labels[i] = first_singleton + static_cast<int64_t>(i);
  return labels;
}
}  // namespace bench
}  // namespace lidar_tracking
