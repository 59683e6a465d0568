/**
 * @file adjusted_rand_index.h
 * @brief Adjusted Rand index between two labelings of the same points (Hubert & Arabie 1985),
 *        used by `make bench` to check that our clustering agrees with PCL's.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lidar_tracking
{
namespace bench
{
/**
 * @brief Adjusted Rand index of labelings @p a and @p b (same length; label values are
 * arbitrary integers, only equality matters). 1 = identical partitions up to relabelling,
 * ~0 = chance agreement, negative = worse than chance.
 *
 * Same definition and limit cases as scikit-learn's adjusted_rand_score: when both labelings
 * are trivial in the same way (both one cluster, or both all singletons), or there are fewer
 * than two points, it returns 1.
 * @throws std::invalid_argument when the lengths differ.
 */
double adjustedRandIndex(const std::vector<int64_t>& a, const std::vector<int64_t>& b);

/**
 * @brief Per-point labels from clusters of indices into a cloud of @p num_points points.
 *
 * Cluster k gets label k. Points in no cluster (dropped as too small or too large) each get a
 * label of their own (num_clusters + index), i.e. they count as singletons: two clusterings
 * that drop the same points as noise then agree on them, and a point one drops and the other
 * keeps counts as a disagreement.
 * @throws std::out_of_range for an index outside [0, num_points).
 */
std::vector<int64_t> labelsFromClusters(std::size_t num_points, const std::vector<std::vector<int>>& clusters);
}  // namespace bench
}  // namespace lidar_tracking
