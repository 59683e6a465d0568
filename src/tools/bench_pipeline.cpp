// bench_pipeline: times lidar_tracking's stages on real KITTI sweeps, and in the same run the
// classic PCL pipeline (SACSegmentation plane + EuclideanClusterExtraction) on the same clouds.
//
// Driven by scripts/bench.py (`make bench`), which adds the scikit-learn DBSCAN timing, the plot
// and the final JSON line. Everything here runs on one thread.
#include <pcl/filters/extract_indices.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "lidar_tracking/bench/adjusted_rand_index.h"
#include "lidar_tracking/bench/stats.h"
#include "lidar_tracking/bench/sweep_io.h"
#include "lidar_tracking/bench/track_stage.h"
#include "lidar_tracking/core/box_fitting.h"
#include "lidar_tracking/core/clustering.h"
#include "lidar_tracking/core/ground_grid.h"
#include "lidar_tracking/core/ground_segmentation.h"
#include "lidar_tracking/core/memory_tuning.h"
#include "lidar_tracking/core/prefilter.h"

namespace lt = lidar_tracking;
namespace bn = lidar_tracking::bench;
namespace fs = std::filesystem;
using XYZCloud = pcl::PointCloud<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

namespace
{
const char* kUsage =
    "usage: bench_pipeline --data DIR --out DIR [options]\n"
    "\n"
    "Times prefilter, ground, cluster, boxes and track per sweep on KITTI .bin sweeps (median, p95),\n"
    "and PCL SACSegmentation + EuclideanClusterExtraction on the same clouds. Writes\n"
    "OUT/bench_cpp.json, OUT/scaling.csv and OUT/export/*.npy (non-ground points and labels).\n"
    "\n"
    "  --data DIR            KITTI tracking folder (velodyne/SEQ/*.bin) or a folder of .bin files\n"
    "  --seq SEQ             sequence (default 0000)\n"
    "  --out DIR             output folder (created)\n"
    "  --repeat R            timed runs per sweep, the fastest counts (default 3)\n"
    "  --pcl-every K         run PCL on every K-th sweep only (default 10; PCL is slow)\n"
    "  --export N            export the non-ground points of N PCL-subset sweeps (default 3)\n"
    "  --max-sweeps N        use only the first N sweeps (default all)\n"
    "  --scaling-sizes LIST  comma-separated points per sweep (default 10000,...,1000000); none = skip\n"
    "  --scaling-sweeps N    real sweeps resampled per size (default 3)\n"
    "  --pcl-scaling-max N   largest size PCL clustering runs at in the scaling run (default 200000)\n"
    "  --cluster-method M    our clustering: euclidean_grid (default), dbscan\n"
    "  --tracker-objects N   objects per sweep in the tracker micro-benchmark (default 100)\n"
    "  --retain-freed-memory 0|1  keep freed heap memory in the process, as the nodelets do by\n"
    "                        default (retain_freed_memory; default 1)\n"
    "  --split-merged-vehicles 0|1  the clustering nodelet's split_merged_vehicles (default 1, as there)\n"
    "\n"
    "Exit codes: 0 ok, 2 bad arguments or unreadable data.\n";

double msSince(Clock::time_point t0, Clock::time_point t1)
{
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

struct Options
{
  std::string data, seq = "0000", out;
  std::string cluster_method = "euclidean_grid";
  int repeat = 3, pcl_every = 10, export_count = 3, max_sweeps = -1, scaling_sweeps = 3, tracker_objects = 100;
  int retain_freed_memory = 1;
  int split_merged_vehicles = 1;
  std::vector<std::size_t> scaling_sizes{ 10000, 20000, 50000, 100000, 200000, 500000, 1000000 };
  std::size_t pcl_scaling_max = 200000;
};

/// All our stage configurations: the package defaults, as the launch files use them.
struct Configs
{
  lt::PrefilterConfig prefilter;
  lt::GroundConfig ground;
  lt::GroundConfig ground_ransac;
  lt::ClusterConfig cluster;
  lt::ClassifierConfig classifier;
  float merge_gap = 0.8f;  ///< the clustering nodelet's default
  float merge_gap_range_factor = 0.06f;  ///< the clustering nodelet's default
  /// The clustering nodelet's default: boxes stand on the ground stage's ground_grid, which the
  /// ground stage then builds for every sweep (timed with the ground stage).
  bool use_ground_grid = true;
  float grid_resolution = 1.0f, grid_max_range = 120.0f;  ///< the ground nodelet's defaults
  int grid_stride = 3;  ///< the ground nodelet's default
  /// Working memory of the ground stage, kept between sweeps as the nodelet keeps it (outputs
  /// are still fresh per sweep).
  mutable lt::GroundSegmenter ground_segmenter;
  Configs() { lt::parseGroundMethod("plane_ransac", ground_ransac.method); }
};

// ---------------------------------------------------------------------------------------------
// Our pipeline
// ---------------------------------------------------------------------------------------------
struct StageTimes
{
  double prefilter = 0, ground = 0, cluster = 0, boxes = 0;
  double frontEnd() const { return prefilter + ground + cluster + boxes; }
  void keepFastest(const StageTimes& o)
  {
    prefilter = std::min(prefilter, o.prefilter);
    ground = std::min(ground, o.ground);
    cluster = std::min(cluster, o.cluster);
    boxes = std::min(boxes, o.boxes);
  }
};

struct FrontEndOutput
{
  lt::Cloud filtered, nonground;
  std::vector<uint8_t> ground_mask;
  lt::Clusters clusters;      // after the detection stage's fragment and line joins
  lt::Clusters raw_clusters;  // the clustering stage's own
  std::vector<bn::BoxForTracking> boxes;
};

/// One pass of prefilter -> ground (mask + non-ground cloud) -> cluster -> boxes, fresh buffers
/// as a nodelet has. The ground nodelet builds the ground cloud only for a subscriber, as PCL's
/// ExtractIndices baseline below builds only the non-ground one; timeGround(..., true, ...)
/// times the stage with a ground subscriber.
StageTimes runFrontEnd(const lt::Cloud& raw, const Configs& cfg, FrontEndOutput& result)
{
  StageTimes t;
  const auto t0 = Clock::now();
  lt::Cloud filtered;
  lt::prefilter(raw, cfg.prefilter, filtered);
  const auto t1 = Clock::now();
  std::vector<uint8_t> mask;
  cfg.ground_segmenter.segment(filtered, cfg.ground, mask);
  lt::Cloud nonground;
  lt::extractNonGround(filtered, mask, nonground);
  lt::GroundHeightGrid grid;
  if (cfg.use_ground_grid)
    lt::buildGroundGrid(filtered, mask, cfg.grid_resolution, cfg.grid_max_range, grid, cfg.grid_stride);
  const auto t2 = Clock::now();
  lt::Clusters clusters;
  lt::cluster(nonground, cfg.cluster, clusters);
  const auto t3 = Clock::now();
  result.raw_clusters = clusters;  // kept for the ARI, outside the timed stages
  const auto t3b = Clock::now();
  std::vector<bn::BoxForTracking> boxes;
  std::vector<lt::ClassifiedBox> classified;
  lt::detectObjects(nonground, clusters, cfg.classifier, 1.0f, cfg.merge_gap, classified, cfg.merge_gap_range_factor,
                    cfg.use_ground_grid ? &grid : nullptr);
  boxes.reserve(classified.size());
  for (const auto& cb : classified)
  {
    bn::BoxForTracking b;
    b.label = cb.label;
    b.confidence = cb.confidence;
    if (b.label == lt::kClassUnknown && !cfg.classifier.keep_unknown)
      continue;
    b.center = cb.box.center;
    b.dimensions = cb.box.dimensions;
    b.yaw = cb.box.yaw;
    b.num_points = cb.box.num_points;
    boxes.push_back(b);
  }
  const auto t4 = Clock::now();
  t.prefilter = msSince(t0, t1);
  t.ground = msSince(t1, t2);
  t.cluster = msSince(t2, t3);
  t.boxes = msSince(t3b, t4);
  std::swap(result.filtered, filtered);
  std::swap(result.nonground, nonground);
  std::swap(result.ground_mask, mask);
  std::swap(result.clusters, clusters);
  std::swap(result.boxes, boxes);
  return t;
}

/// The fastest of @p repeat front-end runs, stage by stage (the machine is shared and noisy).
StageTimes timeFrontEnd(const lt::Cloud& raw, const Configs& cfg, int repeat, FrontEndOutput& result)
{
  StageTimes best;
  for (int r = 0; r < repeat; ++r)
  {
    // A fresh copy per run, outside the timers: a nodelet gets a just-deserialised message,
    // where the preloaded sweep has long left the caches (PCL's stages get fresh clouds too).
    const lt::Cloud received = raw;
    const StageTimes t = runFrontEnd(received, cfg, result);
    if (r == 0)
      best = t;
    else
      best.keepFastest(t);
  }
  return best;
}

/// A ground stage alone (mask + non-ground cloud, or both clouds), fastest of @p repeat.
double timeGround(const lt::Cloud& filtered, const Configs& cfg, const lt::GroundConfig& ground, bool both_clouds,
                  int repeat)
{
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r)
  {
    const auto t0 = Clock::now();
    std::vector<uint8_t> mask;
    cfg.ground_segmenter.segment(filtered, ground, mask);
    lt::Cloud ground_cloud, nonground;
    if (both_clouds)
      lt::splitByMask(filtered, mask, ground_cloud, nonground);
    else
      lt::extractNonGround(filtered, mask, nonground);
    best = std::min(best, msSince(t0, Clock::now()));
  }
  return best;
}

/// The ground stage's ground_grid alone (part of "ground" when use_ground_grid is on), from the
/// front end's ground mask of the same sweep.
double timeGroundGrid(const lt::Cloud& filtered, const std::vector<uint8_t>& mask, const Configs& cfg, int repeat)
{
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r)
  {
    lt::GroundHeightGrid grid;
    const auto t0 = Clock::now();
    lt::buildGroundGrid(filtered, mask, cfg.grid_resolution, cfg.grid_max_range, grid, cfg.grid_stride);
    best = std::min(best, msSince(t0, Clock::now()));
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// The classic PCL pipeline
// ---------------------------------------------------------------------------------------------
XYZCloud::Ptr toXYZ(const lt::Cloud& in)
{
  XYZCloud::Ptr out(new XYZCloud);
  out->points.resize(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i)
    out->points[i] = pcl::PointXYZ(in.points[i].x, in.points[i].y, in.points[i].z);
  out->width = static_cast<uint32_t>(out->points.size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

/**
 * PCL plane RANSAC as ROS packages use it: a plane within 15 deg of horizontal (the same slope
 * limit as our plane_ransac), inliers within 0.2 m, 100 iterations, then ExtractIndices for the
 * non-ground cloud.
 */
double timePclGround(const XYZCloud::ConstPtr& in, int repeat, std::size_t& nonground_points)
{
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r)
  {
    const auto t0 = Clock::now();
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setAxis(Eigen::Vector3f::UnitZ());
    seg.setEpsAngle(15.0 * M_PI / 180.0);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.2);
    seg.setMaxIterations(100);
    seg.setInputCloud(in);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients coefficients;
    seg.segment(*inliers, coefficients);
    pcl::ExtractIndices<pcl::PointXYZ> extract;
    extract.setInputCloud(in);
    extract.setIndices(inliers);
    extract.setNegative(true);
    XYZCloud nonground;
    extract.filter(nonground);
    best = std::min(best, msSince(t0, Clock::now()));
    nonground_points = nonground.points.size();
  }
  return best;
}

/// KD-tree EuclideanClusterExtraction with our tolerance and size limits; includes the tree build.
double timePclCluster(const XYZCloud::ConstPtr& in, const lt::ClusterConfig& cfg, int repeat, lt::Clusters& out)
{
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r)
  {
    const auto t0 = Clock::now();
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(cfg.tolerance);
    ec.setMinClusterSize(cfg.min_points);
    ec.setMaxClusterSize(cfg.max_points);
    ec.setSearchMethod(tree);
    ec.setInputCloud(in);
    std::vector<pcl::PointIndices> clusters;
    ec.extract(clusters);
    best = std::min(best, msSince(t0, Clock::now()));
    out.clear();
    for (auto& c : clusters)
      out.emplace_back(c.indices.begin(), c.indices.end());
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Scaling: real sweeps resampled to a given number of points
// ---------------------------------------------------------------------------------------------
/**
 * Fewer points than the sweep: a random subset (kept in scan order). More: every point plus
 * copies of random points jittered by N(0, 2 cm) per axis, i.e. the same scene seen by a denser
 * sensor.
 */
lt::Cloud resample(const lt::Cloud& raw, std::size_t n, uint32_t seed)
{
  std::mt19937 rng(seed);
  lt::Cloud out;
  out.header = raw.header;
  const std::size_t m = raw.points.size();
  if (n <= m)
  {
    std::vector<std::size_t> idx(m);
    for (std::size_t i = 0; i < m; ++i)
      idx[i] = i;
    for (std::size_t i = 0; i < n; ++i)
      std::swap(idx[i], idx[i + std::uniform_int_distribution<std::size_t>(0, m - 1 - i)(rng)]);
    idx.resize(n);
    std::sort(idx.begin(), idx.end());
    for (std::size_t i : idx)
      out.points.push_back(raw.points[i]);
  }
  else
  {
    out.points = raw.points;
    std::uniform_int_distribution<std::size_t> pick(0, m - 1);
    std::normal_distribution<float> jitter(0.0f, 0.02f);
    for (std::size_t k = m; k < n; ++k)
    {
      lt::PointXYZIRL p = raw.points[pick(rng)];
      p.x += jitter(rng);
      p.y += jitter(rng);
      p.z += jitter(rng);
      out.points.push_back(p);
    }
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  out.is_dense = true;
  return out;
}

struct ScalingRow
{
  std::size_t points = 0;
  double nonground = 0, ours_total_ms = 0, ours_cluster_ms = 0, pcl_cluster_ms = NAN;
};

// ---------------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------------
std::string num(double v)
{
  if (!std::isfinite(v))
    return "null";
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// FNV-1a over the front end's outputs of one sweep, chained into @p h: every ground mask value,
/// every cluster's point indices and every box's label, centre, size and heading, bit for bit.
/// Two builds that print the same checksum gave the same outputs on every sweep.
uint64_t hashFrontEnd(uint64_t h, const FrontEndOutput& fe)
{
  const auto mix = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k)
      h = (h ^ p[k]) * 1099511628211ULL;
  };
  mix(fe.ground_mask.data(), fe.ground_mask.size());
  for (const auto& c : fe.clusters)
    mix(c.data(), c.size() * sizeof(c[0]));
  for (const auto& b : fe.boxes)
  {
    const float v[8] = { b.center.x(), b.center.y(), b.center.z(), b.dimensions.x(), b.dimensions.y(),
                         b.dimensions.z(), b.yaw, b.confidence };
    mix(v, sizeof(v));
    mix(&b.label, sizeof(b.label));
    mix(&b.num_points, sizeof(b.num_points));
  }
  return h;
}

std::string summaryJson(const std::vector<double>& samples)
{
  const bn::Summary s = bn::summarize(samples);
  std::ostringstream os;
  os << "{\"median\": " << num(s.median) << ", \"p95\": " << num(s.p95) << ", \"mean\": " << num(s.mean)
     << ", \"min\": " << num(s.min) << ", \"max\": " << num(s.max) << ", \"n\": " << s.n << "}";
  return os.str();
}

template <typename T>
std::string listJson(const std::vector<T>& v)
{
  std::ostringstream os;
  os << "[";
  for (std::size_t i = 0; i < v.size(); ++i)
    os << (i ? ", " : "") << num(static_cast<double>(v[i]));
  os << "]";
  return os.str();
}

void printRow(const std::string& name, const std::vector<double>& samples)
{
  const bn::Summary s = bn::summarize(samples);
  std::printf("  %-28s %10.2f %10.2f   (n=%zu)\n", name.c_str(), s.median, s.p95, s.n);
}

double median(const std::vector<double>& v) { return bn::quantile(v, 0.5); }

bool parseInt(const std::string& s, int lo, int& out)
{
  try
  {
    std::size_t used = 0;
    const long v = std::stol(s, &used);
    if (used != s.size() || v < lo || v > std::numeric_limits<int>::max())
      return false;
    out = static_cast<int>(v);
    return true;
  }
  catch (const std::exception&)
  {
    return false;
  }
}

bool parseSizes(const std::string& s, std::vector<std::size_t>& out)
{
  out.clear();
  if (s == "none")
    return true;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
  {
    int v = 0;
    if (!parseInt(item, 100, v))
      return false;
    out.push_back(static_cast<std::size_t>(v));
  }
  return !out.empty();
}

int usageError(const std::string& msg)
{
  std::cerr << "bench_pipeline: " << msg << "\n(see bench_pipeline --help)\n";
  return 2;
}

int parseArgs(int argc, char** argv, Options& o)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h")
    {
      std::cout << kUsage;
      return 0;
    }
    if (i + 1 >= argc)
      return usageError("missing value after " + a);
    const std::string v = argv[++i];
    bool ok = true;
    int scaling_max = 0;
    if (a == "--data")
      o.data = v;
    else if (a == "--seq")
      o.seq = v;
    else if (a == "--out")
      o.out = v;
    else if (a == "--repeat")
      ok = parseInt(v, 1, o.repeat);
    else if (a == "--pcl-every")
      ok = parseInt(v, 1, o.pcl_every);
    else if (a == "--export")
      ok = parseInt(v, 0, o.export_count);
    else if (a == "--max-sweeps")
      ok = parseInt(v, 1, o.max_sweeps);
    else if (a == "--scaling-sizes")
      ok = parseSizes(v, o.scaling_sizes);
    else if (a == "--scaling-sweeps")
      ok = parseInt(v, 1, o.scaling_sweeps);
    else if (a == "--pcl-scaling-max")
    {
      ok = parseInt(v, 0, scaling_max);
      o.pcl_scaling_max = static_cast<std::size_t>(scaling_max);
    }
    else if (a == "--tracker-objects")
      ok = parseInt(v, 1, o.tracker_objects);
    else if (a == "--retain-freed-memory")
      ok = parseInt(v, 0, o.retain_freed_memory) && o.retain_freed_memory <= 1;
    else if (a == "--split-merged-vehicles")
      ok = parseInt(v, 0, o.split_merged_vehicles) && o.split_merged_vehicles <= 1;
    else if (a == "--cluster-method")
    {
      o.cluster_method = v;
      lt::ClusterMethod m;
      ok = lt::parseClusterMethod(v, m);
    }
    else
      return usageError("unknown option " + a);
    if (!ok)
      return usageError("bad value '" + v + "' for " + a);
  }
  if (o.data.empty() || o.out.empty())
    return usageError("--data and --out are required");
  return -1;  // go on
}
}  // namespace

int main(int argc, char** argv)
{
  Options opt;
  const int parsed = parseArgs(argc, argv, opt);
  if (parsed >= 0)
    return parsed;

  // Before any allocation that matters, as the nodelets do in onInit.
  std::string memory = "freed memory handed back to the kernel (glibc's defaults)";
  if (opt.retain_freed_memory)
    lt::retainFreedMemory(&memory);
  std::string error;
  const std::string dir = bn::resolveSweepDir(opt.data, opt.seq, error);
  if (dir.empty())
  {
    std::cerr << "bench_pipeline: " << error << "\n";
    return 2;
  }
  std::vector<std::string> files = bn::listSweeps(dir);
  if (opt.max_sweeps > 0 && static_cast<int>(files.size()) > opt.max_sweeps)
    files.resize(opt.max_sweeps);
  std::vector<lt::Cloud> sweeps(files.size());
  for (std::size_t i = 0; i < files.size(); ++i)
  {
    if (!bn::loadKittiBin(files[i], sweeps[i], error))
    {
      std::cerr << "bench_pipeline: " << error << "\n";
      return 2;
    }
    sweeps[i].header.stamp = static_cast<uint64_t>(i) * 100000;  // KITTI: 10 Hz, stamps in us
  }
  const fs::path out_dir(opt.out);
  fs::create_directories(out_dir / "export");

  Configs cfg;
  lt::parseClusterMethod(opt.cluster_method, cfg.cluster.method);
  cfg.classifier.split_clustering = cfg.cluster;  // as the clustering nodelet does
  cfg.classifier.split_merged_vehicles = opt.split_merged_vehicles != 0;
  const std::size_t n = sweeps.size();
  std::printf("bench_pipeline: %zu sweeps from %s, fastest of %d runs per sweep, one thread\n", n, dir.c_str(),
              opt.repeat);
  std::printf("  allocator: %s\n", memory.c_str());

  // Warm-up (caches, allocator, page faults): untimed passes before any measurement.
  {
    FrontEndOutput w;
    for (std::size_t i = 0; i < std::min<std::size_t>(n, 5); ++i)
      runFrontEnd(sweeps[i], cfg, w);
    std::size_t dummy = 0;
    lt::Clusters c;
    timePclGround(toXYZ(w.filtered), 1, dummy);
    timePclCluster(toXYZ(w.nonground), cfg.cluster, 1, c);
  }

  std::vector<double> raw_pts, filtered_pts, nonground_pts, n_boxes;
  std::vector<double> t_pre, t_ground, t_cluster, t_boxes, t_total, t_front, t_ransac, t_ground_both, t_grid;
  std::vector<double> s_total, s_cluster, s_ground;  // ours on the PCL subset
  std::vector<double> p_ground, p_cluster, p_total, ari, ari_joined, ari_exact, t_exact, ari_no_scan, t_no_scan;
  std::vector<double> clusters_ours, clusters_pcl, pcl_nonground;
  std::vector<std::size_t> pcl_sweeps;
  std::ostringstream exports;
  int exported = 0;
  std::vector<std::vector<bn::BoxForTracking>> boxes_per_sweep(n);
  uint64_t output_hash = 14695981039346656037ULL;
  for (std::size_t i = 0; i < n; ++i)
  {
    FrontEndOutput fe;
    const StageTimes st = timeFrontEnd(sweeps[i], cfg, opt.repeat, fe);
    raw_pts.push_back(static_cast<double>(sweeps[i].points.size()));
    filtered_pts.push_back(static_cast<double>(fe.filtered.points.size()));
    nonground_pts.push_back(static_cast<double>(fe.nonground.points.size()));
    n_boxes.push_back(static_cast<double>(fe.boxes.size()));
    t_pre.push_back(st.prefilter);
    t_ground.push_back(st.ground);
    t_cluster.push_back(st.cluster);
    t_boxes.push_back(st.boxes);
    t_front.push_back(st.frontEnd());
    boxes_per_sweep[i] = fe.boxes;
    output_hash = hashFrontEnd(output_hash, fe);
    t_ransac.push_back(timeGround(fe.filtered, cfg, cfg.ground_ransac, false, opt.repeat));
    t_ground_both.push_back(timeGround(fe.filtered, cfg, cfg.ground, true, opt.repeat));
    t_grid.push_back(timeGroundGrid(fe.filtered, fe.ground_mask, cfg, opt.repeat));

    if (i % static_cast<std::size_t>(opt.pcl_every) != 0)
      continue;
    // PCL on the same prefiltered cloud (ground) and on our non-ground cloud (clustering).
    pcl_sweeps.push_back(i);
    std::size_t pcl_ng = 0;
    const double pg = timePclGround(toXYZ(fe.filtered), opt.repeat, pcl_ng);
    lt::Clusters pcl_clusters;
    const double pc = timePclCluster(toXYZ(fe.nonground), cfg.cluster, opt.repeat, pcl_clusters);
    p_ground.push_back(pg);
    p_cluster.push_back(pc);
    p_total.push_back(pg + pc);
    pcl_nonground.push_back(static_cast<double>(pcl_ng));
    s_cluster.push_back(st.cluster);
    s_ground.push_back(st.ground);
    const std::size_t m = fe.nonground.points.size();
    // The clustering stage's clusters (the stage timed against PCL's), and those after the
    // detection stage's joins (fragments of one car, pieces of one hedge) for information.
    const auto ours_labels = bn::labelsFromClusters(m, fe.raw_clusters);
    const auto pcl_labels = bn::labelsFromClusters(m, pcl_clusters);
    ari.push_back(bn::adjustedRandIndex(ours_labels, pcl_labels));
    ari_joined.push_back(bn::adjustedRandIndex(bn::labelsFromClusters(m, fe.clusters), pcl_labels));
    // Our clustering in two more configurations, timed like the default: without the scan-line
    // join (its cost, side by side), and the fixed-threshold mode without it (range_factor 0,
    // scan_line_max_step 0), which is exact Euclidean clustering: ARI 1.
    const auto variant = [&](const lt::ClusterConfig& c, std::vector<double>& times, std::vector<double>& aris) {
      lt::Clusters variant_clusters;
      double best = 1e300;
      for (int r = 0; r < opt.repeat; ++r)
      {
        const auto t0 = Clock::now();
        lt::cluster(fe.nonground, c, variant_clusters);
        best = std::min(best, msSince(t0, Clock::now()));
      }
      times.push_back(best);
      aris.push_back(bn::adjustedRandIndex(bn::labelsFromClusters(m, variant_clusters), pcl_labels));
    };
    lt::ClusterConfig no_scan = cfg.cluster;
    no_scan.scan_line_max_step = 0.0f;
    variant(no_scan, t_no_scan, ari_no_scan);
    lt::ClusterConfig exact = no_scan;
    exact.range_factor = 0.0f;
    variant(exact, t_exact, ari_exact);
    clusters_ours.push_back(static_cast<double>(fe.clusters.size()));
    clusters_pcl.push_back(static_cast<double>(pcl_clusters.size()));
    std::printf("  sweep %3zu: %zu non-ground points, ours cluster %.2f ms (no scan-line join %.2f, fixed threshold "
                "%.2f), PCL cluster %.1f ms, ARI %.6f (no scan-line join %.6f, fixed threshold %.6f)\n", i, m, st.cluster,
                t_no_scan.back(), t_exact.back(), pc, ari.back(), ari_no_scan.back(), ari_exact.back());
    std::fflush(stdout);

    if (exported < opt.export_count)
    {
      std::vector<float> xyz;
      xyz.reserve(3 * m);
      for (const auto& p : fe.nonground.points)
        xyz.insert(xyz.end(), { p.x, p.y, p.z });
      char stem[64];
      std::snprintf(stem, sizeof(stem), "sweep_%06zu", i);
      const fs::path base = out_dir / "export" / stem;
      const std::string pts = base.string() + "_nonground.npy", lo = base.string() + "_ours.npy",
                        lp = base.string() + "_pcl.npy";
      if (!bn::writeNpyFloat32(pts, xyz, m, 3) || !bn::writeNpyInt64(lo, ours_labels) ||
          !bn::writeNpyInt64(lp, pcl_labels))
      {
        std::cerr << "bench_pipeline: cannot write " << base.string() << "_*.npy\n";
        return 2;
      }
      exports << (exported ? ", " : "") << "{\"sweep\": " << i << ", \"points\": \"" << pts << "\", \"ours\": \"" << lo
              << "\", \"pcl\": \"" << lp << "\", \"ari_vs_pcl\": " << num(ari.back()) << "}";
      ++exported;
    }
  }

  // Track stage: the tracker is stateful, so instead of repeating one update it replays the whole
  // sequence of boxes `repeat` times with a fresh tracker (identical work each pass) and each sweep
  // keeps its fastest update.
  std::vector<double> t_track(n, std::numeric_limits<double>::infinity());
  for (int r = 0; r < opt.repeat; ++r)
  {
    bn::TrackStage tracker;
    for (std::size_t i = 0; i < n; ++i)
    {
      const auto t0 = Clock::now();
      tracker.update(static_cast<double>(i) * 0.1, boxes_per_sweep[i]);
      t_track[i] = std::min(t_track[i], msSince(t0, Clock::now()));
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    t_total.push_back(t_front[i] + t_track[i]);
  for (const std::size_t i : pcl_sweeps)
    s_total.push_back(t_total[i]);

  // Tracker micro-benchmark: 100 synthetic objects per sweep (issue 7: <= 1 ms per update).
  const bn::TrackerMicroResult micro = bn::trackerMicroBenchmark(opt.tracker_objects, 30, 300, 7, opt.repeat);

  // Scaling run.
  std::vector<ScalingRow> scaling;
  if (!opt.scaling_sizes.empty() && n > 0)
  {
    std::printf("\nscaling run: %d real sweeps resampled to each size (PCL clustering up to %zu points)\n",
                opt.scaling_sweeps, opt.pcl_scaling_max);
    std::vector<std::size_t> picks;
    for (int k = 0; k < opt.scaling_sweeps; ++k)
      picks.push_back(std::min(n - 1, static_cast<std::size_t>(k) * n / static_cast<std::size_t>(opt.scaling_sweeps)));
    for (const std::size_t size : opt.scaling_sizes)
    {
      ScalingRow row;
      row.points = size;
      std::vector<double> tot, clu, pcl_clu, ng;
      bn::TrackStage scaling_tracker;
      for (std::size_t k = 0; k < picks.size(); ++k)
      {
        const lt::Cloud cloud = resample(sweeps[picks[k]], size, static_cast<uint32_t>(1000 + picks[k]));
        FrontEndOutput fe;
        if (k == 0)
          runFrontEnd(cloud, cfg, fe);  // warm-up at this size
        const StageTimes st = timeFrontEnd(cloud, cfg, std::min(opt.repeat, 2), fe);
        const auto t0 = Clock::now();
        scaling_tracker.update(static_cast<double>(k) * 0.1, fe.boxes);
        tot.push_back(st.frontEnd() + msSince(t0, Clock::now()));
        clu.push_back(st.cluster);
        ng.push_back(static_cast<double>(fe.nonground.points.size()));
        if (size <= opt.pcl_scaling_max)
        {
          lt::Clusters pc;
          pcl_clu.push_back(timePclCluster(toXYZ(fe.nonground), cfg.cluster, 1, pc));
        }
      }
      row.nonground = median(ng);
      row.ours_total_ms = median(tot);
      row.ours_cluster_ms = median(clu);
      row.pcl_cluster_ms = pcl_clu.empty() ? NAN : median(pcl_clu);
      std::printf("  %8zu points: %7.0f non-ground, ours total %8.2f ms, ours cluster %8.2f ms, PCL cluster %s ms\n",
                  size, row.nonground, row.ours_total_ms, row.ours_cluster_ms, num(row.pcl_cluster_ms).c_str());
      std::fflush(stdout);
      scaling.push_back(row);
    }
    std::ofstream csv(out_dir / "scaling.csv");
    csv << "points_per_sweep,nonground_points,ours_total_ms,ours_cluster_ms,pcl_cluster_ms\n";
    for (const auto& r : scaling)
      csv << r.points << "," << r.nonground << "," << r.ours_total_ms << "," << r.ours_cluster_ms << ","
          << (std::isfinite(r.pcl_cluster_ms) ? num(r.pcl_cluster_ms) : "") << "\n";
  }

  // Table.
  std::printf("\nper-sweep stage times, ms (median, p95) over %zu sweeps of median %.0f points "
              "(%.0f after prefilter, %.0f non-ground, %.0f boxes)\n",
              n, median(raw_pts), median(filtered_pts), median(nonground_pts), median(n_boxes));
  std::printf("  output checksum over every sweep's ground mask, clusters and boxes: %016llx\n",
              static_cast<unsigned long long>(output_hash));
  std::printf("  %-28s %10s %10s\n", "stage", "median", "p95");
  printRow("ours prefilter", t_pre);
  printRow("ours ground (default)", t_ground);
  printRow("ours cluster", t_cluster);
  printRow("ours boxes", t_boxes);
  printRow("ours track", t_track);
  printRow("ours front end (no track)", t_front);
  printRow("ours total", t_total);
  printRow("ours ground plane_ransac", t_ransac);
  printRow("ours ground, both clouds", t_ground_both);
  printRow(cfg.use_ground_grid ? "ours ground grid (in ground)" : "ours ground grid (not used)", t_grid);
  std::printf("PCL baseline on every %d-th sweep (%zu sweeps: PCL clustering is slow)\n", opt.pcl_every,
              pcl_sweeps.size());
  printRow("PCL ground (SAC plane)", p_ground);
  printRow("PCL cluster (KD-tree ECE)", p_cluster);
  printRow("PCL total", p_total);
  printRow("ours total, same sweeps", s_total);
  std::printf("tracker micro-benchmark, %d objects per sweep (%.0f tracks held)\n", opt.tracker_objects,
              micro.mean_tracks);
  printRow("tracker update()", micro.update_ms);
  std::fflush(stdout);

  std::ofstream js(out_dir / "bench_cpp.json");
  js << "{\n  \"sweep_dir\": \"" << dir << "\", \"sweeps\": " << n << ", \"repeat\": " << opt.repeat
     << ", \"pcl_every\": " << opt.pcl_every << ", \"retain_freed_memory\": " << (opt.retain_freed_memory ? "true" : "false")
     << ",\n  \"points_per_sweep\": " << summaryJson(raw_pts) << ",\n  \"points_after_prefilter\": "
     << summaryJson(filtered_pts) << ",\n  \"nonground_points\": " << summaryJson(nonground_pts)
     << ",\n  \"boxes_per_sweep\": " << summaryJson(n_boxes) << ",\n  \"ours\": {\"prefilter_ms\": " << summaryJson(t_pre)
     << ",\n    \"ground_ms\": " << summaryJson(t_ground) << ",\n    \"cluster_ms\": " << summaryJson(t_cluster)
     << ",\n    \"boxes_ms\": " << summaryJson(t_boxes) << ",\n    \"track_ms\": " << summaryJson(t_track)
     << ",\n    \"front_end_ms\": " << summaryJson(t_front) << ",\n    \"total_ms\": " << summaryJson(t_total)
     << ",\n    \"ground_plane_ransac_ms\": " << summaryJson(t_ransac)
     << ",\n    \"ground_both_clouds_ms\": " << summaryJson(t_ground_both)
     << ",\n    \"ground_grid_ms\": " << summaryJson(t_grid) << "},\n  \"pcl_sweeps\": " << listJson(pcl_sweeps)
     << ",\n  \"ours_on_pcl_sweeps\": {\"ground_ms\": " << summaryJson(s_ground)
     << ", \"cluster_ms\": " << summaryJson(s_cluster) << ", \"total_ms\": " << summaryJson(s_total)
     << "},\n  \"pcl_baseline\": {\"ground_ms\": " << summaryJson(p_ground) << ",\n    \"cluster_ms\": "
     << summaryJson(p_cluster) << ",\n    \"total_ms\": " << summaryJson(p_total)
     << ",\n    \"nonground_points\": " << summaryJson(pcl_nonground) << "},\n  \"ari_vs_pcl\": " << listJson(ari)
     << ",\n  \"ari_after_joins_vs_pcl\": " << listJson(ari_joined) << ",\n  \"ari_fixed_threshold_vs_pcl\": " << listJson(ari_exact)
     << ",\n  \"output_checksum\": \"" << std::hex << std::setw(16) << std::setfill('0') << output_hash << std::dec << std::setfill(' ') << "\""
     << ",\n  \"cluster_fixed_threshold_ms\": " << summaryJson(t_exact)
     << ",\n  \"ari_no_scan_line_vs_pcl\": " << listJson(ari_no_scan)
     << ",\n  \"cluster_no_scan_line_ms\": " << summaryJson(t_no_scan)
     << ",\n  \"clusters_ours\": " << listJson(clusters_ours) << ", \"clusters_pcl\": " << listJson(clusters_pcl)
     << ",\n  \"tracker_micro\": {\"objects\": " << opt.tracker_objects << ", \"mean_tracks\": " << num(micro.mean_tracks)
     << ", \"update_ms\": " << summaryJson(micro.update_ms) << "},\n  \"exports\": [" << exports.str()
     << "],\n  \"scaling\": [";
  for (std::size_t k = 0; k < scaling.size(); ++k)
    js << (k ? ", " : "") << "{\"points_per_sweep\": " << scaling[k].points << ", \"nonground_points\": "
       << num(scaling[k].nonground) << ", \"ours_total_ms\": " << num(scaling[k].ours_total_ms)
       << ", \"ours_cluster_ms\": " << num(scaling[k].ours_cluster_ms)
       << ", \"pcl_cluster_ms\": " << num(scaling[k].pcl_cluster_ms) << "}";
  js << "],\n  \"scaling_pcl_max_points\": " << opt.pcl_scaling_max << "\n}\n";
  if (!js)
  {
    std::cerr << "bench_pipeline: cannot write " << (out_dir / "bench_cpp.json").string() << "\n";
    return 2;
  }
  std::printf("wrote %s\n", (out_dir / "bench_cpp.json").string().c_str());
  return 0;
}
