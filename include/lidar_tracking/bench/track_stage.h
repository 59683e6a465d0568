/**
 * @file track_stage.h
 * @brief The tracking stage as `make bench` times it (boxes in, MultiObjectTracker::update),
 *        and a synthetic tracker micro-benchmark.
 */
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace lidar_tracking
{
namespace bench
{
/// One classified box, as the clustering stage hands it to the tracker.
struct BoxForTracking
{
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  Eigen::Vector3f dimensions = Eigen::Vector3f::Zero();  ///< length, width, height
  float yaw = 0.0f;
  uint8_t label = 0;
  float confidence = 0.0f;
  uint32_t num_points = 0;
};

/// A MultiObjectTracker with its default configuration, fed one sweep's boxes at a time.
class TrackStage
{
public:
  TrackStage();
  ~TrackStage();
  TrackStage(const TrackStage&) = delete;
  TrackStage& operator=(const TrackStage&) = delete;

  /// Converts the boxes to detections and runs MultiObjectTracker::update; returns the number
  /// of tracks reported.
  std::size_t update(double stamp_sec, const std::vector<BoxForTracking>& boxes);
  /// All tracks held (tentative included).
  std::size_t numTracks() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Result of trackerMicroBenchmark().
struct TrackerMicroResult
{
  std::vector<double> update_ms;  ///< one per timed sweep, the fastest of the runs
  double mean_tracks = 0;         ///< tracks held on average over the timed sweeps
  double mean_reported = 0;       ///< tracks reported (confirmed + coasting) on average
};

/**
 * @brief update() with @p objects synthetic cars per sweep at 10 Hz: constant-velocity objects
 * on a grid with centre noise, every one detected every sweep. The first @p warmup sweeps (track
 * birth and confirmation) are run but not timed; then @p sweeps updates are timed. The whole
 * sequence is replayed @p runs times (identical work each time) and each sweep keeps its fastest.
 */
TrackerMicroResult trackerMicroBenchmark(int objects, int warmup, int sweeps, uint32_t seed, int runs = 3);
}  // namespace bench
}  // namespace lidar_tracking
