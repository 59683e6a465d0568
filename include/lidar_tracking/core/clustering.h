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
  /// sparsely. 0 = the fixed tolerance (exact Euclidean clustering, as PCL's).
  float range_factor = 0.0f;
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

/// DBSCAN labels: cluster index >= 0 per point, or kDbscanNoise (src/core/clustering_dbscan.cpp).
constexpr int kDbscanNoise = -1;
void dbscanLabels(const Cloud& cloud, float eps, int min_points, std::vector<int>& labels);
}  // namespace lidar_tracking
