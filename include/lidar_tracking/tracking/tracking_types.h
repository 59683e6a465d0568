/**
 * @file tracking_types.h
 * @brief Plain data types of the ROS-free tracker: detections in, tracks out, configuration.
 */
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lidar_tracking/object_class.h"

namespace lidar_tracking
{
/// Number of class labels (see object_class.h), for per-class tables.
constexpr int kNumTrackClasses = kNumObjectClasses;

/// @brief Track states shared with the TrackedObject message.
enum TrackState : uint8_t
{
  kTrackTentative = 0,
  kTrackConfirmed = 1,
  kTrackCoasting = 2
};

/**
 * @brief One detected box, already transformed into the fixed frame.
 */
struct Detection
{
  Eigen::Vector3d center = Eigen::Vector3d::Zero();      ///< box centre (m)
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();  ///< length, width, height (m)
  double yaw = 0;  ///< heading (rad), ambiguous by pi for detections
  uint8_t label = 0;
  float confidence = 0;
  uint32_t num_points = 0;
  /// Centre on a drivable-area map's free cells (within the nodelet's map_confirm_margin); false
  /// without a map.
  bool on_drivable_area = false;
  /// An unknown box of a car's size or a car corner's (isCarSizedBox) centred on the drivable
  /// area itself: set by the nodelet from its map; see TrackerConfig::road_boxes_as_cars.
  bool road_box = false;
  /// Less than the nodelet's offroad_min_footprint of the box's footprint lies on a drivable-area
  /// map's free cells (a bench or a pole beside the road): no partial view of a vehicle, which
  /// stands on the road. False without a map.
  bool off_road = false;
};

/**
 * @brief A box of a car's or a van's size, or of a car's corner seen past what hides the rest
 * of it: 1.3-6.0 m long, 1.0-2.6 m wide, 1.1-2.3 m tall (a person or a cyclist is thinner, a
 * bus longer). @p dimensions as Detection::dimensions.
 */
inline bool isCarSizedBox(const Eigen::Vector3d& dimensions)
{
  const double l = std::max(dimensions.x(), dimensions.y()), w = std::min(dimensions.x(), dimensions.y());
  return l >= 1.3 && l <= 6.0 && w >= 1.0 && w <= 2.6 && dimensions.z() >= 1.1 && dimensions.z() <= 2.3;
}

/// @brief Whether @p p lies in the x-y box centred at @p centre, heading @p yaw, @p length x
/// @p width, grown by @p margin on every side.
inline bool insideBox(const Eigen::Vector2d& p, const Eigen::Vector2d& centre, double yaw, double length,
                      double width, double margin = 0.0)
{
  const Eigen::Vector2d d = p - centre;
  const double c = std::cos(yaw), s = std::sin(yaw);
  return std::fabs(c * d.x() + s * d.y()) <= 0.5 * length + margin &&
         std::fabs(-s * d.x() + c * d.y()) <= 0.5 * width + margin;
}

/// @brief Whether two x-y boxes (centre, heading, length x width) overlap by more than @p depth
/// (m) along every axis of both: the separating-axis test for two rectangles.
inline bool boxesOverlap(const Eigen::Vector2d& ca, double yaw_a, double la, double wa, const Eigen::Vector2d& cb,
                         double yaw_b, double lb, double wb, double depth = 0.0)
{
  const Eigen::Vector2d d = cb - ca;
  const Eigen::Vector2d ua(std::cos(yaw_a), std::sin(yaw_a)), ub(std::cos(yaw_b), std::sin(yaw_b));
  const Eigen::Vector2d va(-ua.y(), ua.x()), vb(-ub.y(), ub.x());  // the boxes' width axes
  const Eigen::Vector2d axes[4] = { ua, va, ub, vb };
  for (const auto& n : axes)
  {
    // Half extents of both boxes along n.
    const double ra = 0.5 * (la * std::fabs(n.dot(ua)) + wa * std::fabs(n.dot(va)));
    const double rb = 0.5 * (lb * std::fabs(n.dot(ub)) + wb * std::fabs(n.dot(vb)));
    if (std::fabs(n.dot(d)) > ra + rb - depth)
      return false;
  }
  return true;
}

/// @brief Motion model of every track's Kalman filter.
enum class MotionModel
{
  Static,                ///< position random walk, no velocity (reports zero velocity)
  ConstantVelocity,      ///< linear KF, [x y vx vy yaw]
  ConstantAcceleration,  ///< linear KF, [x y vx vy ax ay yaw]
  CTRV,                  ///< EKF, [x y v yaw yaw_rate]: constant turn rate and velocity
  IMM,                   ///< interacting multiple model of Static and CTRA or CTRV (TrackFilter)
  CTRA                   ///< EKF, [x y v yaw yaw_rate a]: CTRV with a longitudinal acceleration
};

/**
 * @brief Tracker parameters. Every field may be changed at run time (setConfig).
 *
 * Noise values were tuned on the synthetic sequences of test_tracking_filter.cpp (10 Hz,
 * 0.15 m centre noise, 0.1 rad yaw noise); see the README section on tracking.
 */
struct TrackerConfig
{
  /// IMM (Static + CTRV): on the synthetic sequences it matches CTRV on moving objects (speed
  /// RMSE 0.15 m/s straight and turning, yaw-rate RMSE 0.06 rad/s) and cuts the speed of a
  /// still object from 0.15 to 0.04 m/s RMS (table in test_tracking_filter, README). Its moving
  /// model is CTRA since the twenty-sixth session (imm_accel_state).
  MotionModel model = MotionModel::IMM;
  int confirm_hits = 6;  ///< original design: shown after matched in more than 5 frames
  /// A tentative track whose every detection so far was a car on a drivable-area map
  /// (Detection::on_drivable_area: its centre on the drivable area itself) is confirmed at this
  /// many hits instead (0 = off): cars on the road are confirmed sooner, clutter beside it is not.
  int map_confirm_hits = 3;
  /// Such a car track is confirmed at this many hits when no other track (of any state or
  /// class, lost ones included) comes within map_alone_margin of its box (0 = off): a car with
  /// nothing around it is not a second view of a tracked one.
  int map_alone_hits = 2;
  double map_alone_margin = 1.0;
  /// ... and when each of its detections had at least this many points: three people crossing
  /// 45 m out were one car box of fewer than 20 points for two sweeps.
  int map_alone_min_points = 20;
  /// and its filter's speed is below this (m/s; 0 = any speed): two boxes of a parked car 1.4 m
  /// apart (its face taken for its near end, then for its far end) read 12.7 m/s; a moving car
  /// waits for map_confirm_hits, a box more to settle its velocity.
  double map_alone_max_speed = 3.0;
  /// A track whose every detection was a truck or bus on the drivable area is confirmed at
  /// map_confirm_hits too once it has been this far (m) from where it was born (0 = off): a
  /// truck driving past needed confirm_hits, and a still one may be two parked cars seen as one.
  double map_confirm_moving_travel = 1.0;
  int max_misses = 5;    ///< a track is deleted at its max_misses-th consecutive miss
  /// A confirmed track slower than still_speed (m/s) is kept for this many misses instead: a
  /// still object's prediction does not drift, so coasting it through an occlusion or a few
  /// sweeps of unclassifiable fragments costs nothing and keeps its id. 0 = max_misses.
  int still_max_misses = 15;
  double still_speed = 0.5;
  /// A still track that was never farther than this from where it was born (m) reports zero
  /// velocity: a parked car's box centre wanders with the view (0.1-0.5 m/s in the filter).
  /// 0 = off.
  double stationary_max_travel = 2.0;
  /// Tentative tracks are deleted at this many consecutive misses (1: at the first miss, which
  /// keeps clutter from ever reaching confirm_hits).
  int tentative_max_misses = 1;
  /// A still tentative track whose every detection was a car centred on the drivable area
  /// (map_confirm_hits) is deleted only at this many consecutive misses, unless a confirmed
  /// track's box holds its centre or its box a confirmed track's (0 = tentative_max_misses): a
  /// far parked car seen as a car in scattered sweeps, a face or a sliver between them.
  int map_tentative_max_misses = 3;
  /// A tentative track of trucks or buses on the drivable area that moves (faster than
  /// still_speed, or moved by map_confirm_moving_travel) is deleted only at this many
  /// consecutive misses (0 = tentative_max_misses): a bus coming into view 50 m out is a bus box
  /// in most sweeps, but in some its side alone (a line of no class).
  int map_moving_tentative_max_misses = 2;
  /// A still track whose every detection was a truck (not a bus) centred on the drivable area,
  /// at most this long (m) and within map_van_length_tolerance of its first box's length, is
  /// confirmed at map_confirm_hits (a parked van; 0 = off: such a track waits for confirm_hits).
  double map_van_max_length = 6.5;
  double map_van_length_tolerance = 0.3;
  /// A still confirmed vehicle track that no detection took takes an unmatched vehicle
  /// detection whose box holds its centre and no other confirmed track's, as a view (a hit that
  /// leaves its state alone): the car merged with a pole beside it, a box too large to gate.
  bool still_merged_views = true;
  /// Of two still confirmed vehicle tracks whose boxes hold each other's centre, the one seen
  /// less often is deleted: two parked cars' boxes cannot overlap so; it is one car tracked twice.
  bool merge_still_duplicates = true;
  /// A track born on a car or truck box that overlaps a confirmed vehicle track's box by more
  /// than map_birth_overlap_depth (m) gets none of the map rules (map_confirm_hits,
  /// map_alone_hits, map_tentative_max_misses, the van rule): it waits for confirm_hits. Such a
  /// box holds part of the tracked vehicle (a passing car's rear joined with a parked van's face
  /// into one crosswise car). Negative = off.
  double map_birth_overlap_depth = 0.3;
  /// A car track's box grows no longer or wider than this (m; 0 = no limit; the clustering's
  /// car_bounds maxima): a box of two parked cars seen as one stretched the car's track over
  /// both, its centre 2 m off the car's.
  double car_max_length = 6.0;
  double car_max_width = 2.6;
  double gate_chi2 = 9.21;         ///< Mahalanobis gate on BEV position (2 dof, 99 %)
  double max_gate_distance = 4.0;  ///< and a hard distance gate (m)
  /// A compatible detection whose centre is within this distance (m) of a moving track passes
  /// the gate whatever its Mahalanobis distance: a long-tracked steady car has so small a
  /// covariance that, once it brakes or accelerates, it falls out of gate_chi2 half a metre off,
  /// coasts and is re-born under a new id. Still tracks keep the chi-square gate (a parked car's
  /// track taking the clutter beside it kept false tracks alive on KITTI). 0 = off.
  double min_gate_distance = 1.0;
  /// A gap between sweeps larger than this (s) drops every track: after it a prediction is
  /// meaningless and a stale track would steal a new object's detections.
  double max_dt = 1.0;
  bool publish_tentative = false;
  /// A track reports its most voted known class only when that class holds at least this share
  /// of all its (decaying) class votes, "unknown" included; else it reports unknown. Keeps a
  /// wall fragment that once looked car-sized from being reported as a car.
  double min_class_share = 0.34;
  /// A track is reported as a cyclist only once it has been seen this far (m) from where it was
  /// born; before that it is reported unknown (0 = off). A cyclist rides: cyclist-sized clusters
  /// that never move are posts, signs, parked bicycles and slices of parked cars, which were
  /// 766 of the default scenario's 794 false-positive cyclist frames.
  double cyclist_min_travel = 3.0;
  /// A still confirmed vehicle track that runs out of misses is not forgotten at once:
  /// for lost_max_age seconds (0 = off) it is kept out of sight, and a known-class detection
  /// within lost_gate m of it that no live track took revives it with its id (not predicted
  /// over the gap; the detection updates it with partial_view_noise_scale times the noise). A
  /// parked car lost
  /// for a few seconds behind a passing bus, or seen only as unclassifiable fragments, keeps
  /// its id instead of coming back as a new track after confirm_hits sweeps.
  double lost_max_age = 10.0;
  double lost_gate = 2.0;
  /// "Still" for lost_max_age: slower than still_speed, or never seen farther than this (m)
  /// from where it was born (a parked car's speed estimate can be noisy while it is fed views).
  double lost_max_travel = 2.0;
  /// A moving confirmed vehicle track with at least 2 confirm_hits hits that runs out of misses
  /// is kept out of sight for lost_moving_max_age seconds (0 = off), predicted every sweep, and
  /// revived by a known-class detection within lost_moving_gate m of its prediction: a car
  /// hidden behind another for a second keeps its id without being published while hidden.
  double lost_moving_max_age = 3.0;
  double lost_moving_gate = 2.0;
  /// false: detections of unknown class (walls, poles, hedges, fragments) are not tracked at
  /// all; the clustering stage still publishes them on `detections` for whoever wants every
  /// obstacle. Measured on the default scenario and KITTI 0000 (README): vehicle MOTA 0.31 ->
  /// 0.37 and -0.38 -> 0.35, speed RMSE 0.40 -> 0.27 m/s on the scenario.
  bool track_unknown = false;
  /// A road box (Detection::road_box: unknown, of a car's size, on the drivable area) that no
  /// confirmed or coasting track's box holds (within partial_view_margin) is taken as a car,
  /// confidence 0.2, confirmed after confirm_hits (not map_confirm_hits); one that a track's box
  /// holds stays unknown (a view of that track). Without a map no detection is a road box.
  bool road_boxes_as_cars = true;
  /// A still (slower than still_speed) pedestrian or cyclist track that no detection took this
  /// sweep and whose centre lies inside a car, truck or bus detection's box is deleted: the
  /// person was a car's corner seen small (a far parked car's end, a person by size in its first
  /// sweeps), and now the car is seen whole, in a detection the person track cannot take. A
  /// moving one is kept: a cyclist passing a bollard is a car-sized box for a sweep or two.
  bool drop_people_in_vehicles = true;
  /// A confirmed vehicle track may take a cyclist- or pedestrian-sized detection that lies
  /// inside its box and is no larger than it (plus partial_view_margin): a car's rear face or a
  /// slice of its side, seen from afar, fits the cyclist bounds. Such a detection is a hit that
  /// never votes for its class: a still track keeps its state, a moving one takes the position
  /// (with 4x the noise) but not the heading or size.
  bool vehicle_partial_views = true;
  double partial_view_margin = 0.3;
  /// A moving vehicle track takes such a view whatever its Mahalanobis distance (at the gate's
  /// cost): a face lies inside the box, up to half a box from the centre.
  bool moving_views_ungated = true;
  /// A partial view is no taller than the track's box (+ partial_view_margin): a post or a tree
  /// beside a parked car kept its track alive as a false car.
  bool partial_view_max_height = true;
  /// A moving vehicle track takes a detection of its own class whose centre lies inside its box
  /// (partial_view_margin) whatever its Mahalanobis distance, when no other confirmed track's box
  /// holds it: a car that comes into full view moves its box centre by up to half its length.
  bool moving_boxes_ungated = true;
  /// With track_unknown false: unknown-class detections reach the association too, but only as
  /// such partial views of a vehicle track (they never start a track).
  bool vehicle_unknown_views = true;
  /// A moving vehicle track takes an unknown view too when it is at least this share of the
  /// track's length (0 = never): a truck seen obliquely, one side and a sliver of its front, is a
  /// 9 x 1.3 m box, too thin for a truck, and its track was lost while it drove past.
  double moving_unknown_min_length = 0.8;
  /// ... when the track's box is at least this long (m): a car's track taking any 3-4 m unknown
  /// box in it cost KITTI's vehicle speed RMSE 0.05 m/s and gained nothing on the simulator.
  double moving_unknown_min_track_length = 6.0;
  /// A vehicle track's box is never shorter or narrower than this (m; 0 = no floor): a car seen
  /// end-on or through one face is a 1-2.5 m box whose centre lies on that face, half a car
  /// length from the car's. With the floor the box extends away from the sensor from the
  /// visible corner, as it does when a partial view follows a full one. Applied only when the
  /// update is given the sensor position (the nodelet always gives it).
  double vehicle_min_length = 3.8;
  double vehicle_min_width = 1.6;
  /// Association cost adds this times the squared heading innovation (modulo pi, over its
  /// variance, capped at 9): it only breaks ties between gated pairs, e.g. two cars crossing at
  /// the same point with different headings. 0 disables.
  double yaw_cost_weight = 1.0;
  /// A measured heading (modulo pi) more than this many sigma and 0.3 rad off the track's is
  /// treated as an outlier and not fused (a wrong association or an L-fit on the wrong side).
  double yaw_outlier_sigma = 3.0;
  /// A vehicle detection whose heading (modulo pi) lies more than this many degrees off a still
  /// confirmed vehicle track's is a misfit view: a far parked car's box, fitted across it or
  /// merged with a post beside it, rotates from sweep to sweep, and its centre moved the track
  /// at 1-2 m/s for a second. A misfit view is taken as a partial view (anchored on the sensor-
  /// facing corner, 4x the noise, no size) that holds the track's heading. It is gated both ways
  /// (as that view and as the whole box). From the third misfit view in a row whose headings
  /// agree within the same angle, they are full views whose heading is fused whatever its
  /// innovation: the track's own heading is what is off (a still track's drifts while it
  /// coasts). 0 = off.
  double misaligned_view_deg = 20.0;
  /// Misfit views smaller than partial_view_area_ratio of the track's footprint never turn a
  /// still track's heading, however many agree (a parked car's rear part fitted across it, sweep
  /// after sweep, turned its track by 90 deg; the box then no longer held its own views).
  bool small_views_keep_heading = true;
  /// A vehicle track's yaw rate is at most this times its speed (1/m: the tightest turn's
  /// curvature; 0 = no limit). A still car's heading, with no yaw rate to observe, spun at
  /// 1.4 rad/s after a few boxes fitted across it.
  double vehicle_max_curvature = 0.4;

  // --- measurement noise (standard deviations) ------------------------------------------
  double meas_pos_std = 0.15;  ///< box centre, per axis (m)
  double meas_yaw_std = 0.1;   ///< box heading (rad), modulo pi
  /// Box length / width noise (m). A centre re-anchored on the visible corner moves by half
  /// the size error, so that axis's centre noise grows by (meas_size_std / 2)^2.
  double meas_size_std = 0.25;
  /// A detection whose footprint (l*w) is below this fraction of the track's smoothed footprint
  /// is a partial view: its centre noise is multiplied by partial_view_noise_scale.
  double partial_view_area_ratio = 0.7;
  double partial_view_noise_scale = 3.0;

  // --- process noise ----------------------------------------------------------------------
  double accel_std = 1.5;       ///< CV / CTRV: white acceleration (m/s^2)
  /// A moving track whose smoothed normalised innovation squared (2 on average for a consistent
  /// filter; smoothed with gain 0.3 over full views) exceeds maneuver_nis is predicted with
  /// maneuver_accel_scale times accel_std until it settles: a car braking at 4 m/s^2 was
  /// followed with a 2 m/s lag (multi_lane vehicle speed RMSE 0.393 -> 0.336 m/s). 0 = off.
  double maneuver_nis = 3.0;
  double maneuver_accel_scale = 5.0;
  /// Also a manoeuvre: a CUSUM of the full views' normalised innovation along the heading
  /// (drift maneuver_cusum_drift per sweep) above maneuver_cusum, either sign: braking puts
  /// every detection a little behind the prediction long before the NIS grows. 0 = off.
  double maneuver_cusum = 4.0;
  double maneuver_cusum_drift = 0.5;
  double jerk_std = 3.0;        ///< CA: white jerk (m/s^3)
  double yaw_accel_std = 0.6;   ///< CTRV: white yaw acceleration (rad/s^2)
  double yaw_walk_std = 0.3;    ///< Static / CV / CA: heading random walk (rad/sqrt(s))
  double static_walk_std = 0.05;  ///< Static: position random walk (m/sqrt(s))

  // --- IMM (Static + CTRV or CTRA) --------------------------------------------------------
  double imm_switch_time = 5.0;  ///< mean time (s) between model switches (Markov chain)
  /// Cap of one update's |log likelihood ratio| between the models: with the 5 s switch time a
  /// moving track needs two Static-like sweeps in a row to be reported as stopped.
  double imm_max_log_likelihood_ratio = 3.0;
  /// Moving -> static switching is scaled by exp(-v^2 / (2 imm_stop_speed^2)), v = CTRV speed
  /// (m/s): a car must slow down before it can be parked.
  double imm_stop_speed = 1.0;
  double imm_initial_static_prob = 0.5;  ///< Static model probability of a new track
  /// The IMM's moving hypothesis is itself a pair of CTRV filters: one with accel_std, one
  /// "agile" with imm_agile_accel_scale times it, mixed as an IMM with mean sojourn time
  /// imm_agile_switch_time (s). A braking or accelerating car shifts the weight to the agile
  /// filter within a few sweeps, a steady one stays on the smooth filter. <= 1 = off (one CTRV).
  double imm_agile_accel_scale = 0.0;
  double imm_agile_switch_time = 2.0;
  /// The IMM's moving hypothesis is CTRA instead of CTRV: its speed follows a braking or
  /// accelerating car without the lag a constant-velocity model has under steady acceleration.
  bool imm_accel_state = true;
  /// CTRA: white jerk (m/s^3) driving the acceleration, and the acceleration's decay time (s;
  /// 0 = none): a car brakes or accelerates for a few seconds, then drives on steadily.
  double ctra_jerk_std = 2.0;
  double ctra_accel_time = 1.0;
  /// CTRA: a track missed in the last sweep is predicted with its acceleration set to zero.
  bool ctra_coast_constant_speed = true;
  /// CTRA: a partial view (a face, a slice, a box smaller than partial_view_area_ratio of the
  /// track's) updates position, speed and heading but not the acceleration.
  bool ctra_partial_hold_accel = true;

  // --- initial uncertainty of a new track -------------------------------------------------
  double init_speed_std = 8.0;     ///< (m/s) per axis; covers urban speeds within ~2 sigma
  double init_accel_std = 2.0;     ///< (m/s^2), CA
  double init_yaw_rate_std = 0.5;  ///< (rad/s), CTRV

  /// The heading is flipped by pi to the velocity direction once the speed exceeds both this
  /// (m/s) and 3 standard deviations of the speed estimate.
  double heading_flip_min_speed = 1.0;

  // --- box size smoothing -----------------------------------------------------------------
  double size_grow_gain = 0.5;    ///< fast growth: partial views only ever underestimate
  double size_shrink_gain = 0.05; ///< slow shrink: a partial view should not shrink the box
  double z_gain = 0.3;            ///< centre height low-pass gain
};

/**
 * @brief One track after an update, in the fixed frame.
 */
struct TrackOutput
{
  uint32_t id = 0;
  uint8_t label = 0;
  float label_confidence = 0;
  uint8_t state = 0;  ///< TrackState
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();
  double yaw = 0;
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();
  bool has_yaw_rate = false;
  double yaw_rate = 0, yaw_rate_variance = 0;
  bool has_acceleration = false;
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double age = 0;  ///< seconds since birth
  uint32_t hits = 0, consecutive_misses = 0;
};

}  // namespace lidar_tracking
