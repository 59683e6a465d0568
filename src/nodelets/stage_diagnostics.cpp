#include "lidar_tracking/nodelets/stage_diagnostics.h"

namespace lidar_tracking
{
StageDiagnostics::StageDiagnostics(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name)
  : updater_(nh, pnh)
{
  updater_.setHardwareID(name);
  frequency_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
      diagnostic_updater::FrequencyStatusParam(&min_freq_, &max_freq_, 0.1, 10));
  updater_.add(*frequency_);
  updater_.add(name + " processing", this, &StageDiagnostics::produce);
  // Diagnostics run on wall time so that they keep updating when a bag is paused.
  timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_.update(); });
}

void StageDiagnostics::tick()
{
  frequency_->tick();
  std::lock_guard<std::mutex> lock(mutex_);
  ++received_;
}

void StageDiagnostics::processed(double ms)
{
  std::lock_guard<std::mutex> lock(mutex_);
  ++processed_;
  last_ms_ = ms;
  sum_ms_ += ms;
  max_ms_ = std::max(max_ms_, ms);
}

void StageDiagnostics::dropped(const std::string& reason)
{
  std::lock_guard<std::mutex> lock(mutex_);
  ++dropped_;
  last_drop_reason_ = reason;
}

void StageDiagnostics::count(const std::string& key)
{
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_[key];
}

void StageDiagnostics::produce(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (dropped_ > 0)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%lu of %lu messages dropped (last: %s)",
                  static_cast<unsigned long>(dropped_), static_cast<unsigned long>(received_), last_drop_reason_.c_str());
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  stat.add("received", received_);
  stat.add("processed", processed_);
  stat.add("dropped", dropped_);
  stat.add("last processing time (ms)", last_ms_);
  stat.add("mean processing time (ms)", processed_ ? sum_ms_ / static_cast<double>(processed_) : 0.0);
  stat.add("max processing time (ms)", max_ms_);
  for (const auto& kv : counts_)
    stat.add(kv.first, kv.second);
}
}  // namespace lidar_tracking
