/**
 * @file clustering.h
 * @brief Splits a non-ground cloud into objects.
 */
#pragma once

#include <string>
#include <vector>

#include "lidar_tracking/point_types.h"

namespace lidar_tracking
{
enum class ClusterMethod
{
  EuclideanGrid,  ///< Euclidean clustering (single linkage at the threshold) on a voxel hash
  Dbscan          ///< exact DBSCAN (eps, min_points) with a KD-tree; core, border and noise points
};

/// Parses "euclidean_grid", "dbscan"; returns false for an unknown name.
bool parseClusterMethod(const std::string& name, ClusterMethod& out);

struct ClusterConfig
{
  ClusterMethod method = ClusterMethod::EuclideanGrid;
  float tolerance = 0.5f;    ///< two points closer than this are in the same cluster (m)
  int min_points = 5;        ///< smaller clusters are dropped as noise
  int max_points = 200000;   ///< larger clusters are dropped (walls, hedges of a whole street)
  /// Range-adaptive threshold of euclidean_grid: two points join when closer than
  /// max(tolerance, range_factor * horizontal range from the sensor); far objects are sampled
  /// sparsely. 0 = the fixed tolerance (exact Euclidean clustering, as PCL's). The default 0.02
  /// changes nothing within 25 m and joins the parts of distant cars that a fixed 0.5 m splits
  /// (roof, trunk and side seen through sparse rings).
  float range_factor = 0.02f;
  /// euclidean_grid, clouds with a ring field: three successive points of one ring join when
  /// both steps are longer than the tolerance, at most this long (m), and equal within
  /// scan_line_step_tolerance: a surface seen at a grazing angle (a parked car's side along the
  /// line of sight), whose columns are farther apart than the tolerance. 0 = off.
  float scan_line_max_step = 3.0f;
  /// The longest step joined grows with range: at most max(scan_line_max_step, this times the
  /// middle point's horizontal range from the sensor). A bus's side 1 m beside the line of sight
  /// 55 m out shows columns 4-6 m apart, one per ring step. 0 = scan_line_max_step at any range.
  float scan_line_range_factor = 0.1f;
  /// The two steps' vector difference may be at most this fraction of the longer one.
  float scan_line_step_tolerance = 0.2f;
  /// The scan-line join builds objects of at most this many points: a far car's side, not a
  /// wall extended through its gaps to whatever lies along its line.
  int scan_line_max_points = 2000;
  // dbscan
  float dbscan_eps = 0.5f;   ///< neighbourhood radius (m)
  int dbscan_min_points = 5; ///< a point with at least this many neighbours (itself included) is core
};

std::string validate(const ClusterConfig& cfg);

/// Each cluster is the list of indices of its points in the input cloud.
using Clusters = std::vector<std::vector<int>>;

/**
 * @brief Clusters @p cloud. Clusters come out ordered by their smallest point index, so the
 * result is deterministic for a given cloud.
 */
void cluster(const Cloud& cloud, const ClusterConfig& cfg, Clusters& out);

/**
 * @brief Groups point indices by @p labels (a label is any int >= 0, e.g. a union-find root;
 * negative = in no cluster) into clusters ordered by their smallest point index, keeping those
 * with min_points..max_points points.
 */
void clustersFromLabels(const std::vector<int>& labels, int min_points, int max_points, Clusters& out);

/// Label of a DBSCAN noise point.
constexpr int kDbscanNoise = -1;
/**
 * @brief Exact DBSCAN: a cluster index >= 0 per point, or kDbscanNoise
 * (src/core/clustering_dbscan.cpp, KD-tree radius searches).
 *
 * - The neighbourhood of a point is every point at distance <= @p eps, the point itself included.
 * - A core point has a neighbourhood of at least @p min_points points; min_points <= 1 makes
 *   every point core.
 * - Clusters are the connected components of core points, two core points being connected when
 *   they are within @p eps.
 * - A border point (non-core, within @p eps of at least one core point) joins the cluster of the
 *   FIRST core point of its neighbourhood, i.e. the one with the lowest point index. (Original
 *   DBSCAN gives it to whichever cluster reaches it first in visiting order; this rule is
 *   deterministic and independent of visiting order.)
 * - Every other point is noise, as is any point with a non-finite coordinate.
 * - Clusters are numbered 0, 1, ... in order of the smallest point index (core or border) of
 *   each cluster.
 *
 * Throws std::invalid_argument when eps is not > 0. An empty cloud gives empty labels.
 */
void dbscanLabels(const Cloud& cloud, float eps, int min_points, std::vector<int>& labels);
}  // namespace lidar_tracking
