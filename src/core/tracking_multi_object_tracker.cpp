/**
 * @file tracking_multi_object_tracker.cpp
 * @brief Sweep loop of the multi-object tracker (see multi_object_tracker.h).
 */
#include "lidar_tracking/tracking/multi_object_tracker.h"

#include <Eigen/LU>

#include <algorithm>

namespace lidar_tracking
{
namespace
{
/// Stand-in for a forbidden pair; anything at or above it is never assigned.
constexpr double kForbidden = 1e9;
}  // namespace

MultiObjectTracker::MultiObjectTracker(const TrackerConfig& cfg) : cfg_(cfg) {}

void MultiObjectTracker::setConfig(const TrackerConfig& cfg) { cfg_ = cfg; }

void MultiObjectTracker::reset()
{
  tracks_.clear();
  has_stamp_ = false;
  last_assignment_ = Assignment{};
}

std::vector<TrackOutput> MultiObjectTracker::update(double stamp,
                                                    const std::vector<Detection>& detections)
{
  return step(stamp, detections, nullptr);
}

std::vector<TrackOutput> MultiObjectTracker::update(double stamp,
                                                    const std::vector<Detection>& detections,
                                                    const Eigen::Vector3d& sensor_position)
{
  return step(stamp, detections, &sensor_position);
}

void MultiObjectTracker::buildCostMatrix(const std::vector<Detection>& detections,
                                         const Eigen::Vector3d* sensor)
{
  const int nt = static_cast<int>(tracks_.size()), nd = static_cast<int>(detections.size());
  cost_.setConstant(nt, nd, kForbidden);
  const double max_d2 = cfg_.max_gate_distance * cfg_.max_gate_distance;
  for (int i = 0; i < nt; ++i)
  {
    const Track& t = tracks_[i];
    const Eigen::Vector2d p = t.filter().position();
    const uint8_t label = t.label();
    for (int j = 0; j < nd; ++j)
    {
      // Cheap tests first: most pairs of a busy scene fail the distance gate.
      const Eigen::Vector2d d = detections[j].center.head<2>() - p;
      const bool untracked = detections[j].label == kClassUnknown && !cfg_.track_unknown;
      if (d.squaredNorm() > max_d2 ||
          !((!untracked && labelsCompatible(label, detections[j].label)) || t.takesPartialView(detections[j], cfg_)))
        continue;
      const double m2 = t.gateDistance(detections[j], sensor, cfg_);
      if (m2 <= cfg_.gate_chi2)
        cost_(i, j) = m2 + t.yawCost(detections[j], cfg_);
    }
  }
}

std::vector<TrackOutput> MultiObjectTracker::step(double stamp,
                                                  const std::vector<Detection>& all_detections,
                                                  const Eigen::Vector3d* sensor)
{
  // Unknown-class detections (walls, poles, fragments) are left out unless configured in.
  // With vehicle_unknown_views they stay in, as partial views of vehicle tracks only.
  const std::vector<Detection>* input = &all_detections;
  const bool unknown_views = !cfg_.track_unknown && cfg_.vehicle_partial_views && cfg_.vehicle_unknown_views;
  if (!cfg_.track_unknown && !unknown_views)
  {
    known_.clear();
    for (const auto& d : all_detections)
      if (d.label != kClassUnknown)
        known_.push_back(d);
    input = &known_;
  }
  const std::vector<Detection>& detections = *input;
  last_reason_ = ResetReason::None;
  double dt = 0;
  if (has_stamp_)
  {
    dt = stamp - last_stamp_;
    if (dt < 0)
    {
      reset();
      last_reason_ = ResetReason::StampBackwards;
      dt = 0;
    }
    else if (dt > cfg_.max_dt)
    {
      tracks_.clear();
      last_reason_ = ResetReason::TimeGap;
      dt = 0;
    }
  }
  has_stamp_ = true;
  last_stamp_ = stamp;

  for (Track& t : tracks_)
    t.predict(dt, cfg_);

  buildCostMatrix(detections, sensor);
  last_assignment_ = solveAssignment(cost_, kForbidden);

  for (const auto& m : last_assignment_.matches)
    tracks_[m.first].update(detections[m.second], sensor, cfg_);
  for (int i : last_assignment_.unmatched_rows)
    tracks_[i].markMissed();

  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [this](const Track& t) { return t.expired(cfg_); }),
                tracks_.end());
  for (int j : last_assignment_.unmatched_cols)
    if (detections[j].label != kClassUnknown || cfg_.track_unknown)
      tracks_.emplace_back(next_id_++, stamp, detections[j], cfg_);

  std::vector<TrackOutput> out;
  out.reserve(tracks_.size());
  for (const Track& t : tracks_)
    if (t.state() != kTrackTentative || cfg_.publish_tentative)
      out.push_back(t.output(stamp));
  // Tracks are created with increasing ids and erased in place, so out is sorted by id.
  return out;
}

}  // namespace lidar_tracking
