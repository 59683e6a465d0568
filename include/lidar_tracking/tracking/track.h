/**
 * @file track.h
 * @brief One track: motion filter plus box size, height, class votes and life-cycle counters.
 */
#pragma once

#include "lidar_tracking/tracking/track_filter.h"
#include "lidar_tracking/tracking/tracking_types.h"

#include <array>

namespace lidar_tracking
{
/// @brief Vehicles (car/truck/bus) and vulnerable road users (cyclist/pedestrian) never mix;
///        unknown is compatible with everything.
bool labelsCompatible(uint8_t a, uint8_t b);

/**
 * @brief A single tracked object in the fixed frame.
 *
 * Partial views: the box of a partly visible car is shorter and its centre is shifted toward
 * the sensor, while the box corner nearest the sensor is observed correctly. The track keeps
 * smoothed full dimensions (fast growth, slow shrink) and
 *  1. re-anchors the measured centre on that visible corner: measured centre = visible corner
 *     minus half the smoothed dimensions, so a short box does not pull the centre;
 *  2. when the smoothed dimensions change, moves the state's centre by the same amount away
 *     from the visible corner, so the growth from partial to full view is a pure position shift
 *     and never enters the velocity;
 *  3. inflates the centre noise of a detection clearly smaller than the smoothed box.
 * The visible corner comes from the sensor position when the caller gives one; without it, the
 * side is inferred from the innovation (the centre of a shorter box lies toward the sensor).
 */
class Track
{
public:
  /// @brief Births a tentative track from an unmatched detection.
  /// @p sensor (when given) marks the birth box's sensor-nearest corner (see near_travel_).
  Track(uint32_t id, double stamp, const Detection& det, const TrackerConfig& cfg,
        const Eigen::Vector3d* sensor = nullptr);

  /// @brief Prediction only (dt <= 0 does nothing).
  void predict(double dt, const TrackerConfig& cfg);

  /// @brief Measurement update with an associated detection; sensor may be null.
  void update(const Detection& det, const Eigen::Vector3d* sensor, const TrackerConfig& cfg, double noise_scale = 1.0);

  /// @brief Squared Mahalanobis distance of the detection's (re-anchored) centre.
  double gateDistance(const Detection& det, const Eigen::Vector3d* sensor,
                      const TrackerConfig& cfg) const;

  /// @brief No detection this sweep: counts the miss, confirmed tracks start coasting.
  void markMissed();

  /// @brief True when the track has been missed too often for its state.
  bool expired(const TrackerConfig& cfg) const;
  /// Every detection a truck or bus on the drivable area, and moved by map_confirm_moving_travel.
  bool movedOnMapAsTruck(const TrackerConfig& cfg) const;

  /// Whether @p det may update this track although their classes differ: see
  /// TrackerConfig::vehicle_partial_views. Never one marked Detection::off_road.
  bool takesPartialView(const Detection& det, const TrackerConfig& cfg) const;
  /// A detection of another class group than this vehicle track's (or unknown, when unknown
  /// detections are not tracked): what takesPartialView() lets through is such a view.
  bool isPartialView(const Detection& det, const TrackerConfig& cfg) const;
  /// A vehicle-class detection more than misaligned_view_deg off a still confirmed vehicle
  /// track's heading (TrackerConfig::misaligned_view_deg): a partial view too.
  bool isMisfitView(const Detection& det, const TrackerConfig& cfg) const;
  /// @p det is no larger than this track's box (plus @p margin) and its centre lies inside the
  /// box (plus @p margin): a view of this object, whatever its class.
  bool covers(const Detection& det, double margin) const;
  /// @p p lies inside this track's box, grown by @p margin on every side.
  bool boxHolds(const Eigen::Vector2d& p, double margin = 0.0) const;
  /// Slower than cfg.still_speed: coasts for still_max_misses, takes unknown fragments as views.
  bool isStill(const TrackerConfig& cfg) const;

  /// @brief Snapshot for the caller, stamp is the current sweep's time.
  TrackOutput output(double stamp) const;

  uint32_t id() const { return id_; }
  uint32_t hits() const { return hits_; }
  /// Consecutive sweeps without a detection.
  uint32_t misses() const { return misses_; }
  /// Farthest distance (m) the track has been seen from where it was born.
  double maxTravel() const { return max_travel_; }
  uint8_t label() const;
  uint8_t state() const { return state_; }
  /// Every detection so far a car centred on the drivable area (TrackerConfig::map_confirm_hits).
  bool onMapCar() const { return on_map_car_; }
  /// Its map rules (map_confirm_hits, map_alone_hits, map_tentative_max_misses, the van rule) no
  /// longer apply: it waits for confirm_hits like a track off the map (TrackerConfig::map_birth_overlap_depth).
  void leaveMap() { on_map_car_ = on_map_truck_ = map_van_ = false; }
  /// The fewest points of any of its detections.
  uint32_t fewestPoints() const { return fewest_points_; }
  /// A tentative track becomes confirmed (TrackerConfig::map_alone_hits).
  void confirm()
  {
    if (state_ == kTrackTentative)
      state_ = kTrackConfirmed;
  }
  TrackFilter& filter() { return filter_; }
  const TrackFilter& filter() const { return filter_; }
  const Eigen::Vector3d& dimensions() const { return dims_; }

  /// @brief Heading term of the association cost (see TrackerConfig::yaw_cost_weight).
  double yawCost(const Detection& det, const TrackerConfig& cfg) const;

  /// @brief Base centre noise of a detection (before partial-view inflation).
  static Eigen::Matrix2d baseMeasurementNoise(const TrackerConfig& cfg);

private:
  /// What one detection means for this track (shared by gating and update).
  struct Measurement
  {
    Eigen::Vector2d z;      ///< centre re-anchored on the visible corner
    Eigen::Vector2d shift;  ///< state centre shift caused by the size change
    Eigen::Matrix2d R;      ///< centre noise (inflated for partial views)
    double yaw, yaw_var;    ///< heading, modulo pi nearest the track's
    bool use_yaw;           ///< heading observable and not an outlier
    Eigen::Vector3d dims;   ///< smoothed size after this detection
    bool partial = false;   ///< a view of part of the object (its centre noise inflated)
  };
  Measurement measure(const Detection& det, const Eigen::Vector3d* sensor,
                      const TrackerConfig& cfg) const;
  /// measure() with the view handling chosen: @p as_view anchors the track's box on the view.
  Measurement measureAs(const Detection& det, const Eigen::Vector3d* sensor, const TrackerConfig& cfg,
                        bool as_view) const;
  /// The measurement's anchored innovation (before the shift) and its covariance.
  struct Innovation
  {
    Eigen::Vector2d nu;
    Eigen::Matrix2d S;
    double nis() const { return nu.dot(S.inverse() * nu); }  ///< squared Mahalanobis distance
  };
  Innovation innovation(const Measurement& m) const;
  /// Squared Mahalanobis distance of the measurement's anchored innovation (before the shift).
  double innovationNis(const Measurement& m) const { return innovation(m).nis(); }

  /// Whether the detector's heading is worth measuring (elongated, not a pedestrian).
  static bool yawObservable(const Detection& det);
  /// The heading test of isMisfitView alone, without the run of agreeing views.
  bool headingMisfit(const Detection& det, const TrackerConfig& cfg) const;
  /// @p det's heading agrees with the run of misfit views before it (misfit_run_ > 0).
  bool agreesWithMisfits(const Detection& det, const TrackerConfig& cfg) const;
  /// A misfit smaller than partial_view_area_ratio of the track's footprint, with
  /// small_views_keep_heading: it never turns the track, nor counts towards a run of misfits.
  bool smallMisfit(const Detection& det, const TrackerConfig& cfg) const;

  uint32_t id_;
  double birth_stamp_;
  TrackFilter filter_;
  Eigen::Vector3d dims_;
  double z_;      ///< low-passed centre height
  double z_var_;  ///< its variance
  std::array<float, kNumTrackClasses> votes_{};
  double min_class_share_ = 0.0;  ///< TrackerConfig::min_class_share, refreshed on every update
  double cyclist_min_travel_ = 0.0;  ///< TrackerConfig::cyclist_min_travel, likewise
  Eigen::Vector2d birth_position_ = Eigen::Vector2d::Zero();
  bool on_map_car_ = false;  ///< every detection so far a car on the drivable area
  uint32_t fewest_points_ = 0;  ///< the fewest points of any of its detections
  bool on_map_truck_ = false;  ///< every detection so far a truck or bus on the drivable area
  bool map_van_ = false;       ///< every detection so far a van-sized truck of one length (map_van_max_length)
  double first_length_ = 0.0;  ///< the first detection's box length (m)
  double max_travel_ = 0.0;  ///< farthest distance from birth_position_ after an update (m)
  /// The sensor-nearest corner of the birth box, and the farthest any later box's moved from it
  /// (m): a box that grows as more of a still object comes into view keeps its near corner,
  /// one approaching the sensor moves it whatever its centre does.
  Eigen::Vector2d birth_near_ = Eigen::Vector2d::Zero();
  bool have_birth_near_ = false;
  double near_travel_ = 0.0;
  /// Misfit views in a row whose headings agree (each within misaligned_view_deg of the one
  /// before), and the last one's heading: from the third such view on they are taken as full
  /// views (the track's own heading is what is off: a still track's drifts while it coasts).
  int misfit_run_ = 0;
  double misfit_yaw_ = 0.0;
  double nis_ema_ = 2.0;     ///< smoothed normalised innovation squared of full views
  double cusum_ahead_ = 0.0, cusum_behind_ = 0.0;  ///< CUSUM of the along-heading innovation
  uint8_t state_ = kTrackTentative;
  uint32_t hits_ = 1, misses_ = 0;
};

}  // namespace lidar_tracking
