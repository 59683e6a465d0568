/**
 * @file multi_object_tracker.h
 * @brief ROS-free multi-object tracker: predict, gate, Hungarian association, update, track
 *        life cycle. Detections and tracks live in one fixed frame.
 */
#pragma once

#include "lidar_tracking/tracking/hungarian.h"
#include "lidar_tracking/tracking/track.h"
#include "lidar_tracking/tracking/tracking_types.h"

#include <cstddef>
#include <vector>

namespace lidar_tracking
{
/// @brief Why the last update() dropped all tracks.
enum class ResetReason
{
  None,            ///< no reset
  StampBackwards,  ///< stamp older than the previous one (looping bag): full reset
  TimeGap          ///< stamp more than max_dt after the previous one: tracks dropped
};

/**
 * @brief Tracks boxes over sweeps.
 *
 * Per sweep: dt = stamp - previous stamp; every track is predicted by dt (dt == 0, a repeated
 * stamp, predicts nothing); road boxes no live track's box holds become cars
 * (TrackerConfig::road_boxes_as_cars); the cost of track i / detection j is the squared Mahalanobis
 * distance of the BEV centre (re-anchored for partial views exactly as the update will use it)
 * under the innovation covariance, forbidden when above gate_chi2, when the raw centres are
 * farther apart than max_gate_distance or when the classes are incompatible; a capped heading
 * term (yaw_cost_weight) breaks ties between gated pairs; solveAssignment() picks the pairs.
 * Matched tracks are updated, unmatched tracks count a miss (confirmed -> coasting, deleted at
 * max_misses; tentative deleted at tentative_max_misses, default 1 = at the first miss), each
 * unmatched detection births a tentative track, confirmed after confirm_hits hits. A still
 * confirmed vehicle track that runs out of misses is kept out of sight for lost_max_age
 * seconds: a known-class detection within lost_gate of it that no live track took revives it
 * (same id, confirmed at once) instead of starting a new track. A moving one with at least
 * 2 confirm_hits hits is kept for lost_moving_max_age seconds, predicted every sweep, and
 * revived within lost_moving_gate of its prediction.
 *
 * Time: a stamp older than the previous one resets the tracker (ResetReason::StampBackwards);
 * a gap above max_dt drops every track (ResetReason::TimeGap), because a prediction that far
 * is meaningless and would steal detections from new objects; both set lastUpdateWasReset()
 * and the sweep's detections then start new tracks. Ids keep counting up across resets.
 */
class MultiObjectTracker
{
public:
  explicit MultiObjectTracker(const TrackerConfig& cfg = {});

  /// @brief Live reconfigure; tracks are kept (a new motion model converts their filters).
  void setConfig(const TrackerConfig& cfg);
  const TrackerConfig& config() const { return cfg_; }

  /// @brief Forgets all tracks and the last stamp; ids keep counting up (never reused in a run).
  void reset();

  /**
   * @brief One sweep. stamp in seconds. Returns confirmed + coasting tracks (plus tentative if
   *        configured), sorted by id. Without a sensor position the partial-view side is
   *        inferred from the innovation; prefer the overload below.
   */
  std::vector<TrackOutput> update(double stamp, const std::vector<Detection>& detections);

  /**
   * @brief Same, with the sensor origin in the fixed frame at this sweep, which tells which box
   *        corner is the visible one (partial-view re-anchoring, see Track).
   */
  std::vector<TrackOutput> update(double stamp, const std::vector<Detection>& detections,
                                  const Eigen::Vector3d& sensor_position);

  /// @brief True when the last update() dropped the tracks (see lastResetReason()).
  bool lastUpdateWasReset() const { return last_reason_ != ResetReason::None; }
  ResetReason lastResetReason() const { return last_reason_; }

  std::size_t numTracks() const { return tracks_.size(); }
  /// @brief All tracks, tentative included, in creation order.
  const std::vector<Track>& tracks() const { return tracks_; }

  /// @brief The association result of the last update (rows: tracks before births, cols:
  ///        detections), for diagnostics and tests.
  /// (Detection indices count the detections that reach the association: all of them, except
  /// with track_unknown and vehicle_unknown_views both off, the known-class ones in input order,
  /// road boxes taken as cars among them.)
  const Assignment& lastAssignment() const { return last_assignment_; }

private:
  std::vector<TrackOutput> step(double stamp, const std::vector<Detection>& detections,
                                const Eigen::Vector3d* sensor);
  void buildCostMatrix(const std::vector<Detection>& detections, const Eigen::Vector3d* sensor);
  /// Confirmed or coasting tracks within sqrt(@p max_d2) m of @p det whose box covers it
  /// (Track::covers with partial_view_margin), counted up to @p stop_at.
  int coveringTracks(const Detection& det, double max_d2, int stop_at) const;

  TrackerConfig cfg_;
  std::vector<Track> tracks_;
  uint32_t next_id_ = 1;
  bool has_stamp_ = false;
  double last_stamp_ = 0;
  ResetReason last_reason_ = ResetReason::None;
  Eigen::MatrixXd cost_;
  std::vector<int> covering_;  ///< per detection: coveringTracks(.., 2) (buildCostMatrix)
  Assignment last_assignment_;
  std::vector<Detection> known_;  ///< the detections used when unknown ones are left out
  std::vector<Detection> road_boxes_;  ///< the sweep's detections with its road boxes relabelled
  /// Confirmed vehicle tracks past their misses (TrackerConfig::lost_max_age,
  /// lost_moving_max_age): not published, revived by a detection at their (predicted) place.
  struct LostTrack
  {
    Track track;
    double since;  ///< stamp it was lost at
    bool moving;   ///< predicted every sweep, revived within lost_moving_gate
  };
  std::vector<LostTrack> lost_;
  void reviveLost(const std::vector<Detection>& detections, std::vector<int>& unmatched, const Eigen::Vector3d* sensor);
  /// Unmatched still vehicle tracks take the unmatched vehicle detection whose box holds their
  /// centre and no other non-tentative track's (TrackerConfig::still_merged_views).
  void takeMergedViews(const std::vector<Detection>& detections, const Eigen::Vector3d* sensor);
  /// Marks in @p dropped the one seen less often of two still confirmed vehicle tracks whose
  /// boxes hold each other's centre (TrackerConfig::merge_still_duplicates).
  void dropStillDuplicates(std::vector<char>& dropped) const;
  /// @p t is tentative and alive only by TrackerConfig::map_tentative_max_misses.
  bool keptOnlyAsMapTentative(const Track& t) const;
  /// Another, non-tentative track's box holds @p t's centre, or @p t's box holds its centre.
  bool nearConfirmedTrack(const Track& t) const;
  /// @p d's box overlaps the box of one of the first @p n tracks that is a confirmed vehicle, by
  /// more than TrackerConfig::map_birth_overlap_depth.
  bool overlapsConfirmedVehicle(const Detection& d, std::size_t n) const;
  /// Confirms the tentative map cars that have map_alone_hits and no other track, live or lost,
  /// within map_alone_margin of their box (TrackerConfig::map_alone_hits).
  void confirmAloneMapCars();
};

}  // namespace lidar_tracking
