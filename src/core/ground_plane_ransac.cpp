#include <Eigen/Dense>

#include <cmath>
#include <random>

#include "lidar_tracking/core/ground_segmentation.h"

namespace lidar_tracking
{
bool parseGroundMethod(const std::string& name, GroundMethod& out)
{
  if (name == "plane_ransac")
    out = GroundMethod::PlaneRansac;
  else if (name == "zone_pca")
    out = GroundMethod::ZonePca;
  else
    return false;
  return true;
}

std::string validate(const GroundConfig& cfg)
{
  if (!(cfg.sensor_height > 0.0f))
    return "sensor_height must be > 0";
  if (!(cfg.distance_threshold > 0.0f))
    return "distance_threshold must be > 0";
  if (cfg.iterations < 1)
    return "iterations must be >= 1";
  if (!(cfg.max_slope_deg > 0.0f && cfg.max_slope_deg < 90.0f))
    return "max_slope_deg must be in (0, 90)";
  if (cfg.zone_edges.size() < 2 || cfg.zone_rings.size() != cfg.zone_edges.size() - 1 ||
      cfg.zone_sectors.size() != cfg.zone_edges.size() - 1)
    return "zone_edges needs one more entry than zone_rings and zone_sectors";
  for (std::size_t z = 0; z + 1 < cfg.zone_edges.size(); ++z)
    if (!(cfg.zone_edges[z + 1] > cfg.zone_edges[z]) || cfg.zone_rings[z] < 1 || cfg.zone_sectors[z] < 1)
      return "zone_edges must increase and every zone needs >= 1 ring and sector";
  if (!(cfg.plane_distance > 0.0f) || cfg.plane_iterations < 1 || cfg.seed_points < 1)
    return "plane_distance, plane_iterations and seed_points must be > 0";
  if (cfg.max_fit_points != 0 && cfg.max_fit_points < cfg.seed_points)
    return "max_fit_points must be 0 (all points) or at least seed_points";
  if (!(cfg.min_normal_z > 0.0f && cfg.min_normal_z <= 1.0f))
    return "min_normal_z must be in (0, 1]";
  if (!(cfg.descent_min_drop >= 0.0f))
    return "descent_min_drop must be >= 0";
  return "";
}

namespace
{
/// Plane n.p + d = 0 with |n| = 1 and n.z > 0.
struct Plane
{
  Eigen::Vector3f n{ 0, 0, 1 };
  float d = 0;
  float distance(const PointXYZIRL& p) const { return std::fabs(n.x() * p.x + n.y() * p.y + n.z() * p.z + d); }
};

/// Least-squares plane through the given points (smallest principal axis of their scatter).
bool refine(const Cloud& cloud, const std::vector<int>& idx, Plane& plane)
{
  if (idx.size() < 3)
    return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx)
    mean += cloud.points[i].getVector3fMap().cast<double>();
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx)
  {
    const Eigen::Vector3d q = cloud.points[i].getVector3fMap().cast<double>() - mean;
    cov += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.z() < 0)
    n = -n;
  plane.n = n.cast<float>();
  plane.d = static_cast<float>(-n.dot(mean));
  return true;
}
}  // namespace

/// The original design's method; GroundSegmenter (ground_zone_pca.cpp) dispatches to it.
void segmentPlaneRansac(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground)
{
  // Candidates: points lower than candidate_height above the ground under the sensor.
  const float z_max = -cfg.sensor_height + cfg.candidate_height;
  std::vector<int> candidates;
  candidates.reserve(cloud.points.size() / 2);
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.points[i].z < z_max)
      candidates.push_back(static_cast<int>(i));
  if (candidates.size() < 3)
    return;

  const float min_nz = std::cos(cfg.max_slope_deg * static_cast<float>(M_PI) / 180.0f);
  std::mt19937 rng(cfg.seed);
  std::uniform_int_distribution<std::size_t> pick(0, candidates.size() - 1);
  // Score hypotheses on a fixed subsample: the inlier ratio is what matters, not the count.
  const std::size_t stride = std::max<std::size_t>(1, candidates.size() / 4000);
  Plane best;
  std::size_t best_score = 0;
  for (int it = 0; it < cfg.iterations; ++it)
  {
    const auto& a = cloud.points[candidates[pick(rng)]];
    const auto& b = cloud.points[candidates[pick(rng)]];
    const auto& c = cloud.points[candidates[pick(rng)]];
    Eigen::Vector3f n = (b.getVector3fMap() - a.getVector3fMap()).cross(c.getVector3fMap() - a.getVector3fMap());
    const float norm = n.norm();
    if (norm < 1e-6f)
      continue;
    n /= norm;
    if (n.z() < 0)
      n = -n;
    if (n.z() < min_nz)
      continue;
    Plane h;
    h.n = n;
    h.d = -n.dot(a.getVector3fMap());
    std::size_t score = 0;
    for (std::size_t k = 0; k < candidates.size(); k += stride)
      score += h.distance(cloud.points[candidates[k]]) < cfg.distance_threshold;
    if (score > best_score)
    {
      best_score = score;
      best = h;
    }
  }
  if (best_score == 0)
    return;
  std::vector<int> inliers;
  for (int i : candidates)
    if (best.distance(cloud.points[i]) < cfg.distance_threshold)
      inliers.push_back(i);
  Plane refined = best;
  if (refine(cloud, inliers, refined) && refined.n.z() >= min_nz)
    best = refined;
  for (int i : candidates)
    if (best.distance(cloud.points[i]) < cfg.distance_threshold)
      is_ground[i] = 1;
}

void segmentGround(const Cloud& cloud, const GroundConfig& cfg, std::vector<uint8_t>& is_ground)
{
  GroundSegmenter().segment(cloud, cfg, is_ground);
}

namespace
{
std::size_t groundCount(const std::vector<uint8_t>& is_ground, std::size_t n)
{
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    count += is_ground[i] != 0;
  return count;
}

void finish(Cloud& c)
{
  c.width = static_cast<uint32_t>(c.points.size());
  c.height = 1;
  c.is_dense = true;
}
}  // namespace

void extractNonGround(const Cloud& in, const std::vector<uint8_t>& is_ground, Cloud& nonground)
{
  nonground.clear();
  nonground.header = in.header;
  nonground.points.reserve(in.points.size() - groundCount(is_ground, in.points.size()));
  for (std::size_t i = 0; i < in.points.size(); ++i)
    if (!is_ground[i])
      nonground.points.push_back(in.points[i]);
  finish(nonground);
}

void splitByMask(const Cloud& in, const std::vector<uint8_t>& is_ground, Cloud& ground, Cloud& nonground)
{
  ground.clear();
  nonground.clear();
  ground.header = nonground.header = in.header;
  // Exact sizes first: growing two clouds of 32-byte points by push_back reallocated and copied
  // them several times per sweep (a fifth of the ground stage's time).
  const std::size_t n_ground = groundCount(is_ground, in.points.size());
  ground.points.reserve(n_ground);  // reserve, not resize: resize would zero 4 MB first
  nonground.points.reserve(in.points.size() - n_ground);
  for (std::size_t i = 0; i < in.points.size(); ++i)
    (is_ground[i] ? ground : nonground).points.push_back(in.points[i]);
  finish(ground);
  finish(nonground);
}
}  // namespace lidar_tracking
