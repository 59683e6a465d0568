/**
 * @file stage_diagnostics.h
 * @brief The diagnostics every pipeline stage publishes: input rate, processing time per
 * sweep and the number of dropped messages.
 */
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <ros/ros.h>

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace lidar_tracking
{
class StageDiagnostics
{
public:
  /// @param name the stage's name, shown as the diagnostic's hardware id and task name.
  StageDiagnostics(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name);

  /// Call once per received message, before processing it.
  void tick();
  /// Records the processing time of one message, in milliseconds.
  void processed(double ms);
  /// Counts a message that was rejected or could not be processed, with the reason.
  void dropped(const std::string& reason);
  /// Counts an event of the stage's own (shown as the key with its count), e.g. a sweep
  /// processed without some optional input.
  void count(const std::string& key);

private:
  void produce(diagnostic_updater::DiagnosticStatusWrapper& stat);

  diagnostic_updater::Updater updater_;
  double min_freq_ = 0.0;
  double max_freq_ = 1000.0;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> frequency_;
  ros::Timer timer_;
  std::mutex mutex_;
  uint64_t received_ = 0, processed_ = 0, dropped_ = 0;
  double last_ms_ = 0.0, max_ms_ = 0.0, sum_ms_ = 0.0;
  std::string last_drop_reason_;
  std::map<std::string, uint64_t> counts_;
};

/// Wall-clock stopwatch in milliseconds.
class Stopwatch
{
public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double ms() const
  {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }

private:
  std::chrono::steady_clock::time_point start_;
};
}  // namespace lidar_tracking
