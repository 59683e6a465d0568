// The tracking stage and the tracker micro-benchmark of `make bench`.
#include "lidar_tracking/bench/track_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "lidar_tracking/tracking/multi_object_tracker.h"

namespace lidar_tracking
{
namespace bench
{
struct TrackStage::Impl
{
  MultiObjectTracker tracker{ TrackerConfig{} };
  std::vector<Detection> detections;
};

TrackStage::TrackStage() : impl_(new Impl) {}
TrackStage::~TrackStage() = default;

std::size_t TrackStage::update(double stamp_sec, const std::vector<BoxForTracking>& boxes)
{
  auto& dets = impl_->detections;
  dets.clear();
  dets.reserve(boxes.size());
  for (const auto& b : boxes)
  {
    Detection d;
    d.center = b.center.cast<double>();
    d.dimensions = b.dimensions.cast<double>();
    d.yaw = b.yaw;
    d.label = b.label;
    d.confidence = b.confidence;
    d.num_points = b.num_points;
    dets.push_back(d);
  }
  return impl_->tracker.update(stamp_sec, dets).size();
}

std::size_t TrackStage::numTracks() const { return impl_->tracker.numTracks(); }

TrackerMicroResult trackerMicroBenchmark(int objects, int warmup, int sweeps, uint32_t seed, int runs)
{
  TrackerMicroResult result;
  result.update_ms.assign(static_cast<std::size_t>(sweeps), std::numeric_limits<double>::infinity());
  // Every run replays the same seeded sequence, so sweep k is the same work in each run and the
  // fastest of the runs per sweep filters out other processes' interference.
  for (int run = 0; run < runs; ++run)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> speed(-12.0, 12.0);
    std::normal_distribution<double> noise(0.0, 0.1);
    struct Truth
    {
      Eigen::Vector2d p, v;
    };
    // A square grid 10 m apart: objects close enough to share gates now and then, far enough
    // that association stays meaningful. Speeds mostly along x, like traffic on parallel lanes.
    const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(objects))));
    std::vector<Truth> truth(objects);
    for (int i = 0; i < objects; ++i)
    {
      truth[i].p = Eigen::Vector2d(10.0 * (i % side), 10.0 * (i / side));
      truth[i].v = Eigen::Vector2d(speed(rng), 0.1 * speed(rng));
    }
    MultiObjectTracker tracker{ TrackerConfig{} };
    std::vector<Detection> dets(objects);
    const double dt = 0.1;
    double tracks = 0, reported_sum = 0;
    for (int k = 0; k < warmup + sweeps; ++k)
    {
      for (int i = 0; i < objects; ++i)
      {
        truth[i].p += truth[i].v * dt;
        Detection& d = dets[i];
        d.center = Eigen::Vector3d(truth[i].p.x() + noise(rng), truth[i].p.y() + noise(rng), -0.9);
        d.dimensions = Eigen::Vector3d(4.5, 1.8, 1.6);
        d.yaw = std::atan2(truth[i].v.y(), truth[i].v.x()) + 0.5 * noise(rng);
        d.label = kClassCar;
        d.confidence = 0.9f;
        d.num_points = 200;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const std::size_t reported = tracker.update(k * dt, dets).size();
      const auto t1 = std::chrono::steady_clock::now();
      if (k < warmup)
        continue;
      double& best = result.update_ms[static_cast<std::size_t>(k - warmup)];
      best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
      tracks += static_cast<double>(tracker.numTracks()) / sweeps;
      reported_sum += static_cast<double>(reported) / sweeps;
    }
    result.mean_tracks = tracks;
    result.mean_reported = reported_sum;
  }
  return result;
}
}  // namespace bench
}  // namespace lidar_tracking
