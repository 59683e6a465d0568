/**
 * Boxes for every cluster of a sweep, and the joining of a vehicle's fragments (box_fitting.h).
 */
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <utility>

#include "lidar_tracking/core/box_fitting.h"
#include "lidar_tracking/core/clustering.h"
#include "lidar_tracking/core/disjoint_set.h"

namespace lidar_tracking
{
namespace
{
/// No larger than the largest car (the envelope of a car's fragments), or no taller than
/// @p max_height when that is given.
bool withinCar(const Eigen::Vector3f& d, const ClassifierConfig& cfg, float max_height = 0.0f)
{
  return d.x() <= cfg.car.max_length && d.y() <= cfg.car.max_width && d.z() <= std::max(cfg.car.max_height, max_height);
}

/// A far face and the roof line behind it (person_before_roof_line) may join into a box as tall
/// as a van (m): a van's 2.1-2.4 m roof is taller than a car's.
constexpr float kRoofFaceMaxHeight = 2.4f;

float pointSegmentDistance(const Eigen::Vector2f& p, const Eigen::Vector2f& a, const Eigen::Vector2f& b)
{
  const Eigen::Vector2f ab = b - a;
  const float len2 = ab.squaredNorm();
  const float t = len2 > 0.0f ? std::clamp((p - a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
  return (a + t * ab - p).norm();
}

/// True when two footprints come within @p gap of each other (vertex to edge, both ways; hulls
/// of 1-2 points degenerate to points and segments). A vertex farther than the gap from the
/// other footprint's bounding box along x or y is farther from all of its edges and is skipped.
bool footprintsWithin(const std::vector<Eigen::Vector2f>& a, const std::vector<Eigen::Vector2f>& b, float gap)
{
  for (int pass = 0; pass < 2; ++pass)
  {
    const auto& p = pass == 0 ? a : b;
    const auto& q = pass == 0 ? b : a;
    if (q.empty())
      continue;
    Eigen::Vector2f lo = q[0], hi = q[0];
    for (const auto& w : q)
      lo = lo.cwiseMin(w), hi = hi.cwiseMax(w);
    lo.array() -= gap, hi.array() += gap;
    for (const auto& v : p)
    {
      if (v.x() < lo.x() || v.x() > hi.x() || v.y() < lo.y() || v.y() > hi.y())
        continue;
      for (std::size_t k = 0; k < q.size(); ++k)
        if (pointSegmentDistance(v, q[k], q[(k + 1) % q.size()]) <= gap)
          return true;
    }
  }
  return false;
}

/// Length >= width of the minimum-area rectangle around a set of points: a side of that
/// rectangle lies along an edge of their convex hull, so the hull's edges are the directions
/// tried (every pair of points when the hull degenerates to fewer than three).
Eigen::Vector2f minAreaRectangle(const std::vector<Eigen::Vector2f>& points)
{
  const std::vector<Eigen::Vector2f> pts = detail::convexHull(points, false);
  float best_area = std::numeric_limits<float>::max();
  Eigen::Vector2f best(0.0f, 0.0f);
  const auto tryDirection = [&](Eigen::Vector2f u) {
    const float len = u.norm();
    if (len < 1e-4f)
      return;
    u /= len;
    float min1 = std::numeric_limits<float>::max(), max1 = -min1, min2 = min1, max2 = -min1;
    for (const auto& q : pts)
    {
      const float a = u.dot(q), b = u.x() * q.y() - u.y() * q.x();
      min1 = std::min(min1, a), max1 = std::max(max1, a);
      min2 = std::min(min2, b), max2 = std::max(max2, b);
    }
    const float area = (max1 - min1) * (max2 - min2);
    if (area < best_area)
    {
      best_area = area;
      best = Eigen::Vector2f(std::max(max1 - min1, max2 - min2), std::min(max1 - min1, max2 - min2));
    }
  };
  if (pts.size() >= 3)
    for (std::size_t i = 0; i < pts.size(); ++i)
      tryDirection(pts[(i + 1) % pts.size()] - pts[i]);
  else
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (std::size_t j = i + 1; j < pts.size(); ++j)
        tryDirection(pts[j] - pts[i]);
  return best;
}

struct Extent
{
  Eigen::Vector2f lo, hi;
  float z_lo, z_hi;
};

Extent extentOf(const FittedBox& b)
{
  Extent e{ Eigen::Vector2f::Constant(std::numeric_limits<float>::max()),
            Eigen::Vector2f::Constant(-std::numeric_limits<float>::max()), b.min_z, b.top() };
  for (const auto& v : b.footprint)
    e.lo = e.lo.cwiseMin(v), e.hi = e.hi.cwiseMax(v);
  return e;
}

/// Horizontal range from the sensor (the origin) of the nearest point of @p e's bounding
/// rectangle: at most the footprint's nearest range.
float nearRange(const Extent& e)
{
  return (e.lo.cwiseMax(0.0f) - e.hi.cwiseMin(0.0f)).norm();
}
}  // namespace

namespace
{
/// An end face @p b whose long side lies within 30 deg of square to the ray from the cloud's
/// origin becomes a @p label box along that ray, at least @p min_length long: the face stays
/// where it is and the box extends away from the sensor. True when it did.
bool faceToBoxAlongRay(ClassifiedBox& b, uint8_t label, float min_length)
{
  const Eigen::Vector3f d = b.box.dimensions;  // length >= width
  const Eigen::Vector2f ray = b.box.center.head<2>();
  const float range = ray.norm();
  if (range < 1e-3f)
    return false;
  const Eigen::Vector2f along(std::cos(b.box.yaw), std::sin(b.box.yaw));  // the face's long side
  if (std::fabs(along.dot(ray / range)) > std::sin(30.0f * static_cast<float>(M_PI) / 180.0f))
    return false;
  float yaw = b.box.yaw + static_cast<float>(M_PI_2);
  if (yaw > static_cast<float>(M_PI_2))
    yaw -= static_cast<float>(M_PI);
  b.box.yaw = yaw;
  const float length = std::max(d.y(), min_length);
  b.box.center.head<2>() += (0.5f * (length - d.y()) / range) * ray;  // away from the sensor
  b.box.dimensions = Eigen::Vector3f(length, d.x(), d.z());
  b.label = label;
  b.confidence = 0.3f;
  return true;
}

/// An end face (endFaceToCar) is at least this wide (m): a car's rear or front.
constexpr float kEndFaceMinWidth = 1.4f;

/// Whether box @p b, taller than end_face_max_height, has a car's flat top
/// (ClassifierConfig::end_face_flat_top_fraction): the points of @p cluster within 0.25 m of its
/// top cover that share of its long side, no gap wider than 0.4 m between neighbours counted.
bool flatTopFace(const Cloud& cloud, const std::vector<int>& cluster, const FittedBox& b, const ClassifierConfig& cfg)
{
  constexpr float kTopBand = 0.25f, kMaxGap = 0.4f;
  if (!(cfg.end_face_flat_top_fraction > 0.0f) || b.dimensions.z() > cfg.car.max_height || !(b.dimensions.x() > 0.0f))
    return false;
  const float c = std::cos(b.yaw), s = std::sin(b.yaw), top = b.top() - kTopBand;
  std::vector<float> along;
  for (int k : cluster)
  {
    const auto& p = cloud.points[static_cast<std::size_t>(k)];
    if (p.z >= top)
      along.push_back(c * p.x + s * p.y);
  }
  std::sort(along.begin(), along.end());
  float covered = 0.0f;
  for (std::size_t k = 1; k < along.size(); ++k)
    if (along[k] - along[k - 1] <= kMaxGap)
      covered += along[k] - along[k - 1];
  return covered >= cfg.end_face_flat_top_fraction * b.dimensions.x();
}

/// Whether box @p b is no taller than an end face may be: end_face_max_height, or up to the
/// car's max height with a flat top (flatTopFace).
bool endFaceHeight(const ClassifiedBox& b, const ClassifierConfig& cfg, const Cloud& cloud, const std::vector<int>& cluster)
{
  return b.box.dimensions.z() <= cfg.end_face_max_height || flatTopFace(cloud, cluster, b.box, cfg);
}

/// A car seen end-on (ClassifierConfig::end_face_as_car): turns the box of @p cluster into a car
/// along the viewing ray. True when it did.
bool endFaceToCar(ClassifiedBox& b, const ClassifierConfig& cfg, const Cloud& cloud, const std::vector<int>& cluster)
{
  if (!cfg.end_face_as_car || isVehicleClass(b.label))
    return false;
  const Eigen::Vector3f& d = b.box.dimensions;  // length >= width
  // Far off, fewer rings cross the face and a parked car's nearer neighbour hides its lower part.
  const bool far = cfg.end_face_far_range > 0.0f && b.box.center.head<2>().norm() >= cfg.end_face_far_range;
  const float min_points_height = far ? cfg.end_face_far_min_points_height : cfg.car.min_height;
  const float min_base = far ? cfg.end_face_far_min_base_fraction : cfg.vehicle_min_base_fraction;
  if (d.x() < kEndFaceMinWidth || d.x() > cfg.car.max_width || d.y() > cfg.end_face_max_depth ||
      b.box.pointsHeight() < min_points_height || b.box.base_fraction < min_base || !endFaceHeight(b, cfg, cloud, cluster))
    return false;
  return faceToBoxAlongRay(b, kClassCar, cfg.end_face_length);
}

/// The points of @p cluster higher than a car's max height above box @p box's bottom: their
/// extent along the box's axes (ax: its heading, ay: across it) and their count.
struct TallPart
{
  Eigen::Vector2f ax, ay;
  float lo_x = std::numeric_limits<float>::max(), hi_x = -std::numeric_limits<float>::max();
  float lo_y = std::numeric_limits<float>::max(), hi_y = -std::numeric_limits<float>::max();
  std::size_t count = 0;
};

TallPart tallPart(const Cloud& cloud, const std::vector<int>& cluster, const FittedBox& box, const ClassifierConfig& cfg)
{
  TallPart t;
  t.ax = Eigen::Vector2f(std::cos(box.yaw), std::sin(box.yaw));
  t.ay = Eigen::Vector2f(-t.ax.y(), t.ax.x());
  const float high = box.min_z + cfg.car.max_height;
  for (int k : cluster)
  {
    const auto& p = cloud.points[static_cast<std::size_t>(k)];
    if (p.z <= high)
      continue;
    const float u = t.ax.x() * p.x + t.ax.y() * p.y, v = t.ay.x() * p.x + t.ay.y() * p.y;
    t.lo_x = std::min(t.lo_x, u), t.hi_x = std::max(t.hi_x, u), t.lo_y = std::min(t.lo_y, v), t.hi_y = std::max(t.hi_y, v);
    ++t.count;
  }
  return t;
}

/// A truck or a van seen end-on (ClassifierConfig::truck_face_length): turns an unknown box of a
/// truck's width and height, end_face_max_depth deep at most, into a truck along the viewing ray.
/// The points of @p cluster higher than a car's max height above the box's bottom must span half
/// the face's width: a car's face with a pole or a trunk beside it has that box too. True when it did.
bool endFaceToTruck(ClassifiedBox& b, const Cloud& cloud, const std::vector<int>& cluster, const ClassifierConfig& cfg)
{
  if (!(cfg.truck_face_length > 0.0f) || b.label != kClassUnknown)
    return false;
  const Eigen::Vector3f& d = b.box.dimensions;  // length >= width
  if (d.x() < cfg.truck.min_width || d.x() > cfg.truck.max_width || d.y() > cfg.end_face_max_depth ||
      d.z() < cfg.truck_face_min_height || d.z() > cfg.truck.max_height ||
      b.box.pointsHeight() < cfg.truck.min_height || b.box.base_fraction < cfg.vehicle_min_base_fraction)
    return false;
  const TallPart tall = tallPart(cloud, cluster, b.box, cfg);
  if (!(tall.hi_x - tall.lo_x >= 0.5f * d.x()))
    return false;
  return faceToBoxAlongRay(b, kClassTruck, cfg.truck_face_length);
}

/**
 * A car seen end-on from behind (or ahead) a little way off (ClassifierConfig::stepped_end_max_depth):
 * its rear face below, and over the trunk (whose lid the beams miss at that angle) its rear window
 * and roof higher up and up to 1.5 m farther, two unknown fragments joined into an unknown box
 * @p b (from @p pa and @p pb) deeper than an end face. When the joined box is a car's width across
 * the ray from the cloud's origin and at most stepped_end_max_depth along it, of a car's height with
 * a vehicle base, and the farther part's top stands higher than the nearer's, it becomes a car
 * along the ray, end_face_length long, its near side where it was. Without @p pa and @p pb, @p b is
 * one cluster (ClassifierConfig::stepped_end_one_cluster): its points within 0.5 m of its nearest
 * along the ray are the face, the rest the roof. True when it did.
 */
bool steppedEndToCar(ClassifiedBox& b, const ClassifierConfig& cfg, const Cloud& cloud, const std::vector<int>& cluster,
                     const FittedBox* pa, const FittedBox* pb)
{
  constexpr float kMinWidth = 1.2f;  // across the ray; a car's face seen a little short
  constexpr float kMinStep = 0.1f;   // the roof's top above the face's (m)
  const bool one_cluster = pa == nullptr || pb == nullptr;
  if (!(cfg.stepped_end_max_depth > 0.0f) || (one_cluster && !cfg.stepped_end_one_cluster) ||
      b.label != kClassUnknown || b.box.footprint.empty())
    return false;
  const Eigen::Vector3f& d = b.box.dimensions;
  if (b.box.pointsHeight() < cfg.car.min_height || b.box.base_fraction < cfg.vehicle_min_base_fraction ||
      !endFaceHeight(b, cfg, cloud, cluster))
    return false;
  const Eigen::Vector2f c = b.box.center.head<2>();
  const float range = c.norm();
  if (range < 1.0f)
    return false;
  const Eigen::Vector2f ray = c / range, side(-ray.y(), ray.x());
  float along_lo = std::numeric_limits<float>::max(), along_hi = -along_lo, across_lo = along_lo, across_hi = -along_lo;
  for (const auto& v : b.box.footprint)
  {
    along_lo = std::min(along_lo, v.dot(ray)), along_hi = std::max(along_hi, v.dot(ray));
    across_lo = std::min(across_lo, v.dot(side)), across_hi = std::max(across_hi, v.dot(side));
  }
  const float depth = along_hi - along_lo, width = across_hi - across_lo;
  if (width < kMinWidth || width > cfg.car.max_width || depth > cfg.stepped_end_max_depth || depth > width + 0.5f)
    return false;
  float near_top, far_top;
  if (!one_cluster)
  {
    // The nearer part (by its centre's range) is the face, the farther the roof over it.
    const bool a_nearer = pa->center.head<2>().norm() <= pb->center.head<2>().norm();
    const FittedBox &near = a_nearer ? *pa : *pb, &far = a_nearer ? *pb : *pa;
    near_top = near.top(), far_top = far.top();
  }
  else
  {
    // One cluster: its points within kFaceDepth of its nearest along the ray are the face.
    constexpr float kFaceDepth = 0.5f;
    float nearest = std::numeric_limits<float>::max();
    for (int k : cluster)
      nearest = std::min(nearest, cloud.points[static_cast<std::size_t>(k)].getVector3fMap().head<2>().dot(ray));
    near_top = far_top = -std::numeric_limits<float>::max();
    for (int k : cluster)
    {
      const auto& p = cloud.points[static_cast<std::size_t>(k)];
      float& top = p.getVector3fMap().head<2>().dot(ray) <= nearest + kFaceDepth ? near_top : far_top;
      top = std::max(top, p.z);
    }
  }
  if (far_top < near_top + kMinStep)
    return false;
  const float length = std::max(depth, cfg.end_face_length);
  const float mid_across = 0.5f * (across_lo + across_hi);
  b.box.center.head<2>() = (along_lo + 0.5f * length) * ray + mid_across * side;
  b.box.yaw = std::remainder(std::atan2(ray.y(), ray.x()), static_cast<float>(M_PI));  // a box's heading is modulo pi
  b.box.dimensions = Eigen::Vector3f(length, width, d.z());
  b.label = kClassCar;
  b.confidence = 0.3f;
  return true;
}

/// A car's side seen at a grazing angle (ClassifierConfig::grazing_side_as_car): widens the box
/// away from the ray into a car. True when it did.
bool grazingSideToCar(ClassifiedBox& b, const ClassifierConfig& cfg)
{
  constexpr float kMinPointsHeight = 0.8f;
  if (!cfg.grazing_side_as_car || b.label != kClassUnknown)
    return false;
  const Eigen::Vector3f& d = b.box.dimensions;  // length >= width
  if (d.x() < cfg.grazing_side_min_length || d.x() > cfg.car.max_length || d.y() >= cfg.car.min_width ||
      d.z() < cfg.car.min_height || d.z() > cfg.car.max_height || b.box.pointsHeight() < kMinPointsHeight ||
      b.box.base_fraction < cfg.vehicle_min_base_fraction)
    return false;
  const Eigen::Vector2f ray = b.box.center.head<2>();
  const float range = ray.norm();
  if (range < 1e-3f || range > cfg.grazing_side_max_range)
    return false;
  // The long side within 30 deg of the ray: its normal at least 60 deg off it.
  const Eigen::Vector2f normal(-std::sin(b.box.yaw), std::cos(b.box.yaw));
  const float facing = normal.dot(ray / range);
  if (std::fabs(facing) > std::cos(60.0f * static_cast<float>(M_PI) / 180.0f))
    return false;
  const float width = std::max(d.y(), cfg.grazing_side_width);
  b.box.center.head<2>() += (0.5f * (width - d.y()) * (facing >= 0.0f ? 1.0f : -1.0f)) * normal;
  b.box.dimensions.y() = width;
  b.label = kClassCar;
  b.confidence = 0.3f;
  return true;
}

/**
 * A group of people standing closer than the clustering tolerance (0.2 m between shoulders) is
 * one cluster, longer than a pedestrian and too thin for anything else: unknown, or a cyclist by
 * size. Its height profile along its length shows one head per person: bins of 0.1 m hold the
 * highest point above the box's bottom; a head is a peak (the highest within 0.2 m either side,
 * at least a pedestrian's min height) that stands person_group_min_dip above the profile 0.3-0.4 m
 * to either side (past the shoulders), and two heads are two people when the profile between them
 * dips at least person_group_min_dip below the lower one (shoulders, or the empty gap between
 * two people). The cluster is cut at the lowest bin between such heads; the cut is kept only
 * when every part is a pedestrian by its own box. A cyclist (one rider above wheels and frame)
 * has a single head; a car is never cut. Returns the parts (empty: no cut).
 */
std::vector<std::vector<int>> splitPersonGroup(const Cloud& cloud, const std::vector<int>& cluster,
                                               const ClassifiedBox& b, const ClassifierConfig& cfg,
                                               float angle_step_deg, std::vector<ClassifiedBox>& part_boxes,
                                               const std::function<ClassifiedBox(FittedBox)>& classified)
{
  std::vector<std::vector<int>> parts;
  const Eigen::Vector3f& d = b.box.dimensions;
  if (!(cfg.person_group_min_dip > 0.0f) || (b.label != kClassUnknown && b.label != kClassCyclist) ||
      d.x() <= cfg.pedestrian.max_length || d.x() > 4.0f * cfg.pedestrian.max_length ||
      d.y() > cfg.pedestrian.max_width || d.z() < cfg.pedestrian.min_height || d.z() > cfg.pedestrian.max_height ||
      cluster.size() < 10)
    return parts;
  constexpr float kBin = 0.1f;
  const float c = std::cos(b.box.yaw), s = std::sin(b.box.yaw);
  const float half = 0.5f * d.x();
  const int nbins = static_cast<int>(std::ceil(d.x() / kBin)) + 1;
  std::vector<float> top(static_cast<std::size_t>(nbins), 0.0f);
  const auto along = [&](int i) {
    const auto& p = cloud.points[i];
    return c * (p.x - b.box.center.x()) + s * (p.y - b.box.center.y()) + half;
  };
  for (int i : cluster)
  {
    const int k = std::clamp(static_cast<int>(along(i) / kBin), 0, nbins - 1);
    top[k] = std::max(top[k], cloud.points[i].z - b.box.min_z);
  }
  // The profile's highest bin in [from, to] (bins outside the box are empty).
  const auto highest = [&](int from, int to) {
    float h = 0.0f;
    for (int j = std::max(0, from); j <= std::min(nbins - 1, to); ++j)
      h = std::max(h, top[j]);
    return h;
  };
  std::vector<int> heads;
  for (int k = 0; k < nbins; ++k)
  {
    if (top[k] < cfg.pedestrian.min_height)
      continue;
    bool peak = true;
    for (int j = std::max(0, k - 2); j <= std::min(nbins - 1, k + 2) && peak; ++j)
      peak = top[j] < top[k] || (top[j] == top[k] && j >= k);
    // A head stands out: 0.3-0.4 m to either side of its first bin (past the shoulders) the
    // profile is at least the dip lower. A car's roof or a hedge's top is flat.
    if (peak && top[k] - highest(k - 4, k - 3) >= cfg.person_group_min_dip &&
        top[k] - highest(k + 3, k + 4) >= cfg.person_group_min_dip)
      heads.push_back(k);
  }
  std::vector<float> cuts;  // positions along the box, increasing
  for (std::size_t h = 1, cur = 0; h < heads.size(); ++h)
  {
    const int a = heads[cur], e = heads[h];
    const auto low = std::min_element(top.begin() + a + 1, top.begin() + e);
    if (low != top.begin() + e && std::min(top[a], top[e]) - *low >= cfg.person_group_min_dip)
    {
      cuts.push_back((static_cast<float>(low - top.begin()) + 0.5f) * kBin);
      cur = h;
    }
    else if (top[e] > top[a])
      cur = h;  // the same person: keep the higher head
  }
  if (cuts.empty())
    return parts;
  parts.resize(cuts.size() + 1);
  for (int i : cluster)
    parts[static_cast<std::size_t>(std::upper_bound(cuts.begin(), cuts.end(), along(i)) - cuts.begin())].push_back(i);
  part_boxes.clear();
  for (const auto& part : parts)
  {
    if (part.size() < 5)
      return {};
    part_boxes.push_back(classified(fitBox(cloud, part, angle_step_deg)));
    if (part_boxes.back().label != kClassPedestrian)
      return {};
  }
  return parts;
}

/// split_pole_from_piece: a pole part is at least this tall (m), and its top this far above the
/// other parts' tops (m).
constexpr float kPoleMinHeight = 1.0f;
constexpr float kPoleMinRise = 0.5f;

/**
 * A vehicle 0.5-1 m from a tree, a hedge or a bollard beyond the range where the clustering's
 * threshold grows with range is one cluster with it, unknown (cfg.split_merged_vehicles). Such
 * an unknown cluster, larger than a car in some dimension, no longer than the longest bus (a
 * wall's or a building's cluster is, and most of the points such tries would cost) and of
 * split_min_points to split_max_points points, is clustered again at the fixed tolerance; the
 * parts are returned (with their boxes) when one of them is a car, truck or bus by its own box,
 * or becomes one as an end face or a grazing side, or (split_pole_from_piece, a cluster no longer
 * than a car) when one part is a pole beside pieces no taller than a car. Empty: no split.
 */
std::vector<std::vector<int>> splitMergedVehicle(const Cloud& cloud, const std::vector<int>& cluster,
                                                 const ClassifiedBox& b, const ClassifierConfig& cfg,
                                                 float angle_step_deg, std::vector<ClassifiedBox>& part_boxes,
                                                 const std::function<ClassifiedBox(FittedBox)>& classified)
{
  std::vector<std::vector<int>> parts;
  const ClusterConfig& cc = cfg.split_clustering;
  const Eigen::Vector3f& d = b.box.dimensions;
  if (!cfg.split_merged_vehicles || b.label != kClassUnknown || !(cc.range_factor > 0.0f) ||
      cluster.size() > static_cast<std::size_t>(std::max(0, cfg.split_max_points)) ||
      cluster.size() < static_cast<std::size_t>(std::max(0, cfg.split_min_points)) ||
      !(d.x() > cfg.car.max_length || d.y() > cfg.car.max_width || d.z() > cfg.car.max_height) ||
      d.x() > cfg.bus.max_length)
    return parts;
  // Only where the range-adaptive threshold is wider than the tolerance: the cluster's nearest
  // point beyond tolerance / range_factor.
  float near2 = std::numeric_limits<float>::max();
  for (int i : cluster)
    near2 = std::min(near2, cloud.points[i].x * cloud.points[i].x + cloud.points[i].y * cloud.points[i].y);
  const float from = cc.tolerance / cc.range_factor;
  if (near2 <= from * from)
    return parts;
  thread_local Cloud sub;
  sub.points.resize(cluster.size());
  for (std::size_t k = 0; k < cluster.size(); ++k)
    sub.points[k] = cloud.points[cluster[k]];  // in index order: the rings' firing order is kept
  sub.width = static_cast<uint32_t>(sub.points.size());
  sub.height = 1;
  ClusterConfig fixed = cc;
  fixed.range_factor = 0.0f;
  fixed.max_points = std::numeric_limits<int>::max();
  Clusters sub_clusters;
  lidar_tracking::cluster(sub, fixed, sub_clusters);
  if (sub_clusters.size() < 2)
    return parts;
  // A part whose points' bounding rectangle has a diagonal shorter than the shortest vehicle
  // box (a car, a truck's face, an end face, a grazing side) cannot be one: the fitted box's
  // sides are extents of the same points along other axes, never longer than that diagonal.
  // Such parts' boxes are fitted only once a split is kept (most tries keep none).
  const float shortest = std::min({ kEndFaceMinWidth, cfg.car.min_length, cfg.truck.min_width, cfg.grazing_side_min_length });
  part_boxes.assign(sub_clusters.size(), ClassifiedBox());
  std::vector<char> fitted(sub_clusters.size(), 0);
  // Each part's points' bounds, for the pole test below.
  struct Bounds
  {
    float x0, y0, z0, x1, y1, z1;
  };
  std::vector<Bounds> bounds;
  bounds.reserve(sub_clusters.size());
  bool vehicle = false;
  for (std::size_t p = 0; p < sub_clusters.size(); ++p)
  {
    const auto& sc = sub_clusters[p];
    std::vector<int> part(sc.size());
    float x0 = std::numeric_limits<float>::max(), y0 = x0, z0 = x0, x1 = -x0, y1 = -x0, z1 = -x0;
    for (std::size_t k = 0; k < sc.size(); ++k)
    {
      part[k] = cluster[static_cast<std::size_t>(sc[k])];
      const auto& q = cloud.points[part[k]];
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
      z0 = std::min(z0, q.z), z1 = std::max(z1, q.z);
    }
    bounds.push_back({ x0, y0, z0, x1, y1, z1 });
    if (!vehicle && (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0) >= shortest * shortest)
    {
      ClassifiedBox pb = classified(fitBox(cloud, part, angle_step_deg));
      ClassifiedBox view = pb;
      vehicle = isVehicleClass(pb.label) || endFaceToCar(view, cfg, cloud, part) || grazingSideToCar(view, cfg) ||
                endFaceToTruck(view, cloud, part, cfg);
      part_boxes[p] = std::move(pb);
      fitted[p] = 1;
    }
    parts.push_back(std::move(part));
  }
  bool keep = vehicle;
  if (!keep && cfg.split_pole_from_piece && cfg.pole_split_max_width > 0.0f && d.x() <= cfg.car.max_length)
  {
    // A far car's low face (its bumper; the beams miss the bonnet) and a tree trunk or a post
    // beside it, joined by the range-adaptive threshold across the 0.5-0.75 m between them: one
    // part a pole (its points within pole_split_max_width of each other along x and y, at least
    // kPoleMinHeight tall) reaching kPoleMinRise above every other part, none of them taller
    // than a car. (A far van's sparse corner column is thin too, but no higher than the rest.)
    int poles = 0;
    float pole_top = 0.0f, rest_top = -std::numeric_limits<float>::max();
    bool low_rest = true;
    for (const Bounds& e : bounds)
    {
      if (e.x1 - e.x0 <= cfg.pole_split_max_width && e.y1 - e.y0 <= cfg.pole_split_max_width &&
          e.z1 - e.z0 >= kPoleMinHeight)
        ++poles, pole_top = e.z1;
      else
      {
        low_rest = low_rest && e.z1 - e.z0 <= cfg.car.max_height;
        rest_top = std::max(rest_top, e.z1);
      }
    }
    keep = poles == 1 && low_rest && pole_top >= rest_top + kPoleMinRise;
  }
  if (!keep)
  {
    parts.clear();
    return parts;
  }
  for (std::size_t p = 0; p < parts.size(); ++p)
    if (!fitted[p])
      part_boxes[p] = classified(fitBox(cloud, parts[p], angle_step_deg));
  return parts;
}

/// Every fitted box, single or joined, stands on the ground (when known) before it is classified.
ClassifiedBox classifiedBox(FittedBox box, const ClassifierConfig& cfg, const GroundHeightGrid* ground)
{
  ClassifiedBox b;
  b.box = std::move(box);
  const FittedBox own = b.box;  // heights of its points alone
  if (ground)
    standOnGround(b.box, *ground, cfg.ground_search_radius, cfg.ground_fallback_radius);
  b.label = classify(b.box, cfg, b.confidence);
  // Ground from the wide fallback search may lie off the object's own (a slope, a kerb): the
  // box keeps a class only when its points alone give the same one.
  float own_confidence;
  if (b.box.ground_far && b.label != kClassUnknown && classify(own, cfg, own_confidence) != b.label)
    b.label = kClassUnknown, b.confidence = 0.0f;
  return b;
}

/// A footprint as seen from the sensor (the cloud's origin): the bearing of its bounding box's
/// centre, its vertices' bearings relative to that (lo <= 0 <= hi) and their ranges (near, far).
struct Sight
{
  float centre = 0.0f, lo = 0.0f, hi = 0.0f, near = 0.0f, far = 0.0f;
};

Sight sightOf(const FittedBox& box, const Extent& ext)
{
  Sight v;
  const Eigen::Vector2f c = 0.5f * (ext.lo + ext.hi);
  v.centre = std::atan2(c.y(), c.x());
  v.near = std::numeric_limits<float>::max();
  for (const auto& p : box.footprint)
  {
    const float d = std::remainder(std::atan2(p.y(), p.x()) - v.centre, 2.0f * static_cast<float>(M_PI));
    v.lo = std::min(v.lo, d), v.hi = std::max(v.hi, d);
    v.near = std::min(v.near, p.norm()), v.far = std::max(v.far, p.norm());
  }
  return v;
}

/// A roof line: one ring's returns off a far car's roof, a strip at most kRoofLineMaxHeight high
/// and kRoofLineMaxWidth wide, its top within kRoofLineTopStep of the top of @p face (the face or
/// windshield seen in front of it).
constexpr float kRoofLineMaxHeight = 0.15f, kRoofLineMaxWidth = 0.3f, kRoofLineTopStep = 0.3f;
bool isRoofLineBehind(const FittedBox& line, const FittedBox& face)
{
  return line.pointsHeight() <= kRoofLineMaxHeight && line.dimensions.y() <= kRoofLineMaxWidth &&
         std::fabs(line.top() - face.top()) <= kRoofLineTopStep;
}

/// The union of two groups' point indices, each sorted: a linear merge keeps it sorted.
std::vector<int> unionOf(const std::vector<int>& a, const std::vector<int>& b)
{
  std::vector<int> joined(a.size() + b.size());
  std::merge(a.begin(), a.end(), b.begin(), b.end(), joined.begin());
  return joined;
}

/// Groups @p ra and @p rb (roots of @p sets) become one, with the points @p joined and the box
/// @p merged at its root.
void commitJoin(DisjointSet& sets, Clusters& members, std::vector<ClassifiedBox>& out, int ra, int rb,
                std::vector<int> joined, ClassifiedBox merged)
{
  sets.unite(ra, rb);
  const int root = sets.find(ra);
  members[root] = std::move(joined);
  out[root] = std::move(merged);
}

/// Keeps the groups that are roots of @p sets (points in @p members, boxes in @p out), in order
/// of their smallest point index (clusters come ordered by it and a root is its set's smallest
/// cluster index): their points into @p clusters, their boxes in @p out.
void keepRoots(DisjointSet& sets, Clusters& members, std::vector<ClassifiedBox>& out, Clusters& clusters)
{
  Clusters kept_clusters;
  std::vector<ClassifiedBox> kept_out;
  for (std::size_t i = 0; i < members.size(); ++i)
    if (sets.find(static_cast<int>(i)) == static_cast<int>(i))
    {
      kept_clusters.push_back(std::move(members[i]));
      kept_out.push_back(std::move(out[i]));
    }
  clusters = std::move(kept_clusters);
  out = std::move(kept_out);
}

/// Boxes for every cluster, then the joining of fragments (see detectObjects).
void joinFragments(const Cloud& cloud, Clusters& clusters, const ClassifierConfig& cfg, float angle_step_deg,
                   float merge_gap, std::vector<ClassifiedBox>& out, float merge_gap_range_factor,
                   const GroundHeightGrid* ground)
{
  const auto classified = [&](FittedBox box) { return classifiedBox(std::move(box), cfg, ground); };
  std::size_t n = clusters.size();
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = classified(fitBox(cloud, clusters[i], angle_step_deg));
  // People standing in a group: one part per person; a vehicle joined with what stands beside
  // it (split_merged_vehicles): its parts at the fixed tolerance, parts smaller than the
  // clustering's min_points dropped. A cut cluster's first part takes its place, the others go
  // to the end, and the clusters are put back in order of their smallest point index, as the
  // joining below relies on (a cluster's indices are sorted).
  {
    std::vector<ClassifiedBox> part_boxes;
    for (std::size_t i = 0; i < n; ++i)
    {
      auto parts = splitPersonGroup(cloud, clusters[i], out[i], cfg, angle_step_deg, part_boxes, classified);
      if (parts.empty())
        parts = splitMergedVehicle(cloud, clusters[i], out[i], cfg, angle_step_deg, part_boxes, classified);
      if (parts.empty())
        continue;
      clusters[i] = std::move(parts[0]);
      out[i] = std::move(part_boxes[0]);
      for (std::size_t k = 1; k < parts.size(); ++k)
      {
        clusters.push_back(std::move(parts[k]));
        out.push_back(std::move(part_boxes[k]));
      }
    }
    if (clusters.size() != n)
    {
      std::vector<std::size_t> order(clusters.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(),
                [&](std::size_t a, std::size_t b) { return clusters[a].front() < clusters[b].front(); });
      Clusters sorted_clusters;
      std::vector<ClassifiedBox> sorted_out;
      sorted_clusters.reserve(order.size());
      sorted_out.reserve(order.size());
      for (std::size_t k : order)
      {
        sorted_clusters.push_back(std::move(clusters[k]));
        sorted_out.push_back(std::move(out[k]));
      }
      clusters = std::move(sorted_clusters);
      out = std::move(sorted_out);
      n = clusters.size();
    }
  }
  if (!(merge_gap > 0.0f) || n < 2)
    return;

  // Candidate pairs: bounding boxes within the gap, heights overlapping, classes allowing it,
  // and a combined extent no longer than the longest vehicle class.
  // Bounds of the union of the vehicle classes, for cheap rejections before any fit.
  const float max_diag = std::max({ std::hypot(cfg.car.max_length, cfg.car.max_width),
                                    std::hypot(cfg.truck.max_length, cfg.truck.max_width),
                                    std::hypot(cfg.bus.max_length, cfg.bus.max_width) });
  const float min_len = std::min({ cfg.car.min_length, cfg.truck.min_length, cfg.bus.min_length });
  const float min_height = std::min({ cfg.car.min_height, cfg.truck.min_height, cfg.bus.min_height });
  const float max_height = std::max({ cfg.car.max_height, cfg.truck.max_height, cfg.bus.max_height });
  std::vector<Extent> ext(n);
  std::vector<float> gap_limit(n);  // the gap allowed at each box's range (its nearest corner)
  std::vector<float> near_range(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    ext[i] = extentOf(out[i].box);
    near_range[i] = nearRange(ext[i]);
    gap_limit[i] = std::max(merge_gap, merge_gap_range_factor * near_range[i]);
  }
  const bool shadow_joins = cfg.join_unknown_fragments && cfg.merge_gap_shadow > 0.0f;
  // The shadow gap allowed at each box's range.
  std::vector<float> shadow_gap(n);
  for (std::size_t i = 0; i < n; ++i)
    shadow_gap[i] = std::max(cfg.merge_gap_shadow, cfg.merge_gap_shadow_range_factor * near_range[i]);
  // The gap between two boxes' bounding boxes (a lower bound of their footprints' gap), and the
  // shadow gap of a pair: the nearer's, the smaller.
  const auto boxGap = [&](std::size_t a, std::size_t b) {
    return (ext[a].lo - ext[b].hi).cwiseMax(ext[b].lo - ext[a].hi).cwiseMax(0.0f).norm();
  };
  const auto pairShadowGap = [&](std::size_t a, std::size_t b) { return std::min(shadow_gap[a], shadow_gap[b]); };
  const auto isUnknown = [&](std::size_t i) { return out[i].label == kClassUnknown; };
  // Sights computed on demand, once per box.
  std::vector<Sight> sights(n);
  std::vector<char> sight_known(n, 0);
  const auto sightAt = [&](std::size_t i) -> const Sight& {
    if (!sight_known[i])
      sights[i] = sightOf(out[i].box, ext[i]), sight_known[i] = 1;
    return sights[i];
  };
  // One of a and b lies wholly beyond the other (its nearest footprint vertex no nearer than the
  // other's farthest) and at least half inside the other's bearing interval.
  const auto inShadow = [&](std::size_t a, std::size_t b) {
    const Sight &sa = sightAt(a), &sb = sightAt(b);
    const bool a_nearer = sa.far <= sb.near;
    if (!a_nearer && sb.far > sa.near)  // neither lies beyond the other
      return false;
    if (near_range[a_nearer ? a : b] < 1.0f)  // around the sensor bearings mean little
      return false;
    const Sight &sn = a_nearer ? sa : sb, &sf = a_nearer ? sb : sa;
    const float shift = std::remainder(sf.centre - sn.centre, 2.0f * static_cast<float>(M_PI));
    const float lo = sf.lo + shift, hi = sf.hi + shift;
    const float overlap = std::min(hi, sn.hi) - std::max(lo, sn.lo);
    return overlap >= 0.5f * (hi - lo);
  };
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ext[a].lo.x() < ext[b].lo.x(); });
  // A person-sized fragment far off, seen wholly behind an unknown fragment (in its shadow, within
  // the shadow gap): the middle of a far car seen end-on (its windshield, behind its face, over
  // the hood the beams miss) has a cyclist's size. It joins as an unknown fragment would, and
  // keeps its class when it joins nothing. So does one seen in front of a roof line
  // (person_before_roof_line): the face or windshield of a far car seen end-on, the ring over its
  // roof behind it. (Letting one seen in front of any unknown fragment join, into vehicles only,
  // took one more parked car under 5 % split on three bags but cost hilly_street seed 2's vehicle
  // HOTA 0.861 -> 0.848.)
  std::vector<std::pair<std::size_t, ClassifiedBox>> shadowed;  // index, its box as classified
  std::vector<int> roof_of(n, -1);  // a person-sized piece shadowed for the roof line behind it: that line
  if (shadow_joins && cfg.shadowed_person_min_range > 0.0f)
  {
    // Found first, relabelled after: a person is no other person's unknown fragment.
    for (std::size_t a = 0; a < n; ++a)
    {
      if (!isPersonClass(out[a].label) || near_range[a] < cfg.shadowed_person_min_range)
        continue;
      for (std::size_t b = 0; b < n; ++b)
      {
        if (!isUnknown(b))
          continue;
        const float gap = pairShadowGap(a, b);
        if (boxGap(a, b) > gap)
          continue;
        const bool behind = sightAt(b).far <= sightAt(a).near;
        const bool before_roof = !behind && cfg.person_before_roof_line && isRoofLineBehind(out[b].box, out[a].box) &&
                                 sightAt(a).far <= sightAt(b).near;
        if (!(behind || before_roof) || !inShadow(a, b) || !footprintsWithin(out[a].box.footprint, out[b].box.footprint, gap))
          continue;
        shadowed.emplace_back(a, out[a]);
        if (before_roof)
          roof_of[a] = static_cast<int>(b);
        break;
      }
    }
    for (const auto& s : shadowed)
      out[s.first].label = kClassUnknown, out[s.first].confidence = 0.0f;
  }
  std::vector<char> took_part(shadowed.empty() ? 0 : n, 0);
  // Shadowed persons that joined nothing get their class back.
  const auto restoreShadowed = [&]() {
    for (auto& s : shadowed)
      if (!took_part[s.first])
        out[s.first] = std::move(s.second);
  };
  struct Pair
  {
    float gap;
    int a, b;
    float limit;         // the larger gap allowed for the nearer of the two
    float shadow_limit;  // the shadow gap for two unknowns, one in the other's shadow, else 0
  };
  std::vector<Pair> pairs;
  for (std::size_t ia = 0; ia < n; ++ia)
  {
    const std::size_t a = order[ia];
    if (isPersonClass(out[a].label))
      continue;
    // The pair's limit is that of the nearer box, so at most a's own (or the shadow gap).
    const float reach_a = shadow_joins && isUnknown(a) ? std::max(gap_limit[a], shadow_gap[a]) : gap_limit[a];
    for (std::size_t ib = ia + 1; ib < n && ext[order[ib]].lo.x() <= ext[a].hi.x() + reach_a; ++ib)
    {
      const std::size_t b = order[ib];
      if (isPersonClass(out[b].label) || (isVehicleClass(out[a].label) && isVehicleClass(out[b].label)))
        continue;
      // Two unknown fragments may join into an unknown box (join_unknown_fragments): no vehicle's
      // minimum length or height for them (the upper half of a car behind a crest).
      const bool unknown_pair = cfg.join_unknown_fragments && isUnknown(a) && isUnknown(b);
      const float limit = std::min(gap_limit[a], gap_limit[b]);
      const float reach = unknown_pair && shadow_joins ? std::max(limit, pairShadowGap(a, b)) : limit;
      const Extent &ea = ext[a], &eb = ext[b];
      if (eb.lo.y() > ea.hi.y() + reach || ea.lo.y() > eb.hi.y() + reach)
        continue;
      if (eb.z_lo > ea.z_hi + reach || ea.z_lo > eb.z_hi + reach)
        continue;
      const Eigen::Vector2f span = ea.hi.cwiseMax(eb.hi) - ea.lo.cwiseMin(eb.lo);
      const float height = std::max(ea.z_hi, eb.z_hi) - std::min(ea.z_lo, eb.z_lo);
      if (span.norm() > max_diag || height > max_height ||
          (!unknown_pair && (span.maxCoeff() < min_len * 0.7f || height < min_height)))
        continue;
      // Ordered by the gap between the bounding boxes; the footprints themselves are checked when
      // the pair comes up.
      const float gap = boxGap(a, b);
      const float shadow_limit = unknown_pair && shadow_joins && gap <= reach && inShadow(a, b) ? reach : 0.0f;
      if (gap > limit && shadow_limit == 0.0f)
        continue;
      pairs.push_back({ gap, static_cast<int>(std::min(a, b)), static_cast<int>(std::max(a, b)), limit, shadow_limit });
    }
  }
  if (pairs.empty())
  {
    restoreShadowed();
    return;
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.gap < y.gap || (x.gap == y.gap && (x.a < y.a || (x.a == y.a && x.b < y.b)));
  });

  DisjointSet sets(n);
  std::vector<std::vector<Eigen::Vector2f>> footprints(n);  // of the original clusters
  for (std::size_t i = 0; i < n; ++i)
    footprints[i] = out[i].box.footprint;
  Clusters members(std::move(clusters));  // points of each group, at its root
  for (const Pair& p : pairs)
  {
    bool unknown_pair = false;  // two unknown fragments that together fit inside a car's size
    const int ra = sets.find(p.a), rb = sets.find(p.b);
    const float max_height = roof_of[p.a] == p.b || roof_of[p.b] == p.a ? kRoofFaceMaxHeight : 0.0f;
    if (ra == rb || isPersonClass(out[ra].label) || isPersonClass(out[rb].label) ||
        (isVehicleClass(out[ra].label) && isVehicleClass(out[rb].label)))
      continue;
    // Farther apart than the gap, but within the shadow gap of two unknowns: a shadow join,
    // which may only mend one car (both still unknown, the result no larger than a car).
    bool shadow = false;
    if (!footprintsWithin(footprints[p.a], footprints[p.b], p.limit))
    {
      if (!(p.shadow_limit > 0.0f && out[ra].label == kClassUnknown && out[rb].label == kClassUnknown &&
            footprintsWithin(footprints[p.a], footprints[p.b], p.shadow_limit)))
        continue;
      shadow = true;
    }
    // A cheap trial first: the minimum-area rectangle of the two footprints must already fit a
    // vehicle class (the search-based fit below is at least as long, rarely wider).
    {
      std::vector<Eigen::Vector2f> corners(out[ra].box.footprint);
      corners.insert(corners.end(), out[rb].box.footprint.begin(), out[rb].box.footprint.end());
      const Eigen::Vector2f lw = minAreaRectangle(corners);
      const float z_lo = std::min(out[ra].box.min_z, out[rb].box.min_z);
      const float z_hi = std::max(out[ra].box.top(), out[rb].box.top());
      FittedBox trial;
      trial.dimensions = Eigen::Vector3f(lw.x(), lw.y(), z_hi - z_lo);
      float confidence;
      unknown_pair = cfg.join_unknown_fragments && out[ra].label == kClassUnknown &&
                     out[rb].label == kClassUnknown && withinCar(trial.dimensions, cfg, max_height);
      if ((!isVehicleClass(classify(trial, cfg, confidence)) || shadow) && !unknown_pair)
        continue;
    }
    std::vector<int> joined = unionOf(members[ra], members[rb]);
    ClassifiedBox merged =
        classified(detail::fitBoxWithHulls(cloud, joined, out[ra].box.footprint, out[rb].box.footprint, angle_step_deg));
    // A car's rear face and its roof line, joined, have a cyclist's size seen side-on.
    if (!isVehicleClass(merged.label))
      endFaceToCar(merged, cfg, cloud, joined);
    if (!isVehicleClass(merged.label) && out[ra].label == kClassUnknown && out[rb].label == kClassUnknown)
      steppedEndToCar(merged, cfg, cloud, joined, &out[ra].box, &out[rb].box);
    // Two unknown pieces each longer than a person's fragment that together have a person's
    // size: a far parked car's face and the roof line behind it, or its face and a sliver of its
    // side (fragment_pair_min_length). One unknown box.
    if (unknown_pair && isPersonClass(merged.label) && cfg.fragment_pair_min_length > 0.0f &&
        std::min(out[ra].box.dimensions.x(), out[rb].box.dimensions.x()) >= cfg.fragment_pair_min_length)
      merged.label = kClassUnknown, merged.confidence = 0.0f;
    if (!isVehicleClass(merged.label) && !(unknown_pair && merged.label == kClassUnknown &&
                                      withinCar(merged.box.dimensions, cfg, max_height)))
      continue;
    if (shadow && !withinCar(merged.box.dimensions, cfg, max_height))
      continue;
    if (!took_part.empty())
      took_part[ra] = took_part[rb] = 1;
    commitJoin(sets, members, out, ra, rb, std::move(joined), std::move(merged));
  }
  restoreShadowed();
  keepRoots(sets, members, out, clusters);
}
}  // namespace

namespace
{
/// Line joins (ClassifierConfig::line_join_max_gap): pieces this far off each other's axis, with
/// tops this close, along axes this parallel (when both are long enough to have one) are one line.
constexpr float kLineMaxOffset = 0.5f;
/// and the offset allowed grows by this per metre along the axis between the centres (a box's
/// axis is fitted to within a few degrees: 3 deg is 0.05 m a metre)
constexpr float kLineOffsetPerMetre = 0.05f;
constexpr float kLineMaxTopStep = 0.4f;
constexpr float kLineMaxSlope = 0.15f;  ///< and the tops' step may grow by this per metre between centres (a hill)
constexpr float kLineMaxAngle = 8.0f * static_cast<float>(M_PI) / 180.0f;
constexpr float kLineAxisMinLength = 1.5f;
/// A line piece is at least this long (m): a car's sliver (a pillar, a mirror) is shorter.
constexpr float kLinePieceMinLength = 1.0f;
/// A line piece wider than line_join_max_width is at least this many times as long as it is
/// wide: a hedge's 7.5 x 1.7 m tilted box is, a parked car's 6.4 x 1.8 m box with a fragment of
/// the next car, or a bench's, is not.
constexpr float kLineWideMinAspect = 4.0f;
/// A gap up to this long needs no occluder; an occluder lies this far off the line at least.
constexpr float kLineTouch = 0.3f;
constexpr float kLineOccluderOffset = 1.0f;
/// An occluder's outline is taken this much wider than its returns on either side (rad; 0.2
/// deg, about a spinning lidar's azimuth step): its edge lies between its last return and the
/// next ray's.
constexpr float kLineBearingMargin = 0.2f * static_cast<float>(M_PI) / 180.0f;

/// A line joined to a person-sized piece is at least this long (m), as is one that absorbs
/// small fragments (absorbSlivers).
constexpr float kLineMinLengthForPerson = 3.0f;
/// absorbSlivers: a line takes fragments whose centre is at most this far off its box (m).
constexpr float kLineAbsorbMargin = 0.3f;

/// A thin, elongated box: a piece of a hedge, a fence or a wall. A person-sized box (a short
/// stretch of hedge seen between two parked cars has a cyclist's size) needs only to be half as
/// long again as it is wide, and joins only a line of another class kLineMinLengthForPerson long.
/// A piece of no class longer than the largest car and kLineWideMinAspect times as long as it is
/// wide may be up to line_join_long_max_width wide (a hedge's box tilted by the ground points at
/// its foot); no car is such a piece, nor a car's box lengthened by a fragment.
bool isLinePiece(const ClassifiedBox& b, const ClassifierConfig& cfg)
{
  const Eigen::Vector3f& d = b.box.dimensions;
  if (d.y() > cfg.line_join_max_width)
    return b.label == kClassUnknown && d.y() <= cfg.line_join_long_max_width && d.x() > cfg.car.max_length &&
           d.x() >= kLineWideMinAspect * d.y();
  return d.x() >= std::max((isPersonClass(b.label) ? 1.5f : 2.0f) * d.y(), kLinePieceMinLength);
}

/// A stub (ClassifierConfig::line_join_stubs): a piece of no class or a person's, no side
/// longer than a line's width, too short or too stubby for a line piece. It joins a line piece
/// of no class as another line piece would (mayJoinLine, lineGap, gapHidden), never another
/// stub: a hedge's end face seen along it, a stretch of it seen between two occluders.
bool isLineStub(const ClassifiedBox& b, const ClassifierConfig& cfg)
{
  const Eigen::Vector3f& d = b.box.dimensions;
  return cfg.line_join_stubs && (b.label == kClassUnknown || isPersonClass(b.label)) &&
         std::max(d.x(), d.y()) <= cfg.line_join_max_width && !isLinePiece(b, cfg);
}

/// Line pieces @p a and @p b may join (a person-sized one only to a long line of another class).
bool mayJoinLine(const ClassifiedBox& a, const ClassifiedBox& b)
{
  const bool pa = isPersonClass(a.label), pb = isPersonClass(b.label);
  return !(pa && pb) && (!pa || b.box.dimensions.x() >= kLineMinLengthForPerson) &&
         (!pb || a.box.dimensions.x() >= kLineMinLengthForPerson);
}

/// The top of a line piece's points within kLineEndBand of one end of its box, along its axis,
/// and that end: a hedge along a climb rises with the road, so its box's top is its uphill end's
/// and says little about the end next to a gap.
struct EndTop
{
  Eigen::Vector2f at;
  float top;
};
/// The end tops of a group of joined line pieces: its pieces' ends.
using EndTops = std::vector<EndTop>;
constexpr float kLineEndBand = 1.0f;

/// The two end tops of the points @p cluster of box @p b.
EndTops endTopsOf(const Cloud& cloud, const std::vector<int>& cluster, const FittedBox& b)
{
  const Eigen::Vector2f c = b.center.head<2>(), u(std::cos(b.yaw), std::sin(b.yaw));
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (int i : cluster)
  {
    const auto& p = cloud.points[static_cast<std::size_t>(i)];
    const float t = u.dot(Eigen::Vector2f(p.x, p.y) - c);
    lo = std::min(lo, t), hi = std::max(hi, t);
  }
  float top_lo = -std::numeric_limits<float>::max(), top_hi = top_lo;
  for (int i : cluster)
  {
    const auto& p = cloud.points[static_cast<std::size_t>(i)];
    const float t = u.dot(Eigen::Vector2f(p.x, p.y) - c);
    if (t <= lo + kLineEndBand)
      top_lo = std::max(top_lo, p.z);
    if (t >= hi - kLineEndBand)
      top_hi = std::max(top_hi, p.z);
  }
  return { { c + lo * u, top_lo }, { c + hi * u, top_hi } };
}

/// The top of the end in @p tops nearest @p p.
const EndTop& nearestEnd(const EndTops& tops, const Eigen::Vector2f& p)
{
  std::size_t best = 0;
  for (std::size_t k = 1; k < tops.size(); ++k)
    if ((tops[k].at - p).squaredNorm() < (tops[best].at - p).squaredNorm())
      best = k;
  return tops[best];
}

/**
 * Two line pieces on one line: a's axis (a the longer) carries b within kLineMaxOffset, plus
 * @p offset_per_metre for every metre along the axis between their centres, their tops within
 * kLineMaxTopStep plus kLineMaxSlope a metre between their centres, or (given their end tops
 * @p ea, @p eb) the tops of their ends on either side of the gap within kLineMaxTopStep plus
 * kLineMaxSlope a metre between those ends and their bands. Returns the gap between their
 * footprints along that axis (negative: overlapping) with its ends in @p g0 and @p g1,
 * or NaN when they are not on one line.
 */
float lineGap(const FittedBox& a, const FittedBox& b, float offset_per_metre, Eigen::Vector2f& g0, Eigen::Vector2f& g1,
              const EndTops* ea = nullptr, const EndTops* eb = nullptr)
{
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (a.dimensions.x() >= kLineAxisMinLength && b.dimensions.x() >= kLineAxisMinLength &&
      std::fabs(std::remainder(a.yaw - b.yaw, static_cast<float>(M_PI))) > kLineMaxAngle)
    return nan;
  const Eigen::Vector2f c = a.center.head<2>(), u(std::cos(a.yaw), std::sin(a.yaw)), nrm(-u.y(), u.x());
  const Eigen::Vector2f d = b.center.head<2>() - c;
  if (std::fabs(nrm.dot(d)) > kLineMaxOffset + offset_per_metre * std::fabs(u.dot(d)))
    return nan;
  const auto span = [&](const FittedBox& f, float& lo, float& hi) {
    lo = std::numeric_limits<float>::max(), hi = -lo;
    for (const auto& v : f.footprint)
      lo = std::min(lo, u.dot(v - c)), hi = std::max(hi, u.dot(v - c));
  };
  float a0, a1, b0, b1;
  span(a, a0, a1);
  span(b, b0, b1);
  // When b lies before a, g0 is b's end. Either way the tops compared below are those of the
  // ends that face each other.
  const bool b_first = !(b0 - a1 >= a0 - b1);
  float gap;
  if (!b_first)
    g0 = c + a1 * u, g1 = c + b0 * u, gap = b0 - a1;
  else
    g0 = c + b1 * u, g1 = c + a0 * u, gap = a0 - b1;
  const auto stepWithin = [](float top_a, float top_b, float distance) {
    return std::fabs(top_a - top_b) <= kLineMaxTopStep + kLineMaxSlope * distance;
  };
  if (stepWithin(a.top(), b.top(), d.norm()))
    return gap;
  if (ea && eb && !ea->empty() && !eb->empty())
  {
    const EndTop& ta = nearestEnd(*ea, b_first ? g1 : g0);
    const EndTop& tb = nearestEnd(*eb, b_first ? g0 : g1);
    if (stepWithin(ta.top, tb.top, (ta.at - tb.at).norm() + 2.0f * kLineEndBand))
      return gap;
  }
  return nan;
}

/**
 * The gap between line pieces @p ra and @p rb (roots of @p sets) from @p g0 to @p g1 on
 * @p line's axis is hidden from the sensor: the bearings of the gap on the line's near face
 * (half its width towards the sensor, where a return would come from) are covered, but for a
 * tenth of them at either end, by the union of the bearing intervals (widened by
 * kLineBearingMargin) of other boxes that lie nearer than the gap less 0.5 m and at least
 * kLineOccluderOffset off the line's axis. Boxes on
 * the line do not count: seen along a row of parked cars, the gap between two lies in the
 * nearer ones' own shadow, which says nothing. With @p need_occluder, at least one such box must
 * reach the gap's bearings (a gap along the line of sight spans none and is otherwise hidden).
 */
bool gapHidden(const std::vector<ClassifiedBox>& out, const std::vector<Sight>& sights, DisjointSet& sets, int ra,
               int rb, const FittedBox& line, const Eigen::Vector2f& g0, const Eigen::Vector2f& g1,
               bool need_occluder = false)
{
  const Eigen::Vector2f c = line.center.head<2>(), u(std::cos(line.yaw), std::sin(line.yaw)), nrm(-u.y(), u.x());
  const Eigen::Vector2f toward = (nrm.dot(c) > 0.0f ? -nrm : nrm) * (0.5f * line.dimensions.y());
  const Eigen::Vector2f p0 = g0 + toward, p1 = g1 + toward;
  const float two_pi = 2.0f * static_cast<float>(M_PI);
  const float ref = std::atan2(p0.y(), p0.x());  // bearings relative to the gap's first end
  float lo = 0.0f, hi = std::remainder(std::atan2(p1.y(), p1.x()) - ref, two_pi);
  if (hi < lo)
    std::swap(lo, hi);
  const float range = std::min(p0.norm(), p1.norm());
  const float margin = 0.1f * (hi - lo);
  lo += margin, hi -= margin;
  std::vector<std::pair<float, float>> cover;
  for (std::size_t o = 0; o < out.size(); ++o)
  {
    const int ro = sets.find(static_cast<int>(o));
    if (ro == ra || ro == rb || !(sights[o].near < range - 0.5f) ||
        std::fabs(nrm.dot(out[o].box.center.head<2>() - c)) < kLineOccluderOffset)
      continue;
    // An occluder's outline reaches up to an azimuth step beyond its outermost returns.
    const float shift = std::remainder(sights[o].centre - ref, two_pi);
    const float o_lo = shift + sights[o].lo - kLineBearingMargin, o_hi = shift + sights[o].hi + kLineBearingMargin;
    if (o_hi >= lo && o_lo <= hi)
      cover.emplace_back(o_lo, o_hi);
  }
  if (need_occluder && cover.empty())  // a gap along the line of sight spans no bearing at all
    return false;
  std::sort(cover.begin(), cover.end());
  float reached = lo;
  for (const auto& iv : cover)
  {
    if (iv.first > reached)
      return false;
    reached = std::max(reached, iv.second);
    if (reached >= hi)
      return true;
  }
  return reached >= hi;
}

/// A candidate join of boxes a and b, gap apart: pairs are tried closest first, ties by index.
struct GapPair
{
  float gap;
  int a, b;
  bool operator<(const GapPair& o) const
  {
    return gap < o.gap || (gap == o.gap && (a < o.a || (a == o.a && b < o.b)));
  }
};

/**
 * Tries @p pairs of boxes in @p out closest first, with their groups' current roots ra, rb:
 * accept(pair, ra, rb, sights, sets) says whether they may join (sights: every box's as it was
 * before any join, for gapHidden); their joined box, fitted and classified again, then goes to
 * keep(pair, ra, rb, merged), which may change it and says whether the join is made. The groups
 * left are put back into @p clusters and @p out (keepRoots).
 */
template <class Accept, class Keep>
void joinPairs(const Cloud& cloud, std::vector<GapPair>& pairs, Clusters& clusters, std::vector<ClassifiedBox>& out,
               const ClassifierConfig& cfg, float angle_step_deg, const GroundHeightGrid* ground, Accept accept,
               Keep keep)
{
  if (pairs.empty())
    return;
  std::vector<Sight> sights(out.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    sights[i] = sightOf(out[i].box, extentOf(out[i].box));
  std::sort(pairs.begin(), pairs.end());
  DisjointSet sets(out.size());
  Clusters members(std::move(clusters));
  for (const GapPair& p : pairs)
  {
    const int ra = sets.find(p.a), rb = sets.find(p.b);
    if (ra == rb || !accept(p, ra, rb, sights, sets))
      continue;
    std::vector<int> joined = unionOf(members[ra], members[rb]);
    ClassifiedBox merged = classifiedBox(
        detail::fitBoxWithHulls(cloud, joined, out[ra].box.footprint, out[rb].box.footprint, angle_step_deg), cfg, ground);
    if (!keep(p, ra, rb, merged))
      continue;
    commitJoin(sets, members, out, ra, rb, std::move(joined), std::move(merged));
  }
  keepRoots(sets, members, out, clusters);
}

/**
 * A hedge, a fence or a wall seen behind parked cars, trees and poles is cut into pieces along
 * its line, each a box of its own (and some of car size). Two line pieces (isLinePiece,
 * mayJoinLine) on one line (lineGap) join when the gap between them is at most
 * cfg.line_join_max_gap and hidden from the sensor (gapHidden); gaps up to kLineTouch need no
 * occluder. The joined box is fitted and classified again and must still be a line piece, not
 * a person. Pairs are tried closest first; see detectObjects.
 */
void joinOccludedLines(const Cloud& cloud, Clusters& clusters, const ClassifierConfig& cfg, float angle_step_deg,
                       std::vector<ClassifiedBox>& out, const GroundHeightGrid* ground)
{
  const std::size_t n = out.size();
  if (!(cfg.line_join_max_gap > 0.0f) || n < 2)
    return;
  std::vector<int> pieces;
  for (std::size_t i = 0; i < n; ++i)
    if (isLinePiece(out[i], cfg) || isLineStub(out[i], cfg))
      pieces.push_back(static_cast<int>(i));
  if (pieces.size() < 2)
    return;
  // A stub joins only a line piece of no class (a joined box is a line piece, never a stub):
  // not another stub, and not a car's side, which an end face of the car parked behind it
  // would lengthen along the row.
  const auto mayJoin = [&](int a, int b) {
    const bool sa = isLineStub(out[a], cfg), sb = isLineStub(out[b], cfg);
    return mayJoinLine(out[a], out[b]) && !(sa && sb) && (!sa || out[b].label == kClassUnknown) &&
           (!sb || out[a].label == kClassUnknown);
  };
  // The end tops of every piece, then of every group at its root.
  std::vector<EndTops> tops(n);
  for (int i : pieces)
    tops[i] = endTopsOf(cloud, clusters[i], out[i].box);
  // The gap between two pieces along the longer one's axis (that piece is the line).
  Eigen::Vector2f g0, g1;
  const FittedBox* line = nullptr;
  const auto gapOf = [&](int a, int b) {
    const bool a_longer = out[a].box.dimensions.x() >= out[b].box.dimensions.x();
    const int l = a_longer ? a : b, o = a_longer ? b : a;
    line = &out[l].box;
    // A person-sized piece only within kLineMaxOffset: a person or a car's end face beside the
    // end of a long wall is no part of it.
    const bool person = isPersonClass(out[a].label) || isPersonClass(out[b].label);
    return lineGap(*line, out[o].box, person ? 0.0f : kLineOffsetPerMetre, g0, g1, &tops[l], &tops[o]);
  };
  // Pieces whose centres lie farther apart than any pair lineGap() could give a gap of at most
  // line_join_max_gap are skipped before it: along the line's axis the other's centre lies at
  // most the gap plus both footprints' reach from their centres away, across it kLineMaxOffset
  // plus kLineOffsetPerMetre of that (1 m to spare for roundings). Most pairs of a sweep are.
  std::vector<float> reach(n, 0.0f);
  for (int i : pieces)
    for (const auto& v : out[i].box.footprint)
      reach[i] = std::max(reach[i], (v - out[i].box.center.head<2>()).norm());
  const auto tooFar = [&](int a, int b) {
    const float along = cfg.line_join_max_gap + reach[a] + reach[b];
    const float most = along * (1.0f + kLineOffsetPerMetre) + kLineMaxOffset + 1.0f;
    return (out[a].box.center.head<2>() - out[b].box.center.head<2>()).squaredNorm() > most * most;
  };
  std::vector<GapPair> pairs;
  for (std::size_t x = 0; x < pieces.size(); ++x)
    for (std::size_t y = x + 1; y < pieces.size(); ++y)
    {
      const int a = pieces[x], b = pieces[y];
      if (tooFar(a, b) || !mayJoin(a, b))
        continue;
      const float gap = gapOf(a, b);
      if (gap <= cfg.line_join_max_gap)  // false for NaN
        pairs.push_back({ gap, a, b });
    }
  const auto accept = [&](const GapPair&, int ra, int rb, const std::vector<Sight>& sights, DisjointSet& sets) {
    if (!mayJoin(ra, rb))
      return false;
    const float gap = gapOf(ra, rb);
    return gap <= cfg.line_join_max_gap && (gap <= kLineTouch || gapHidden(out, sights, sets, ra, rb, *line, g0, g1));
  };
  const auto keep = [&](const GapPair&, int ra, int rb, const ClassifiedBox& merged) {
    if (!isLinePiece(merged, cfg) || isPersonClass(merged.label))
      return false;
    tops[ra].insert(tops[ra].end(), tops[rb].begin(), tops[rb].end());
    tops[rb] = tops[ra];  // the joined group's root is one of the two
    return true;
  };
  joinPairs(cloud, pairs, clusters, out, cfg, angle_step_deg, ground, accept, keep);
}

/// A fragment that absorbSlivers may give a box: at most absorb_max_points points, no side
/// longer than absorb_max_extent.
bool isAbsorbFragment(const FittedBox& f, const ClassifierConfig& cfg)
{
  return static_cast<int>(f.num_points) <= cfg.absorb_max_points && f.dimensions.x() <= cfg.absorb_max_extent;
}

/// hidden_end_max_gap: the longest piece that may be a vehicle's cut-off end (a car's rear face
/// and the corner of its side: 1.9 x 1.2 m), and how far beyond the vehicle box's sides it may
/// reach.
constexpr float kHiddenEndMaxLength = 2.5f;
constexpr float kHiddenEndLateralMargin = 0.3f;
/// The piece's top at most this above the vehicle's (m): a car's end is no taller than the car,
/// a person walking past a low car's end is. A person-sized piece's top also at most this below
/// it (a person beside a van); an unknown piece may be lower (a car's bonnet or boot).
constexpr float kHiddenEndMaxTopStep = 0.2f;

/**
 * Piece @p piece beyond an end of vehicle box @p v along its axis, within its width plus
 * kHiddenEndLateralMargin, its top no higher than kHiddenEndMaxTopStep above v's (nor lower
 * below it, when of a person's class) and above v's bottom: the gap between them along the axis
 * (negative: overlapping), its ends in @p g0 (on v's end) and @p g1; NaN when not so placed.
 */
float hiddenEndGap(const FittedBox& v, const ClassifiedBox& piece, Eigen::Vector2f& g0, Eigen::Vector2f& g1)
{
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const FittedBox& p = piece.box;
  const float step = p.top() - v.top();
  if (step > kHiddenEndMaxTopStep || (isPersonClass(piece.label) && step < -kHiddenEndMaxTopStep) ||
      p.top() < v.min_z)
    return nan;
  const Eigen::Vector2f c = v.center.head<2>(), u(std::cos(v.yaw), std::sin(v.yaw)), nrm(-u.y(), u.x());
  const float half_l = 0.5f * v.dimensions.x(), half_w = 0.5f * v.dimensions.y() + kHiddenEndLateralMargin;
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (const auto& q : p.footprint)
  {
    if (std::fabs(nrm.dot(q - c)) > half_w)
      return nan;
    lo = std::min(lo, u.dot(q - c)), hi = std::max(hi, u.dot(q - c));
  }
  const float mid = 0.5f * (lo + hi);
  if (p.footprint.empty() || std::fabs(mid) <= half_l)  // p's middle beside v, not beyond its end
    return nan;
  const float end = mid > 0.0f ? half_l : -half_l;
  g0 = c + end * u, g1 = c + (mid > 0.0f ? lo : hi) * u;
  return mid > 0.0f ? lo - half_l : -half_l - hi;
}

/**
 * A vehicle's end seen past an occluder's shadow joins it (ClassifierConfig::hidden_end_max_gap):
 * on a parked car 20-30 m off, the shadow of a post or a tree trunk nearer the sensor cuts off
 * the car's rear face and the corner of its side, a box of a person's or cyclist's size that the
 * fragment joins leave alone (no person joins a vehicle there). Pairs of a car or truck and a
 * piece beside its end (hiddenEndGap) within the gap, hidden from the sensor by other boxes off
 * the vehicle's axis (gapHidden), are tried closest first; the joined box is fitted and
 * classified again and must still be a car or truck, or within the vehicle envelope.
 */
void joinHiddenEnds(const Cloud& cloud, Clusters& clusters, const ClassifierConfig& cfg, float angle_step_deg,
                    std::vector<ClassifiedBox>& out, const GroundHeightGrid* ground)
{
  const std::size_t n = out.size();
  if (!(cfg.hidden_end_max_gap > 0.0f) || n < 2)
    return;
  // Pieces: no vehicle, and no fragment that absorbSlivers gives a vehicle within its margin
  // while keeping the vehicle's box (a box fitted again would lose what the end-face or
  // grazing-side rules made of it).
  const auto piece = [&](std::size_t i) {
    const FittedBox& f = out[i].box;
    const bool fragment = out[i].label == kClassUnknown && isAbsorbFragment(f, cfg);
    return !isVehicleClass(out[i].label) && !fragment && f.dimensions.x() <= kHiddenEndMaxLength;
  };
  // Vehicles: cars and trucks (a van). A bus-sized box beside people is as often a building's
  // front or a shelter as a parked bus.
  const auto vehicle = [&](std::size_t i) { return out[i].label == kClassCar || out[i].label == kClassTruck; };
  std::vector<GapPair> pairs;  // a: the vehicle, b: the piece
  Eigen::Vector2f g0, g1;
  for (std::size_t v = 0; v < n; ++v)
  {
    if (!vehicle(v))
      continue;
    const FittedBox& vb = out[v].box;
    const float reach = 0.5f * vb.dimensions.head<2>().norm() + kHiddenEndMaxLength + cfg.hidden_end_max_gap;
    for (std::size_t p = 0; p < n; ++p)
    {
      if (!piece(p) || (out[p].box.center.head<2>() - vb.center.head<2>()).squaredNorm() > reach * reach)
        continue;
      const float gap = hiddenEndGap(vb, out[p], g0, g1);
      if (gap <= cfg.hidden_end_max_gap && gap > 0.0f)  // false for NaN
        pairs.push_back({ gap, static_cast<int>(v), static_cast<int>(p) });
    }
  }
  std::vector<char> joined_piece(n, 0);  // a piece joins one vehicle
  const auto accept = [&](const GapPair& pr, int rv, int rp, const std::vector<Sight>& sights, DisjointSet& sets) {
    if (joined_piece[pr.b] || !vehicle(static_cast<std::size_t>(rv)))
      return false;
    const float gap = hiddenEndGap(out[rv].box, out[rp], g0, g1);
    return gap <= cfg.hidden_end_max_gap && gap > 0.0f && gapHidden(out, sights, sets, rv, rp, out[rv].box, g0, g1, true);
  };
  const auto keep = [&](const GapPair& pr, int rv, int, ClassifiedBox& merged) {
    if (merged.label != kClassCar && merged.label != kClassTruck)
    {
      // A van's end joined to its side is often neither a car (taller than a car) nor a truck
      // (its fitted box a little narrower): within the vehicle envelope it keeps the class of
      // the vehicle box it joined.
      const Eigen::Vector3f& d = merged.box.dimensions;
      const ClassBounds envelope{ cfg.car.min_length, cfg.truck.max_length, cfg.car.min_width,
                                  cfg.truck.max_width, cfg.car.min_height, cfg.truck.max_height };
      if (!envelope.fits(d) || merged.box.pointsHeight() < cfg.vehicle_min_points_height)
        return false;
      merged.label = out[rv].label, merged.confidence = out[rv].confidence;
    }
    joined_piece[pr.b] = 1;
    return true;
  };
  joinPairs(cloud, pairs, clusters, out, cfg, angle_step_deg, ground, accept, keep);
}

/// absorb_inside: how far outside a vehicle box a piece's footprint may reach (m; a fitted box's
/// sides are a few centimetres off its points').
constexpr float kAbsorbInsideMargin = 0.2f;

/**
 * Small unknown fragments (at most absorb_max_points points, no side longer than
 * absorb_max_extent) whose centre lies within absorb_margin of a vehicle box, at heights that
 * overlap it, become part of that vehicle: their points join its cluster, the box stays. The
 * slivers of a far vehicle's pillars and edges, a few points each, otherwise sit beside its
 * box as extra detections. With line joins on, an unknown line (isLinePiece) at least
 * kLineMinLengthForPerson long takes them too within kLineAbsorbMargin: a stretch of hedge seen
 * between two occluders. With absorb_inside, an unknown piece of any size whose footprint lies
 * inside a vehicle box (within kAbsorbInsideMargin) joins the first such vehicle the same way.
 */
void absorbSlivers(Clusters& clusters, const ClassifierConfig& cfg, std::vector<ClassifiedBox>& out)
{
  if (!(cfg.absorb_margin > 0.0f))
    return;
  // Vehicles take fragments within absorb_margin; long unknown lines (a hedge) those within
  // kLineAbsorbMargin, on the line rather than beside it; far boxes (absorb_far_min_range)
  // slivers within the margin grown with range.
  struct Target
  {
    int index;
    float margin;      // a fragment's centre at most this far outside the box
    float any_margin;  // within this, of any width; beyond it, slivers only
    float c, s, x, y, half_l, half_w, z_lo, z_hi;
    float reach2;      // no fragment centre farther from the box's centre can be within margin
    bool vehicle;      // takes the unknown pieces wholly inside it (absorb_inside)
  };
  std::vector<Target> targets;
  const auto addTarget = [&](std::size_t i, float margin, float any_margin) {
    const FittedBox& b = out[i].box;
    const float half_l = 0.5f * b.dimensions.x(), half_w = 0.5f * b.dimensions.y();
    const float reach = std::hypot(half_l, half_w) + margin + 1e-3f;
    targets.push_back({ static_cast<int>(i), margin, any_margin, std::cos(b.yaw), std::sin(b.yaw), b.center.x(),
                        b.center.y(), half_l, half_w, b.center.z() - 0.5f * b.dimensions.z(),
                        b.center.z() + 0.5f * b.dimensions.z(), reach * reach,
                        cfg.absorb_inside && isVehicleClass(out[i].label) });
  };
  for (std::size_t i = 0; i < out.size(); ++i)
  {
    const float range = nearRange(extentOf(out[i].box));
    const float margin = std::max(cfg.absorb_margin, cfg.absorb_margin_range_factor * range);
    if (isVehicleClass(out[i].label))
      addTarget(i, margin, cfg.absorb_margin);
    else if (cfg.line_join_max_gap > 0.0f && out[i].label == kClassUnknown && isLinePiece(out[i], cfg) &&
             out[i].box.dimensions.x() >= kLineMinLengthForPerson)
    {
      const float line_margin = std::min(cfg.absorb_margin, kLineAbsorbMargin);
      addTarget(i, line_margin, line_margin);
    }
    else if (cfg.absorb_far_min_range > 0.0f && range >= cfg.absorb_far_min_range && !isAbsorbFragment(out[i].box, cfg) &&
             out[i].label != kClassPedestrian)
      addTarget(i, margin, -1.0f);
  }
  if (targets.empty())
    return;
  std::vector<char> gone(out.size(), 0);
  for (std::size_t i = 0; i < out.size(); ++i)
  {
    const FittedBox& f = out[i].box;
    if (out[i].label != kClassUnknown)
      continue;
    const bool is_fragment = isAbsorbFragment(f, cfg);
    int best = -1;
    float best_d = std::numeric_limits<float>::max();
    const bool thin = f.dimensions.y() <= cfg.absorb_far_max_width;
    const float fz_lo = f.center.z() - 0.5f * f.dimensions.z(), fz_hi = f.center.z() + 0.5f * f.dimensions.z();
    for (const Target& t : targets)
    {
      const float dx = f.center.x() - t.x, dy = f.center.y() - t.y;
      if (dx * dx + dy * dy > t.reach2 || t.index == static_cast<int>(i) || gone[t.index])
        continue;
      if (!is_fragment)
      {
        // No fragment: only a piece wholly inside a vehicle box joins it, the first such one.
        const auto inside = [&](const Eigen::Vector2f& q) {
          const float qx = q.x() - t.x, qy = q.y() - t.y;
          return std::fabs(t.c * qx + t.s * qy) <= t.half_l + kAbsorbInsideMargin &&
                 std::fabs(-t.s * qx + t.c * qy) <= t.half_w + kAbsorbInsideMargin;
        };
        if (t.vehicle && fz_lo <= t.z_hi && fz_hi >= t.z_lo && !f.footprint.empty() &&
            std::all_of(f.footprint.begin(), f.footprint.end(), inside))
        {
          best = t.index;
          break;
        }
        continue;
      }
      const float u = std::fabs(t.c * dx + t.s * dy) - t.half_l;
      const float w = std::fabs(-t.s * dx + t.c * dy) - t.half_w;
      const float outside = std::hypot(std::max(u, 0.0f), std::max(w, 0.0f));
      // Beyond absorb_margin (the margin grown with range, the far boxes of any class) only a
      // sliver joins: not a person cut to a fragment, beside a far car or in a group of people.
      if (outside <= t.margin && (outside <= t.any_margin || thin) && fz_lo <= t.z_hi && fz_hi >= t.z_lo &&
          outside < best_d)
        best = t.index, best_d = outside;
    }
    if (best < 0)
      continue;
    auto& into = clusters[best];
    const std::size_t mid = into.size();
    into.insert(into.end(), clusters[i].begin(), clusters[i].end());
    std::inplace_merge(into.begin(), into.begin() + mid, into.end());
    out[best].box.num_points += f.num_points;
    gone[i] = 1;
  }
  std::size_t k = 0;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!gone[i])
    {
      if (k != i)
        out[k] = std::move(out[i]), clusters[k] = std::move(clusters[i]);
      ++k;
    }
  out.resize(k), clusters.resize(k);
}

/**
 * A pedestrian box whose highest points lie on the sensor's top beam (within
 * cfg.person_fov_margin_deg of the sweep's highest elevation) is cut off by the field of view:
 * its height is unknown, and at close range a tree trunk or a pole seen up to the top beam has
 * a person's size. Such boxes become unknown (not cyclists: no post is as long as a bicycle,
 * and a cyclist uphill of the sensor rises into the top beam). The top beam is the highest elevation of the
 * sweep's returns above the sensor (the cloud's origin), taken only when at least kMinSupport
 * of them lie within the margin of it, spread over at least kMinSectors of the 72 sectors of
 * 5 deg around the sensor: a top ring that sees structure around, not the head of one tall
 * person in the open. An unknown box that would be a car were it the car's min_height tall and
 * whose points reach that beam is a car whose top is cut off (cfg.top_cut_as_car).
 */
void classifyCutByTheView(const Cloud& cloud, const Clusters& clusters, const ClassifierConfig& cfg,
                          std::vector<ClassifiedBox>& out)
{
  constexpr int kMinSupport = 100, kMinSectors = 4, kSectors = 72;
  if (!(cfg.person_fov_margin_deg > 0.0f))
    return;
  // Unknown boxes that are cars (or buses) but for their height (ClassifierConfig::top_cut_as_car,
  // top_cut_as_bus): the vehicle class it would be.
  const auto vehicleButForHeight = [&](FittedBox& box) -> uint8_t {
    if (box.num_points < static_cast<uint32_t>(std::max(0, cfg.top_cut_min_points)))
      return kClassUnknown;
    const std::pair<uint8_t, float> classes[2] = { { kClassCar, cfg.top_cut_as_car ? cfg.car.min_height : 0.0f },
                                                   { kClassBus, cfg.top_cut_as_bus ? cfg.bus.min_height : 0.0f } };
    for (const auto& c : classes)
    {
      if (!(box.dimensions.z() < c.second))
        continue;
      // Classified at the class's min height, its points' own height unchanged; then put back.
      const float z = box.dimensions.z(), lowest = box.lowest_z;
      box.dimensions.z() = c.second;
      box.lowest_z += c.second - z;
      float confidence;
      const bool fits = classify(box, cfg, confidence) == c.first;
      box.dimensions.z() = z;
      box.lowest_z = lowest;
      if (fits)
        return c.first;
    }
    return kClassUnknown;
  };
  // The label each box takes when its points reach the top beam: a pedestrian becomes unknown, an
  // unknown box the vehicle it would be; kKeep for the rest.
  constexpr uint8_t kKeep = 0xff;
  std::vector<uint8_t> cut_label(out.size(), kKeep);
  bool any = false;
  for (std::size_t i = 0; i < out.size(); ++i)
  {
    if (out[i].label == kClassPedestrian)
      cut_label[i] = kClassUnknown;
    else if (out[i].label == kClassUnknown)
    {
      const uint8_t vehicle = vehicleButForHeight(out[i].box);
      if (vehicle != kClassUnknown)
        cut_label[i] = vehicle;
    }
    any = any || cut_label[i] != kKeep;
  }
  if (!any)
    return;
  // Squared slopes (z / horizontal range) of the returns above the sensor, and their maximum.
  float top2 = 0.0f;
  for (const auto& p : cloud.points)
  {
    const float r2 = p.x * p.x + p.y * p.y;
    if (p.z > 0.0f && r2 > 1.0f)
      top2 = std::max(top2, p.z * p.z / r2);
  }
  if (!(top2 > 0.0f))
    return;
  const float band = std::tan(std::atan(std::sqrt(top2)) - cfg.person_fov_margin_deg * static_cast<float>(M_PI) / 180.0f);
  if (!(band > 0.0f))
    return;
  const float band2 = band * band;
  const auto onTopBeam = [&](const PointXYZIRL& p) {
    const float r2 = p.x * p.x + p.y * p.y;
    return p.z > 0.0f && r2 > 1.0f && p.z * p.z >= band2 * r2;
  };
  int support = 0, sectors = 0;
  std::array<bool, kSectors> seen{};
  for (const auto& p : cloud.points)
  {
    if (!onTopBeam(p))
      continue;
    ++support;
    const int k = std::min(kSectors - 1, static_cast<int>((std::atan2(p.y, p.x) + static_cast<float>(M_PI)) *
                                                          (kSectors / (2.0f * static_cast<float>(M_PI)))));
    if (!seen[k])
      seen[k] = true, ++sectors;
    if (support >= kMinSupport && sectors >= kMinSectors)
      break;
  }
  if (support < kMinSupport || sectors < kMinSectors)
    return;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (cut_label[i] != kKeep &&
        std::any_of(clusters[i].begin(), clusters[i].end(), [&](int k) { return onTopBeam(cloud.points[k]); }))
    {
      out[i].label = cut_label[i];
      out[i].confidence = cut_label[i] == kClassUnknown ? 0.0f : 0.5f;
    }
}
}  // namespace

namespace
{
/**
 * A car with a pole, a sign post or a tree trunk standing beside it, closer than the clustering
 * tolerance, is one cluster too tall for a car, unknown (ClassifierConfig::pole_split_max_width).
 * When the points of unknown box @p b higher than a car's max height above its bottom lie within
 * pole_split_max_width of each other along both of its axes (a pole, not a truck's body), the
 * points under them (within 0.15 m of their footprint, any height) are split off into @p pole;
 * the split is kept when the rest is a car, truck or bus by its own box (or an end face or a
 * grazing side). @p cluster and @p b become the rest; true when split.
 */
bool splitOffPole(const Cloud& cloud, std::vector<int>& cluster, ClassifiedBox& b, const ClassifierConfig& cfg,
                  float angle_step_deg, const GroundHeightGrid* ground, std::vector<int>& pole, ClassifiedBox& pole_box)
{
  constexpr float kMargin = 0.15f;  // around the tall part's footprint (m)
  constexpr std::size_t kMinTall = 3, kMinRest = 5;
  if (!(cfg.pole_split_max_width > 0.0f) || b.label != kClassUnknown ||
      !(b.box.dimensions.z() > cfg.car.max_height) || b.box.dimensions.x() > cfg.car.max_length + 1.0f)
    return false;
  const TallPart tall = tallPart(cloud, cluster, b.box, cfg);
  if (tall.count < kMinTall || tall.hi_x - tall.lo_x > cfg.pole_split_max_width ||
      tall.hi_y - tall.lo_y > cfg.pole_split_max_width)
    return false;
  std::vector<int> rest;
  pole.clear();
  for (int k : cluster)
  {
    const auto& p = cloud.points[static_cast<std::size_t>(k)];
    const float u = tall.ax.x() * p.x + tall.ax.y() * p.y, v = tall.ay.x() * p.x + tall.ay.y() * p.y;
    const bool under = u >= tall.lo_x - kMargin && u <= tall.hi_x + kMargin && v >= tall.lo_y - kMargin &&
                       v <= tall.hi_y + kMargin;
    (under ? pole : rest).push_back(k);
  }
  if (rest.size() < kMinRest)
    return false;
  ClassifiedBox r = classifiedBox(fitBox(cloud, rest, angle_step_deg), cfg, ground);
  if (!(isVehicleClass(r.label) || endFaceToCar(r, cfg, cloud, rest) || grazingSideToCar(r, cfg)))
    return false;
  pole_box = classifiedBox(fitBox(cloud, pole, angle_step_deg), cfg, ground);
  cluster = std::move(rest);
  b = std::move(r);
  return true;
}
}  // namespace

void detectObjects(const Cloud& cloud, Clusters& clusters, const ClassifierConfig& cfg, float angle_step_deg,
                   float merge_gap, std::vector<ClassifiedBox>& out, float merge_gap_range_factor,
                   const GroundHeightGrid* ground)
{
  joinFragments(cloud, clusters, cfg, angle_step_deg, merge_gap, out, merge_gap_range_factor, ground);
  joinOccludedLines(cloud, clusters, cfg, angle_step_deg, out, ground);
  const std::size_t n = out.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    std::vector<int> pole;
    ClassifiedBox pole_box;
    if (endFaceToCar(out[i], cfg, cloud, clusters[i]) || grazingSideToCar(out[i], cfg) ||
        endFaceToTruck(out[i], cloud, clusters[i], cfg) ||
        steppedEndToCar(out[i], cfg, cloud, clusters[i], nullptr, nullptr))
      continue;
    if (splitOffPole(cloud, clusters[i], out[i], cfg, angle_step_deg, ground, pole, pole_box))
    {
      clusters.push_back(std::move(pole));
      out.push_back(std::move(pole_box));
    }
  }
  joinHiddenEnds(cloud, clusters, cfg, angle_step_deg, out, ground);
  absorbSlivers(clusters, cfg, out);
  classifyCutByTheView(cloud, clusters, cfg, out);
}

}  // namespace lidar_tracking
