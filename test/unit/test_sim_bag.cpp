// Generated bags: determinism, labelled points inside their ground-truth boxes, ground-truth
// velocities against finite differences across sweeps, and occlusion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include "lidar_tracking/TrackedObjectArray.h"
#include "lidar_tracking/ros/scenario_bag_writer.h"
#include "lidar_tracking/sim/actors.h"
#include "lidar_tracking/sim/lidar.h"
#include "lidar_tracking/sim/scenery.h"

using namespace lidar_tracking;

namespace
{
std::string slurp(const std::string& path)
{
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::string tmpPath(const std::string& name)
{
  std::ostringstream s;
  s << "/tmp/lidar_tracking_test_sim_" << ::getpid() << "_" << name << ".bag";
  return s.str();
}

struct Sweep
{
  std::vector<sim::LidarPoint> points;
  TrackedObjectArray truth;
  double ex = 0, ey = 0, ez = 0, eyaw = 0;  // odom -> base_link at the stamp
  bool have_pose = false;
};

/// Read points (x y z label), ground truth and the ego pose of every sweep in the bag.
std::vector<Sweep> readBag(const std::string& path, double* lidar_z)
{
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::map<uint64_t, Sweep> by_stamp;
  for (const rosbag::MessageInstance& m : rosbag::View(bag))
  {
    if (auto pc = m.instantiate<sensor_msgs::PointCloud2>())
    {
      Sweep& s = by_stamp[pc->header.stamp.toNSec()];
      s.points.resize(pc->width);
      for (size_t i = 0; i < pc->width; ++i)
      {
        const uint8_t* d = &pc->data[i * pc->point_step];
        std::memcpy(&s.points[i].x, d, 4);
        std::memcpy(&s.points[i].y, d + 4, 4);
        std::memcpy(&s.points[i].z, d + 8, 4);
        std::memcpy(&s.points[i].label, d + 20, 4);
      }
    }
    else if (auto gt = m.instantiate<TrackedObjectArray>())
      by_stamp[gt->header.stamp.toNSec()].truth = *gt;
    else if (auto tf = m.instantiate<tf2_msgs::TFMessage>())
      for (const auto& t : tf->transforms)
      {
        if (t.child_frame_id == "lidar")
          *lidar_z = t.transform.translation.z;
        if (t.child_frame_id == "base_link")
        {
          Sweep& s = by_stamp[t.header.stamp.toNSec()];
          s.ex = t.transform.translation.x;
          s.ey = t.transform.translation.y;
          s.ez = t.transform.translation.z;
          s.eyaw = 2 * std::atan2(t.transform.rotation.z, t.transform.rotation.w);
          s.have_pose = true;
        }
      }
  }
  std::vector<Sweep> out;
  for (auto& kv : by_stamp)
    if (!kv.second.points.empty())
      out.push_back(kv.second);
  return out;
}
}  // namespace

TEST(SimBag, SameSeedSameBytesOtherSeedDiffers)
{
  ScenarioConfig cfg;
  cfg.duration = 0.3;
  const std::string a = tmpPath("a"), b = tmpPath("b"), c = tmpPath("c");
  writeScenarioBag(cfg, a);
  writeScenarioBag(cfg, b);
  cfg.seed = 1;
  writeScenarioBag(cfg, c);
  const std::string ba = slurp(a), bb = slurp(b), bc = slurp(c);
  EXPECT_GT(ba.size(), 1000000u);
  EXPECT_TRUE(ba == bb) << "same preset and seed must give byte-identical bags";
  EXPECT_FALSE(ba == bc) << "another seed must give another bag";
  std::remove(a.c_str());
  std::remove(b.c_str());
  std::remove(c.c_str());
}

TEST(SimBag, ObjectPointsLieInTheirBoxesAndVelocitiesMatch)
{
  for (const std::string preset : { "urban_intersection", "crowded_pedestrian" })
  {
    ScenarioConfig cfg;
    cfg.preset = preset;
    cfg.duration = 1.0;
    cfg.camera = false;
    const std::string path = tmpPath("boxes");
    writeScenarioBag(cfg, path);
    double lidar_z = 0;
    const std::vector<Sweep> sweeps = readBag(path, &lidar_z);
    std::remove(path.c_str());
    ASSERT_EQ(sweeps.size(), 10u);
    size_t inside = 0, labelled = 0;
    for (const Sweep& s : sweeps)
    {
      ASSERT_TRUE(s.have_pose);
      EXPECT_GT(s.points.size(), 90000u);
      std::map<uint32_t, const TrackedObject*> by_id;
      for (const TrackedObject& o : s.truth.objects)
        by_id[o.id] = &o;
      const double c = std::cos(s.eyaw), sn = std::sin(s.eyaw);
      for (const sim::LidarPoint& p : s.points)
      {
        if (p.label < 1000)
          continue;
        ++labelled;
        auto it = by_id.find(p.label - 1000);
        ASSERT_NE(it, by_id.end()) << "label " << p.label << " without ground truth";
        const TrackedObject& o = *it->second;
        // lidar -> odom (lidar frame is base_link raised by lidar_z), then into the box frame.
        const double wx = s.ex + c * p.x - sn * p.y, wy = s.ey + sn * p.x + c * p.y, wz = s.ez + lidar_z + p.z;
        const double dx = wx - o.pose.position.x, dy = wy - o.pose.position.y;
        const double lx = std::cos(o.yaw) * dx + std::sin(o.yaw) * dy, ly = -std::sin(o.yaw) * dx + std::cos(o.yaw) * dy;
        const double tol = 0.1;  // range noise (sigma 2 cm) and float rounding
        if (std::abs(lx) <= 0.5 * o.dimensions.x + tol && std::abs(ly) <= 0.5 * o.dimensions.y + tol &&
            std::abs(wz - o.pose.position.z) <= 0.5 * o.dimensions.z + tol)
          ++inside;
      }
    }
    ASSERT_GT(labelled, 1000u) << preset;
    EXPECT_GE(static_cast<double>(inside) / labelled, 0.99) << preset << ": " << inside << " of " << labelled;

    // Central differences over two sweeps (0.2 s) against the velocity at the middle one.
    for (size_t k = 1; k + 1 < sweeps.size(); ++k)
      for (const TrackedObject& o : sweeps[k].truth.objects)
      {
        const TrackedObject *a = nullptr, *b = nullptr;
        for (const TrackedObject& x : sweeps[k - 1].truth.objects)
          if (x.id == o.id)
            a = &x;
        for (const TrackedObject& x : sweeps[k + 1].truth.objects)
          if (x.id == o.id)
            b = &x;
        if (!a || !b)
          continue;
        EXPECT_NEAR((b->pose.position.x - a->pose.position.x) / 0.2, o.velocity.x, 0.08) << preset << " id " << o.id;
        EXPECT_NEAR((b->pose.position.y - a->pose.position.y) / 0.2, o.velocity.y, 0.08) << preset << " id " << o.id;
        const double dyaw = std::atan2(std::sin(b->yaw - a->yaw), std::cos(b->yaw - a->yaw)) / 0.2;
        EXPECT_NEAR(dyaw, o.yaw_rate, 0.05 + 0.5 * std::abs(b->yaw_rate - a->yaw_rate)) << preset << " id " << o.id;
        EXPECT_TRUE(o.has_yaw_rate);
        EXPECT_EQ(o.state, TrackedObject::STATE_CONFIRMED);
      }
  }
}

namespace
{
/// Flat empty world with the sensor at the origin; noise-free lidar.
struct Bench
{
  sim::World world;
  sim::LidarParams lidar = sim::lidarPreset("hdl64");
  sim::Rng rng{ 1 };
  Bench()
  {
    lidar.range_noise = 0;
    lidar.dropout = 0;
    lidar.noise_fraction = 0;
  }
  std::map<uint32_t, int> sweep(std::vector<sim::LidarPoint>* pts)
  {
    std::vector<sim::Shape> shapes;
    world.shapesAt(0, &shapes);
    sim::simulateSweep(lidar, world, shapes, { 0, 0, lidar.mount_height, 0 }, rng, pts);
    std::map<uint32_t, int> n;
    for (const auto& p : *pts)
      ++n[p.label];
    return n;
  }
};
}  // namespace

TEST(SimOcclusion, CarBehindCarShowsOnlyVisibleParts)
{
  Bench b;
  sim::addParked(&b.world, b.rng, sim::ActorKind::Car, 1, 10, 0, 0);
  sim::addParked(&b.world, b.rng, sim::ActorKind::Car, 2, 18, 0.8, 0);  // mostly behind car 1
  std::vector<sim::LidarPoint> pts;
  auto n = b.sweep(&pts);
  std::vector<sim::Shape> shapes;
  b.world.shapesAt(0, &shapes);
  EXPECT_GT(n[1001], 500);
  EXPECT_GT(n[1002], 0);  // its roof and left side peek out
  // No point of car 2 may lie where the ray to it passes through car 1 first; and the near
  // car shows its near faces only (no point on its far side).
  for (const auto& p : pts)
  {
    const double r = std::hypot(p.x, p.y);
    const double dx = p.x / r, dy = p.y / r, s = (p.z) / r;
    if (p.label == 1002)
      for (const sim::Shape& sh : shapes)
        if (sh.surface < b.world.surfaces().size() && b.world.surfaces()[sh.surface].label == 1001)
        {
          const sim::RayHit h = sim::intersect(sh, 0, 0, b.lidar.mount_height, dx, dy, s);  // t horizontal
          EXPECT_FALSE(h.hit() && h.t < r - 1e-3) << "car 2 point seen through car 1";
        }
    // Car 1's far half shows only top faces (body top 1.0 m, cabin roof): its far side and
    // rear are hidden behind its near faces.
    if (p.label == 1001 && p.x > 10.1)
    {
      EXPECT_GT(p.z + b.lidar.mount_height, 0.99) << "far side of car 1 visible through car 1";
    }
  }
  // Sanity: alone, car 2 returns many more points.
  Bench alone;
  sim::addParked(&alone.world, alone.rng, sim::ActorKind::Car, 2, 18, 0.8, 0);
  std::vector<sim::LidarPoint> pts2;
  EXPECT_GT(alone.sweep(&pts2)[1002], 3 * n[1002]);
}

TEST(SimOcclusion, WallHidesPedestrianCompletely)
{
  Bench b;
  const uint32_t wall = b.world.addSurface({ 2, 0.3f, 150, 150, 150 });
  b.world.addStatic(sim::makeBox(8, 0, 0, 0.3, 12, -0.1, 4.0, wall));
  sim::addParked(&b.world, b.rng, sim::ActorKind::Pedestrian, 7, 12, 0.5, 0);
  std::vector<sim::LidarPoint> pts;
  auto n = b.sweep(&pts);
  EXPECT_GT(n[2], 1000);
  EXPECT_EQ(n[1007], 0);
  // And without the wall it is seen.
  Bench open;
  sim::addParked(&open.world, open.rng, sim::ActorKind::Pedestrian, 7, 12, 0.5, 0);
  EXPECT_GT(open.sweep(&pts)[1007], 50);
}

TEST(SimHedge, FoliageReturnsSpreadInDepthAndCarryTheHedgesLabel)
{
  Bench b;
  sim::addHedge(&b.world, b.rng, 8, -6, 8, 6, 0.8, 1.4);  // across the x axis, 7.6 to 8.4 m away
  const uint32_t wall = b.world.addSurface({ 2, 0.3f, 150, 150, 150 });
  b.world.addStatic(sim::makeBox(-8, 0, 0, 0.8, 12, -0.1, 1.4, wall));  // the same box, hard
  ASSERT_EQ(b.world.staticObjects().size(), 1u);
  const sim::StaticObject& gt = b.world.staticObjects()[0];
  EXPECT_EQ(gt.id, 0u);
  EXPECT_NEAR(gt.x, 8.0, 1e-9);
  EXPECT_NEAR(gt.length, 12.0, 1e-9);
  EXPECT_NEAR(gt.width, 0.8, 1e-9);
  std::vector<sim::LidarPoint> pts;
  auto n = b.sweep(&pts);
  EXPECT_GT(n[sim::kHedgeLabelBase], 1000);
  // Depth of the returns into each box's sensor-facing side (|x| from 7.6 m), below its top.
  double sum[2] = { 0, 0 }, sq[2] = { 0, 0 }, count[2] = { 0, 0 };
  for (const auto& p : pts)
  {
    if (p.label == sim::kHedgeLabelBase)
    {
      EXPECT_GT(p.z + b.lidar.mount_height, -1e-3) << "a foliage return below the ground";
    }
    const int k = p.label == sim::kHedgeLabelBase ? 0 : (p.label == 2 ? 1 : -1);
    if (k < 0 || p.z + b.lidar.mount_height > 1.2 || std::abs(p.y) > 5.5)
      continue;
    const double depth = std::abs(p.x) - 7.6;
    EXPECT_GT(depth, -1e-3);
    EXPECT_LT(depth, 0.8 + 1e-3) << "a return beyond the hedge";
    sum[k] += depth, sq[k] += depth * depth, ++count[k];
  }
  ASSERT_GT(count[0], 300);
  ASSERT_GT(count[1], 300);
  const double sd_hedge = std::sqrt(sq[0] / count[0] - std::pow(sum[0] / count[0], 2));
  const double sd_wall = std::sqrt(sq[1] / count[1] - std::pow(sum[1] / count[1], 2));
  EXPECT_GT(sd_hedge, 0.07);  // uniform over 0.35 m: 0.10
  EXPECT_LT(sd_wall, 0.01);
}

TEST(SimHedge, HillyStreetBagHasHedgeGroundTruthWithTheirPointCounts)
{
  ScenarioConfig cfg;
  cfg.preset = "hilly_street";
  cfg.duration = 0.3;
  cfg.camera = false;
  const std::string path = tmpPath("hedges");
  writeScenarioBag(cfg, path);
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::map<uint64_t, uint32_t> labelled, counted;
  size_t hedges = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag))
  {
    if (auto pc = m.instantiate<sensor_msgs::PointCloud2>())
    {
      uint32_t off = 0;
      for (const auto& f : pc->fields)
        if (f.name == "label")
          off = f.offset;
      ASSERT_GT(off, 0u);
      for (size_t i = 0; i < pc->width; ++i)
      {
        uint32_t label;
        std::memcpy(&label, &pc->data[i * pc->point_step + off], 4);
        labelled[pc->header.stamp.toNSec()] += label >= sim::kHedgeLabelBase && label < sim::kObjectLabelBase;
      }
    }
    if (m.getTopic() == "/ground_truth/static_objects")
    {
      auto arr = m.instantiate<TrackedObjectArray>();
      ASSERT_TRUE(arr);
      hedges = arr->objects.size();
      for (const TrackedObject& o : arr->objects)
      {
        EXPECT_EQ(o.label, TrackedObject::CLASS_UNKNOWN);
        EXPECT_GT(o.dimensions.x, 3.0);
        EXPECT_LT(o.dimensions.y, 1.01);
        counted[arr->header.stamp.toNSec()] += o.hits;
      }
    }
  }
  bag.close();
  std::remove(path.c_str());
  EXPECT_GT(hedges, 10u);
  ASSERT_EQ(labelled.size(), 3u);
  for (const auto& kv : labelled)
  {
    EXPECT_GT(kv.second, 100u);
    EXPECT_EQ(counted[kv.first], kv.second);
  }
}
