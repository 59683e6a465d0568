/**
 * @file hungarian.cpp
 * @brief Shortest augmenting path assignment with block decomposition (see hungarian.h).
 */
#include "lidar_tracking/tracking/hungarian.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace lidar_tracking
{
namespace
{
/// Union-find over rows [0, rows) and columns [rows, rows + cols).
class DisjointSets
{
public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int a)
  {
    while (parent_[a] != a)
    {
      parent_[a] = parent_[parent_[a]];  // path halving keeps the trees flat
      a = parent_[a];
    }
    return a;
  }
  void unite(int a, int b) { parent_[find(a)] = find(b); }

private:
  std::vector<int> parent_;
};

/**
 * Dense min-cost assignment of every row to a distinct column; requires rows <= cols and a
 * finite matrix. Returns col_of_row. Dual potentials u (rows) and v (cols) keep all reduced
 * costs >= 0; each row is inserted by a Dijkstra-like search for the cheapest augmenting path.
 */
std::vector<int> solveDense(const Eigen::MatrixXd& a)
{
  const int n = static_cast<int>(a.rows());
  const int m = static_cast<int>(a.cols());
  const double inf = std::numeric_limits<double>::infinity();
  // Index 0 of the column arrays is a virtual column holding the row being inserted.
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), min_reduced(m + 1);
  std::vector<int> row_of_col(m + 1, 0), prev_col(m + 1, 0);
  std::vector<char> visited(m + 1);

  for (int row = 1; row <= n; ++row)
  {
    row_of_col[0] = row;
    int col = 0;
    std::fill(min_reduced.begin(), min_reduced.end(), inf);
    std::fill(visited.begin(), visited.end(), 0);
    do
    {
      visited[col] = 1;
      const int r = row_of_col[col];
      double delta = inf;
      int next_col = 0;
      for (int j = 1; j <= m; ++j)
      {
        if (visited[j])
          continue;
        const double reduced = a(r - 1, j - 1) - u[r] - v[j];
        if (reduced < min_reduced[j])
        {
          min_reduced[j] = reduced;
          prev_col[j] = col;
        }
        if (min_reduced[j] < delta)
        {
          delta = min_reduced[j];
          next_col = j;
        }
      }
      // Shift potentials so the cheapest frontier column becomes tight.
      for (int j = 0; j <= m; ++j)
      {
        if (visited[j])
        {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        }
        else
        {
          min_reduced[j] -= delta;
        }
      }
      col = next_col;
    } while (row_of_col[col] != 0);
    // Flip the augmenting path back to the virtual column.
    do
    {
      const int p = prev_col[col];
      row_of_col[col] = row_of_col[p];
      col = p;
    } while (col != 0);
  }

  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= m; ++j)
    if (row_of_col[j] > 0)
      col_of_row[row_of_col[j] - 1] = j - 1;
  return col_of_row;
}

bool allowed(double c, double forbidden_cost) { return std::isfinite(c) && c < forbidden_cost; }

}  // namespace

Assignment solveAssignment(const Eigen::MatrixXd& cost, double forbidden_cost)
{
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  Assignment out;

  DisjointSets sets(rows + cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      if (allowed(cost(i, j), forbidden_cost))
        sets.unite(i, rows + j);

  // Gather the members of each block, keyed by the block's root.
  std::vector<std::vector<int>> block_rows(rows + cols), block_cols(rows + cols);
  for (int i = 0; i < rows; ++i)
    block_rows[sets.find(i)].push_back(i);
  for (int j = 0; j < cols; ++j)
    block_cols[sets.find(rows + j)].push_back(j);

  for (int b = 0; b < rows + cols; ++b)
  {
    const std::vector<int>& br = block_rows[b];
    const std::vector<int>& bc = block_cols[b];
    if (br.empty() || bc.empty())
      continue;
    if (br.size() == 1 && bc.size() == 1)
    {
      out.matches.emplace_back(br[0], bc[0]);  // a lone allowed pair: nothing to decide
      continue;
    }
    // Every full assignment of a block uses min(r, c) entries, so shifting the allowed costs to
    // start at 0 changes nothing, and a forbidden stand-in larger than any possible sum of
    // allowed costs makes "fewest forbidden entries" the first priority.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i : br)
      for (int j : bc)
        if (allowed(cost(i, j), forbidden_cost))
        {
          lo = std::min(lo, cost(i, j));
          hi = std::max(hi, cost(i, j));
        }
    const bool transpose = br.size() > bc.size();
    const int n = static_cast<int>(transpose ? bc.size() : br.size());
    const int m = static_cast<int>(transpose ? br.size() : bc.size());
    const double big = 1.0 + (hi - lo) * (n + 1);
    Eigen::MatrixXd sub(n, m);
    for (int a = 0; a < n; ++a)
      for (int c = 0; c < m; ++c)
      {
        const int i = transpose ? br[c] : br[a];
        const int j = transpose ? bc[a] : bc[c];
        sub(a, c) = allowed(cost(i, j), forbidden_cost) ? cost(i, j) - lo : big;
      }
    const std::vector<int> col_of_row = solveDense(sub);
    for (int a = 0; a < n; ++a)
    {
      const int i = transpose ? br[col_of_row[a]] : br[a];
      const int j = transpose ? bc[a] : bc[col_of_row[a]];
      if (allowed(cost(i, j), forbidden_cost))
        out.matches.emplace_back(i, j);
    }
  }

  std::sort(out.matches.begin(), out.matches.end());
  std::vector<char> row_used(rows, 0), col_used(cols, 0);
  for (const auto& mt : out.matches)
  {
    row_used[mt.first] = 1;
    col_used[mt.second] = 1;
  }
  for (int i = 0; i < rows; ++i)
    if (!row_used[i])
      out.unmatched_rows.push_back(i);
  for (int j = 0; j < cols; ++j)
    if (!col_used[j])
      out.unmatched_cols.push_back(j);
  return out;
}

}  // namespace lidar_tracking
