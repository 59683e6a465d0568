/**
 * @file test_tracking_benchmark.cpp
 * @brief Time per MultiObjectTracker::update() with 100 objects (printed, never asserted), and
 *        a sanity check that all 100 are tracked with stable ids.
 */
#include "lidar_tracking/tracking/multi_object_tracker.h"

#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

using namespace lidar_tracking;

namespace
{
/// CPU time of this thread (ms): less disturbed than wall time on a shared machine.
double threadCpuMs()
{
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Object
{
  Eigen::Vector2d p, v;
  uint8_t label;
};

/// 100 objects in a 100 x 100 m area (spacing ~10 m, some close pairs), 10 Hz, 0.15 m noise.
double runBenchmark(MotionModel model, std::size_t* tracked, std::size_t* ids, double* cpu_ms)
{
  TrackerConfig cfg;
  cfg.model = model;
  MultiObjectTracker trk(cfg);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 0.15);
  std::vector<Object> objs;
  for (int i = 0; i < 100; ++i)
  {
    const double speed = (i % 4 == 0) ? 0.0 : 3.0 + 10.0 * std::abs(u(rng));
    const double heading = M_PI * u(rng);
    objs.push_back({Eigen::Vector2d(10.0 * (i % 10) - 45 + u(rng), 10.0 * (i / 10) - 45 + u(rng)),
                    speed * Eigen::Vector2d(std::cos(heading), std::sin(heading)),
                    static_cast<uint8_t>(i % 7 == 0 ? kClassPedestrian : kClassCar)});
  }
  double total = 0, cpu = 0;
  int timed = 0;
  std::set<uint32_t> seen;
  std::vector<TrackOutput> out;
  for (int k = 0; k < 200; ++k)
  {
    std::vector<Detection> dets;
    for (Object& o : objs)
    {
      o.p += 0.1 * o.v;
      Detection d;
      d.center = Eigen::Vector3d(o.p.x() + n(rng), o.p.y() + n(rng), 0.8);
      const bool ped = o.label == kClassPedestrian;
      d.dimensions = ped ? Eigen::Vector3d(0.6, 0.6, 1.7) : Eigen::Vector3d(4.5, 1.8, 1.5);
      d.yaw = std::atan2(o.v.y(), o.v.x());
      d.label = o.label;
      d.confidence = 0.8f;
      dets.push_back(d);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuMs();
    out = trk.update(k * 0.1, dets, Eigen::Vector3d::Zero());
    const double c1 = threadCpuMs();
    const auto t1 = std::chrono::steady_clock::now();
    if (k >= 20)
    {
      total += std::chrono::duration<double, std::milli>(t1 - t0).count();
      cpu += c1 - c0;
      ++timed;
      for (const auto& o : out)
        seen.insert(o.id);
    }
  }
  *tracked = out.size();
  *ids = seen.size();
  *cpu_ms = cpu / timed;
  return total / timed;
}
}  // namespace

TEST(TrackerBenchmark, HundredObjectsTimePerUpdate)
{
  for (MotionModel m : {MotionModel::IMM, MotionModel::CTRV, MotionModel::ConstantVelocity})
  {
    std::size_t tracked = 0, ids = 0;
    double cpu_ms = 0;
    const double ms = runBenchmark(m, &tracked, &ids, &cpu_ms);
    std::printf("model %d: %.3f ms wall, %.3f ms cpu per update with 100 objects, %zu tracks "
                "out, %zu ids seen\n",
                static_cast<int>(m), ms, cpu_ms, tracked, ids);
    EXPECT_EQ(tracked, 100u);
    EXPECT_LE(ids, 102u);  // a couple of id changes tolerated in the dense random scene
  }
}
