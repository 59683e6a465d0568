/**
 * @file tracking_multi_object_tracker.cpp
 * @brief Sweep loop of the multi-object tracker (see multi_object_tracker.h).
 */
#include "lidar_tracking/tracking/multi_object_tracker.h"

#include <Eigen/LU>

#include <algorithm>
#include <limits>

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
  lost_.clear();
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

int MultiObjectTracker::coveringTracks(const Detection& det, double max_d2, int stop_at) const
{
  int n = 0;
  for (const Track& t : tracks_)
    if (t.state() != kTrackTentative && (det.center.head<2>() - t.filter().position()).squaredNorm() <= max_d2 &&
        t.covers(det, cfg_.partial_view_margin) && ++n >= stop_at)
      break;
  return n;
}

void MultiObjectTracker::takeMergedViews(const std::vector<Detection>& detections, const Eigen::Vector3d* sensor)
{
  auto& rows = last_assignment_.unmatched_rows;
  auto& cols = last_assignment_.unmatched_cols;
  if (rows.empty() || cols.empty())
    return;
  // Whether the detection's box holds the track's centre.
  const auto holds = [&](const Detection& d, const Track& t) {
    return insideBox(t.filter().position(), d.center.head<2>(), d.yaw, d.dimensions.x(), d.dimensions.y());
  };
  // Whether it is larger than the track's box: longer or wider by more than the margin.
  const auto larger = [&](const Detection& d, const Track& t) {
    const double l = std::max(d.dimensions.x(), d.dimensions.y()), w = std::min(d.dimensions.x(), d.dimensions.y());
    return l > t.dimensions().x() + cfg_.partial_view_margin || w > t.dimensions().y() + cfg_.partial_view_margin;
  };
  std::vector<char> unmatched_row(tracks_.size(), 0), taken_row(tracks_.size(), 0);
  for (int i : rows)
    unmatched_row[static_cast<std::size_t>(i)] = 1;
  for (auto c = cols.begin(); c != cols.end();)
  {
    const Detection& d = detections[static_cast<std::size_t>(*c)];
    int owner = -1, holders = 0;
    if (isVehicleClass(d.label))
      for (std::size_t i = 0; i < tracks_.size() && holders < 2; ++i)
      {
        const Track& t = tracks_[i];
        if (t.state() == kTrackTentative || !holds(d, t))
          continue;
        ++holders;
        if (unmatched_row[i] && !taken_row[i] && isVehicleClass(t.label()) && t.isStill(cfg_) && larger(d, t))
          owner = static_cast<int>(i);
      }
    if (owner < 0 || holders != 1)
    {
      ++c;
      continue;
    }
    // A view of the still vehicle: a hit that leaves its state alone (see Track::update).
    Detection view = d;
    view.label = kClassUnknown;
    tracks_[static_cast<std::size_t>(owner)].update(view, sensor, cfg_);
    taken_row[static_cast<std::size_t>(owner)] = 1;
    c = cols.erase(c);
  }
  rows.erase(std::remove_if(rows.begin(), rows.end(), [&](int i) { return taken_row[static_cast<std::size_t>(i)] != 0; }),
             rows.end());
}

void MultiObjectTracker::dropStillDuplicates(std::vector<char>& dropped) const
{
  const auto candidate = [&](std::size_t i) {
    const Track& t = tracks_[i];
    return !dropped[i] && t.state() != kTrackTentative && isVehicleClass(t.label()) && t.isStill(cfg_);
  };
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    for (std::size_t j = i + 1; j < tracks_.size() && candidate(i); ++j)
    {
      if (!candidate(j) || !tracks_[i].boxHolds(tracks_[j].filter().position()) ||
          !tracks_[j].boxHolds(tracks_[i].filter().position()))
        continue;
      // The one seen less often goes (the younger one when even: tracks_ is sorted by id).
      dropped[tracks_[j].hits() > tracks_[i].hits() ? i : j] = 1;
    }
}

bool MultiObjectTracker::keptOnlyAsMapTentative(const Track& t) const
{
  return t.state() == kTrackTentative && (cfg_.map_tentative_max_misses > 0 || cfg_.map_moving_tentative_max_misses > 0) &&
         static_cast<int>(t.misses()) >= std::max(cfg_.tentative_max_misses, 1);
}

bool MultiObjectTracker::nearConfirmedTrack(const Track& t) const
{
  const double m = cfg_.partial_view_margin;
  return std::any_of(tracks_.begin(), tracks_.end(), [&](const Track& o) {
    return &o != &t && o.state() != kTrackTentative &&
           (o.boxHolds(t.filter().position(), m) || t.boxHolds(o.filter().position(), m));
  });
}

bool MultiObjectTracker::overlapsConfirmedVehicle(const Detection& d, std::size_t n) const
{
  const double depth = cfg_.map_birth_overlap_depth;
  return std::any_of(tracks_.begin(), tracks_.begin() + static_cast<std::ptrdiff_t>(n), [&](const Track& t) {
    return t.state() != kTrackTentative && isVehicleClass(t.label()) &&
           boxesOverlap(t.filter().position(), t.filter().yaw(), t.dimensions().x(), t.dimensions().y(),
                        d.center.head<2>(), d.yaw, d.dimensions.x(), d.dimensions.y(), depth);
  });
}

void MultiObjectTracker::confirmAloneMapCars()
{
  if (cfg_.map_alone_hits <= 0 || cfg_.map_confirm_hits <= 0)
    return;
  const auto reach = [](const Track& t) { return 0.5 * t.dimensions().head<2>().norm(); };  // half its diagonal
  const auto near = [&](const Track& a, const Track& b) {
    const double d = reach(a) + reach(b) + cfg_.map_alone_margin;
    return (a.filter().position() - b.filter().position()).squaredNorm() <= d * d;
  };
  const uint32_t needed = static_cast<uint32_t>(std::min({ cfg_.map_alone_hits, cfg_.map_confirm_hits, cfg_.confirm_hits }));
  for (Track& t : tracks_)
  {
    if (t.state() != kTrackTentative || !t.onMapCar() || t.hits() < needed ||
        t.fewestPoints() < static_cast<uint32_t>(std::max(0, cfg_.map_alone_min_points)) ||
        (cfg_.map_alone_max_speed > 0 && t.filter().velocity().norm() >= cfg_.map_alone_max_speed))
      continue;
    const bool alone =
        std::none_of(tracks_.begin(), tracks_.end(), [&](const Track& o) { return &o != &t && near(t, o); }) &&
        std::none_of(lost_.begin(), lost_.end(), [&](const LostTrack& l) { return near(t, l.track); });
    if (alone)
      t.confirm();
  }
}

void MultiObjectTracker::buildCostMatrix(const std::vector<Detection>& detections,
                                         const Eigen::Vector3d* sensor)
{
  const int nt = static_cast<int>(tracks_.size()), nd = static_cast<int>(detections.size());
  cost_.setConstant(nt, nd, kForbidden);
  const double max_d2 = cfg_.max_gate_distance * cfg_.max_gate_distance;
  const double min_d2 = cfg_.min_gate_distance * cfg_.min_gate_distance;
  // How many confirmed tracks cover each detection (one, or more): a view inside two boxes is
  // ambiguous.
  covering_.assign(nd, 0);
  if (cfg_.moving_views_ungated || cfg_.moving_boxes_ungated)
    for (int j = 0; j < nd; ++j)
      covering_[j] = coveringTracks(detections[j], max_d2, 2);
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
      const bool compatible = !untracked && labelsCompatible(label, detections[j].label);
      const bool view = !compatible && t.takesPartialView(detections[j], cfg_);
      if (d.squaredNorm() > max_d2 || !(compatible || view))
        continue;
      const double m2 = t.gateDistance(detections[j], sensor, cfg_);
      const bool moving = !t.isStill(cfg_);
      // A moving vehicle's partial view lies inside its box, so its centre may be half a box
      // from the track's: it passes at the gate's cost when no other track's box covers it
      // too (a coasting truck's track drifting over a parked car took the car's end face).
      const bool own_view = view && moving && cfg_.moving_views_ungated && covering_[j] == 1;
      // The same for a whole box of the track's class centred inside its box (a car coming into
      // full view, its centre half the hidden length away).
      const bool own_box = compatible && moving && cfg_.moving_boxes_ungated && covering_[j] == 1 &&
                           isVehicleClass(label) && t.state() != kTrackTentative &&
                           t.covers(detections[j], cfg_.partial_view_margin);
      if (m2 <= cfg_.gate_chi2 || (d.squaredNorm() <= min_d2 && moving) || own_view || own_box)
        cost_(i, j) = std::min(m2, cfg_.gate_chi2) + t.yawCost(detections[j], cfg_);
    }
  }
}

std::vector<TrackOutput> MultiObjectTracker::step(double stamp,
                                                  const std::vector<Detection>& all_detections,
                                                  const Eigen::Vector3d* sensor)
{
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
      lost_.clear();
      last_reason_ = ResetReason::TimeGap;
      dt = 0;
    }
  }
  has_stamp_ = true;
  last_stamp_ = stamp;

  for (Track& t : tracks_)
    t.predict(dt, cfg_);
  for (LostTrack& l : lost_)
    if (l.moving)
      l.track.predict(dt, cfg_);

  // A road box (Detection::road_box) no live track's box holds is a car: the corner of a parked
  // car seen past the cars in front of it, a van too tall for a car and too narrow for a truck.
  // One inside a track's box stays unknown, a view of that track, not a second car beside it.
  // It is not marked on the drivable area, so its track waits for confirm_hits
  // (map_confirm_hits made a group of people waiting at a crosswalk 45 m out a car).
  const std::vector<Detection>* input = &all_detections;
  if (cfg_.road_boxes_as_cars &&
      std::any_of(all_detections.begin(), all_detections.end(), [](const Detection& d) { return d.road_box; }))
  {
    road_boxes_ = all_detections;
    const double max_d2 = cfg_.max_gate_distance * cfg_.max_gate_distance;
    for (Detection& d : road_boxes_)
      if (d.road_box && d.label == kClassUnknown && coveringTracks(d, max_d2, 1) == 0)
      {
        d.label = kClassCar;
        d.confidence = 0.2f;
      }
    input = &road_boxes_;
  }
  // Unknown-class detections (walls, poles, fragments) are left out unless configured in.
  // With vehicle_unknown_views they stay in, as partial views of vehicle tracks only.
  const bool unknown_views = !cfg_.track_unknown && cfg_.vehicle_partial_views && cfg_.vehicle_unknown_views;
  if (!cfg_.track_unknown && !unknown_views)
  {
    known_.clear();
    for (const auto& d : *input)
      if (d.label != kClassUnknown)
        known_.push_back(d);
    input = &known_;
  }
  const std::vector<Detection>& detections = *input;

  buildCostMatrix(detections, sensor);
  last_assignment_ = solveAssignment(cost_, kForbidden);

  for (const auto& m : last_assignment_.matches)
    tracks_[m.first].update(detections[m.second], sensor, cfg_);
  if (cfg_.still_merged_views && !cfg_.track_unknown)
    takeMergedViews(detections, sensor);
  for (int i : last_assignment_.unmatched_rows)
    tracks_[i].markMissed();
  std::vector<char> dropped(tracks_.size(), 0);
  if (cfg_.drop_people_in_vehicles)
    for (int i : last_assignment_.unmatched_rows)
    {
      const Track& t = tracks_[static_cast<std::size_t>(i)];
      if (!isPersonClass(t.label()) || !t.isStill(cfg_))
        continue;
      const Eigen::Vector2d p = t.filter().position();
      dropped[static_cast<std::size_t>(i)] = std::any_of(detections.begin(), detections.end(), [&](const Detection& d) {
        return isVehicleClass(d.label) && insideBox(p, d.center.head<2>(), d.yaw, d.dimensions.x(), d.dimensions.y());
      });
    }

  if (cfg_.merge_still_duplicates)
    dropStillDuplicates(dropped);

  // Expired tracks go, except confirmed vehicle ones, which are kept as lost for a while.
  std::vector<Track> live;
  live.reserve(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i)
  {
    Track& t = tracks_[i];
    if (dropped[i])
      continue;
    if (!t.expired(cfg_))
    {
      if (!keptOnlyAsMapTentative(t) || !nearConfirmedTrack(t))
        live.push_back(std::move(t));
      continue;
    }
    if (t.state() == kTrackTentative || !isVehicleClass(t.label()))
      continue;
    const bool still = t.isStill(cfg_) || t.maxTravel() < cfg_.lost_max_travel;
    if (still && cfg_.lost_max_age > 0)
      lost_.push_back({ std::move(t), stamp, false });
    else if (!still && cfg_.lost_moving_max_age > 0 &&
             t.hits() >= 2 * static_cast<uint32_t>(std::max(cfg_.confirm_hits, 1)))
      lost_.push_back({ std::move(t), stamp, true });
  }
  tracks_ = std::move(live);
  lost_.erase(std::remove_if(lost_.begin(), lost_.end(),
                             [&](const LostTrack& l) {
                               return stamp - l.since > (l.moving ? cfg_.lost_moving_max_age : cfg_.lost_max_age);
                             }),
              lost_.end());
  confirmAloneMapCars();
  std::vector<int> unmatched = last_assignment_.unmatched_cols;
  reviveLost(detections, unmatched, sensor);
  const std::size_t live_tracks = tracks_.size();
  for (int j : unmatched)
    if (detections[j].label != kClassUnknown || cfg_.track_unknown)
    {
      tracks_.emplace_back(next_id_++, stamp, detections[j], cfg_, sensor);
      if (cfg_.map_birth_overlap_depth >= 0 && overlapsConfirmedVehicle(detections[j], live_tracks))
        tracks_.back().leaveMap();
    }
  std::sort(tracks_.begin(), tracks_.end(), [](const Track& a, const Track& b) { return a.id() < b.id(); });

  std::vector<TrackOutput> out;
  out.reserve(tracks_.size());
  for (const Track& t : tracks_)
    if (t.state() != kTrackTentative || cfg_.publish_tentative)
    {
      out.push_back(t.output(stamp));
      // At rest the yaw rate is unobservable (what the filter has is box-heading noise, -0.6
      // rad/s on a parked car at 0.1 m/s): a still track reports none turning.
      if (t.isStill(cfg_))
      {
        out.back().yaw_rate = 0.0;
        if (t.maxTravel() < cfg_.stationary_max_travel)
          out.back().velocity.setZero();
      }
    }
  return out;  // sorted by id (revived tracks are sorted back in)
}

void MultiObjectTracker::reviveLost(const std::vector<Detection>& detections, std::vector<int>& unmatched,
                                    const Eigen::Vector3d* sensor)
{
  if (lost_.empty() || unmatched.empty())
    return;
  // Lost tracks x unmatched known-class detections of a compatible class, by squared distance
  // within lost_gate (lost_moving_gate of the prediction for a moving one); the same assignment
  // solver as the live tracks.
  // A detection that a live confirmed track covers is a view of that object even when it fell
  // outside the track's gate (a parked car's box shifted by a metre): a lost track predicted
  // over the gap that takes it steals the live object's view (a passing car's track, lost
  // beside the ego and predicted 1.7 s on a drifting heading, came back on a parked car at
  // 10.8 m/s).
  const int nl = static_cast<int>(lost_.size()), nu = static_cast<int>(unmatched.size());
  std::vector<bool> covered(nu, false);
  for (int k = 0; k < nu; ++k)
    covered[k] = coveringTracks(detections[unmatched[k]], std::numeric_limits<double>::infinity(), 1) > 0;
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(nl, nu, kForbidden);
  for (int i = 0; i < nl; ++i)
  {
    const Track& t = lost_[i].track;
    const double gate = lost_[i].moving ? cfg_.lost_moving_gate : cfg_.lost_gate;
    const double gate2 = gate * gate;
    for (int k = 0; k < nu; ++k)
    {
      const Detection& d = detections[unmatched[k]];
      if (covered[k] || d.label == kClassUnknown || !labelsCompatible(t.label(), d.label))
        continue;
      const double d2 = (d.center.head<2>() - t.filter().position()).squaredNorm();
      if (d2 <= gate2)
        cost(i, k) = d2;
    }
  }
  const Assignment a = solveAssignment(cost, kForbidden);
  if (a.matches.empty())
    return;
  std::vector<bool> revived(nl, false), taken(nu, false);
  for (const auto& m : a.matches)
  {
    // A still track: no prediction over the gap, and the view counts with
    // partial_view_noise_scale times the noise: after the misses the filter's covariance is
    // wide and a plain update turned the view's offset into a velocity (parked speed p95 0.08
    // -> 0.10 m/s on the default scenario). A moving one was predicted all along.
    LostTrack& l = lost_[m.first];
    Track& t = l.track;
    t.update(detections[unmatched[m.second]], sensor, cfg_, l.moving ? 1.0 : cfg_.partial_view_noise_scale);
    tracks_.push_back(std::move(t));
    revived[m.first] = true;
    taken[m.second] = true;
  }
  std::vector<LostTrack> still_lost;
  for (int i = 0; i < nl; ++i)
    if (!revived[i])
      still_lost.push_back(std::move(lost_[i]));
  lost_ = std::move(still_lost);
  std::vector<int> rest;
  for (int k = 0; k < nu; ++k)
    if (!taken[k])
      rest.push_back(unmatched[k]);
  unmatched = std::move(rest);
}

}  // namespace lidar_tracking
