// Only the tracker's headers here: see track_stage.h for why this is its own translation unit.
#include "lidar_tracking/bench/track_stage.h"

#include <chrono>
#include <cmath>
#include <random>

#if __has_include("lidar_tracking/tracking/multi_object_tracker.h")
#include "lidar_tracking/tracking/multi_object_tracker.h"
#define LT_BENCH_HAVE_TRACKER 1
#endif

namespace lidar_tracking
{
namespace bench
{
#ifdef LT_BENCH_HAVE_TRACKER
bool trackerAvailable() { return true; }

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

TrackerMicroResult trackerMicroBenchmark(int objects, int warmup, int sweeps, uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> speed(-12.0, 12.0);
  std::normal_distribution<double> noise(0.0, 0.1);
  struct Truth
  {
    Eigen::Vector2d p, v;
  };
  // A square grid 10 m apart: objects close enough to share gates now and then, far enough that
  // association stays meaningful. Speeds mostly along x, like traffic on parallel lanes.
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(objects))));
  std::vector<Truth> truth(objects);
  for (int i = 0; i < objects; ++i)
  {
    truth[i].p = Eigen::Vector2d(10.0 * (i % side), 10.0 * (i / side));
    truth[i].v = Eigen::Vector2d(speed(rng), 0.1 * speed(rng));
  }
  MultiObjectTracker tracker{ TrackerConfig{} };
  std::vector<Detection> dets(objects);
  TrackerMicroResult result;
  const double dt = 0.1;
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
    if (k >= warmup)
    {
      result.update_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      result.mean_tracks += static_cast<double>(tracker.numTracks()) / sweeps;
      result.mean_reported += static_cast<double>(reported) / sweeps;
    }
  }
  return result;
}
#else
// Until the tracker core is merged: the stage reports nothing and the bench prints null.
bool trackerAvailable() { return false; }
struct TrackStage::Impl
{
};
TrackStage::TrackStage() : impl_(new Impl) {}
TrackStage::~TrackStage() = default;
std::size_t TrackStage::update(double, const std::vector<BoxForTracking>&) { return 0; }
std::size_t TrackStage::numTracks() const { return 0; }
TrackerMicroResult trackerMicroBenchmark(int, int, int, uint32_t) { return {}; }
#endif
}  // namespace bench
}  // namespace lidar_tracking
