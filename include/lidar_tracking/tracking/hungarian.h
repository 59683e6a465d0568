/**
 * @file hungarian.h
 * @brief Minimum-cost assignment (shortest augmenting path Hungarian method) on rectangular
 *        cost matrices with forbidden entries.
 */
#pragma once

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace lidar_tracking
{
/**
 * @brief Result of solveAssignment(): matched (row, col) pairs and what was left over.
 *
 * matches are sorted by row; unmatched_rows / unmatched_cols are sorted ascending.
 */
struct Assignment
{
  std::vector<std::pair<int, int>> matches;
  std::vector<int> unmatched_rows;
  std::vector<int> unmatched_cols;
};

/**
 * @brief Minimum-cost assignment on a rectangular cost matrix.
 *
 * Entries >= forbidden_cost (and non-finite entries) are never assigned. Among all assignments
 * that use only allowed entries, the result has the largest number of matches and, among
 * those, the smallest total cost (the usual gated-association objective: a pair is never left
 * unmatched just to make the sum smaller).
 *
 * The matrix is first split into independent blocks (connected components of allowed entries),
 * so well separated objects cost O(1) each; every block is solved by the Jonker-Volgenant style
 * shortest augmenting path method with dual potentials, O(n^2 m).
 *
 * @param cost rows x cols matrix (either dimension may be zero)
 * @param forbidden_cost entries at or above this value are not allowed
 */
Assignment solveAssignment(const Eigen::MatrixXd& cost, double forbidden_cost);

}  // namespace lidar_tracking
