/**
 * @file tracking_track.cpp
 * @brief Track update: partial-view re-anchoring, size smoothing, class votes (see track.h).
 */
#include "lidar_tracking/tracking/track.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace
{
int labelGroup(uint8_t l)
{
  if (isVehicleClass(l))
    return 1;
  if (isPersonClass(l))
    return 2;
  return 0;
}

/// Truck or bus: the vehicle classes a still pair of merged parked cars can take by size.
bool isTruckOrBus(uint8_t l) { return isVehicleClass(l) && l != kClassCar; }

double signOr(double v, double fallback) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : fallback); }

/// Smoothed size: detections only ever see part of an object, so growth is trusted faster.
double smoothSize(double current, double measured, const TrackerConfig& cfg)
{
  const double gain = measured > current ? cfg.size_grow_gain : cfg.size_shrink_gain;
  return current + gain * (measured - current);
}
}  // namespace

bool labelsCompatible(uint8_t a, uint8_t b)
{
  const int ga = labelGroup(a), gb = labelGroup(b);
  return ga == 0 || gb == 0 || ga == gb;
}

bool Track::isPartialView(const Detection& det, const TrackerConfig& cfg) const
{
  return labelGroup(label()) == 1 &&
         (labelGroup(det.label) == 2 || (det.label == kClassUnknown && !cfg.track_unknown) || isMisfitView(det, cfg));
}

namespace
{
/// |a - b| modulo pi.
double headingGap(double a, double b)
{
  return std::abs(MotionFilter::wrapAngle(MotionFilter::nearestModuloPi(a, b) - b));
}
}  // namespace

bool Track::headingMisfit(const Detection& det, const TrackerConfig& cfg) const
{
  return cfg.misaligned_view_deg > 0 && state_ != kTrackTentative && labelGroup(label()) == 1 &&
         isVehicleClass(det.label) && yawObservable(det) && isStill(cfg) &&
         headingGap(det.yaw, filter_.yaw()) > cfg.misaligned_view_deg * M_PI / 180.0;
}

bool Track::agreesWithMisfits(const Detection& det, const TrackerConfig& cfg) const
{
  return misfit_run_ > 0 && headingGap(det.yaw, misfit_yaw_) <= cfg.misaligned_view_deg * M_PI / 180.0;
}

bool Track::isMisfitView(const Detection& det, const TrackerConfig& cfg) const
{
  return headingMisfit(det, cfg) && !(misfit_run_ >= 2 && agreesWithMisfits(det, cfg) && !smallMisfit(det, cfg));
}

bool Track::smallMisfit(const Detection& det, const TrackerConfig& cfg) const
{
  return cfg.small_views_keep_heading &&
         det.dimensions.x() * det.dimensions.y() < cfg.partial_view_area_ratio * dims_.x() * dims_.y();
}

bool Track::isStill(const TrackerConfig& cfg) const
{
  return filter_.velocity().norm() < cfg.still_speed;
}

bool Track::takesPartialView(const Detection& det, const TrackerConfig& cfg) const
{
  if (!cfg.vehicle_partial_views || state_ == kTrackTentative || det.off_road || !isPartialView(det, cfg))
    return false;
  // No taller than the vehicle: a tree or a pole beside a parked car is not a view of it.
  if (cfg.partial_view_max_height && det.dimensions.z() > dims_.z() + cfg.partial_view_margin)
    return false;
  // Unknown fragments only for a still vehicle: a moving track fed a parked car's fragments was
  // dragged along beside it. A long moving one (a truck or bus) takes an unknown box of nearly
  // its own length (its side seen at an angle: a truck 1.3 m wide by its points).
  if (det.label == kClassUnknown)
  {
    const bool long_side = cfg.moving_unknown_min_length > 0 &&
                           dims_.x() >= cfg.moving_unknown_min_track_length &&
                           std::max(det.dimensions.x(), det.dimensions.y()) >=
                               cfg.moving_unknown_min_length * dims_.x();
    if (!cfg.vehicle_unknown_views || !(isStill(cfg) || long_side))
      return false;
  }
  return covers(det, cfg.partial_view_margin);
}

bool Track::covers(const Detection& det, double m) const
{
  if (std::max(det.dimensions.x(), det.dimensions.y()) > dims_.x() + m ||
      std::min(det.dimensions.x(), det.dimensions.y()) > dims_.y() + m)
    return false;
  // The detection's centre in the track's box frame (a circle around the box first: most pairs
  // of a busy sweep are far apart, and need no sine or cosine).
  const Eigen::Vector2d d = det.center.head<2>() - filter_.position();
  const double reach = 0.5 * std::hypot(dims_.x(), dims_.y()) + std::sqrt(2.0) * m;
  if (d.squaredNorm() > reach * reach)
    return false;
  return boxHolds(det.center.head<2>(), m);
}

bool Track::boxHolds(const Eigen::Vector2d& p, double margin) const
{
  return insideBox(p, filter_.position(), filter_.yaw(), dims_.x(), dims_.y(), margin);
}

double Track::yawCost(const Detection& det, const TrackerConfig& cfg) const
{
  if (cfg.yaw_cost_weight <= 0 || !yawObservable(det))
    return 0.0;
  const double d = headingGap(det.yaw, filter_.yaw());
  const double var = filter_.yawVariance() + cfg.meas_yaw_std * cfg.meas_yaw_std;
  return cfg.yaw_cost_weight * std::min(d * d / var, 9.0);
}

Eigen::Matrix2d Track::baseMeasurementNoise(const TrackerConfig& cfg)
{
  return Eigen::Matrix2d::Identity() * (cfg.meas_pos_std * cfg.meas_pos_std);
}

bool Track::yawObservable(const Detection& det)
{
  // A near-square footprint has no meaningful heading, nor has a pedestrian's box.
  const double l = det.dimensions.x(), w = det.dimensions.y();
  return det.label != kClassPedestrian && std::max(l, w) > 1.2 * std::min(l, w);
}

namespace
{
/// The corner of @p det's box nearest the sensor, in the plane.
Eigen::Vector2d nearCorner(const Detection& det, const Eigen::Vector3d& sensor)
{
  const Eigen::Vector2d c = det.center.head<2>(), u(std::cos(det.yaw), std::sin(det.yaw)), n(-u.y(), u.x());
  const Eigen::Vector2d r = sensor.head<2>() - c;
  return c + (r.dot(u) >= 0 ? 0.5 : -0.5) * det.dimensions.x() * u + (r.dot(n) >= 0 ? 0.5 : -0.5) * det.dimensions.y() * n;
}
}  // namespace

Track::Track(uint32_t id, double stamp, const Detection& det, const TrackerConfig& cfg, const Eigen::Vector3d* sensor)
  : id_(id), birth_stamp_(stamp), dims_(det.dimensions), z_(det.center.z()),
    z_var_(cfg.meas_pos_std * cfg.meas_pos_std)
{
  min_class_share_ = cfg.min_class_share;
  cyclist_min_travel_ = cfg.cyclist_min_travel;
  birth_position_ = det.center.head<2>();
  if (sensor)
    birth_near_ = nearCorner(det, *sensor), have_birth_near_ = true;
  const double yaw_var = yawObservable(det) ? cfg.meas_yaw_std * cfg.meas_yaw_std : M_PI * M_PI;
  filter_.init(cfg.model, det.center.head<2>(), baseMeasurementNoise(cfg), det.yaw, yaw_var, cfg);
  votes_[det.label < kNumTrackClasses ? det.label : 0] += std::max(det.confidence, 0.1f);
  on_map_car_ = det.label == kClassCar && det.on_drivable_area;
  fewest_points_ = det.num_points;
  on_map_truck_ = isTruckOrBus(det.label) && det.on_drivable_area;
  first_length_ = std::max(det.dimensions.x(), det.dimensions.y());
  map_van_ = det.label == kClassTruck && det.on_drivable_area && first_length_ <= cfg.map_van_max_length;
}

void Track::predict(double dt, const TrackerConfig& cfg)
{
  if (filter_.model() != cfg.model)
    filter_.setModel(cfg.model, cfg);  // live reconfigure of the model
  // A moving track whose recent innovations are much larger than the filter expects is
  // manoeuvring (braking, accelerating): it is predicted with maneuver_accel_scale times the
  // acceleration noise until they settle.
  const bool manoeuvre = !isStill(cfg) && ((cfg.maneuver_nis > 0 && nis_ema_ > cfg.maneuver_nis) ||
                                           (cfg.maneuver_cusum > 0 && std::max(cusum_ahead_, cusum_behind_) > cfg.maneuver_cusum));
  // A track that was missed coasts at its speed: an acceleration held over sweeps without a
  // detection turns a parked car's small spurious one into a speed that makes it "moving".
  if (misses_ > 0 && cfg.ctra_coast_constant_speed)
    filter_.zeroAcceleration();
  // A vehicle turns only as it moves: a still one's yaw rate, unobservable, spun its heading.
  if (labelGroup(label()) == 1)
    filter_.limitYawRate(cfg.vehicle_max_curvature);
  filter_.predict(dt, cfg, manoeuvre ? cfg.maneuver_accel_scale : 1.0);
}

Track::Measurement Track::measure(const Detection& det, const Eigen::Vector3d* sensor,
                                  const TrackerConfig& cfg) const
{
  return measureAs(det, sensor, cfg, isPartialView(det, cfg));
}

Track::Measurement Track::measureAs(const Detection& det, const Eigen::Vector3d* sensor, const TrackerConfig& cfg,
                                    bool as_view) const
{
  Measurement m;
  if (sensor && as_view)
  {
    // A vehicle's face or slice (a cyclist-, pedestrian-sized or unknown box) has its own
    // heading, not the vehicle's: the view's extent is taken along the track's axes, and the
    // track's box, unchanged in size, is put with its sensor-facing corner on the view's (a
    // rear face seen from behind is the box's rear end, half a car length behind the centre).
    m.yaw = filter_.yaw();
    const Eigen::Vector2d u(std::cos(m.yaw), std::sin(m.yaw)), n(-u.y(), u.x());
    const Eigen::Vector2d c_det = det.center.head<2>();
    const double a = det.yaw - m.yaw, ca = std::abs(std::cos(a)), sa = std::abs(std::sin(a));
    const double l = det.dimensions.x(), w = det.dimensions.y();
    const double L = dims_.x(), W = dims_.y();
    const double eu = std::min(ca * l + sa * w, L), en = std::min(sa * l + ca * w, W);
    const Eigen::Vector2d r = sensor->head<2>() - c_det;
    const double sx = signOr(r.dot(u), 1.0), sy = signOr(r.dot(n), 1.0);
    m.dims = dims_;
    m.shift = Eigen::Vector2d::Zero();
    m.z = c_det + sx * (eu - L) / 2 * u + sy * (en - W) / 2 * n;
    m.R = baseMeasurementNoise(cfg) * (cfg.partial_view_noise_scale * cfg.partial_view_noise_scale);
    const double anchor_var = 0.25 * cfg.meas_size_std * cfg.meas_size_std;
    m.R += anchor_var * (u * u.transpose() + n * n.transpose());
    m.yaw_var = cfg.meas_yaw_std * cfg.meas_yaw_std;
    m.use_yaw = false;
    m.partial = true;
    return m;
  }
  // Box frame: the detection's heading, taken modulo pi nearest the track's, so that length
  // and width of detection and track refer to the same axes.
  m.yaw = MotionFilter::nearestModuloPi(det.yaw, filter_.yaw());
  const Eigen::Vector2d u(std::cos(m.yaw), std::sin(m.yaw)), n(-u.y(), u.x());
  const Eigen::Vector2d c_det = det.center.head<2>();
  const double l = det.dimensions.x(), w = det.dimensions.y();
  const double L0 = dims_.x(), W0 = dims_.y();
  double L1 = smoothSize(L0, l, cfg), W1 = smoothSize(W0, w, cfg);
  // The vehicle size floor needs the sensor: it says which way the unseen part extends.
  if (sensor && labelGroup(label()) == 1)
    L1 = std::max(L1, cfg.vehicle_min_length), W1 = std::max(W1, cfg.vehicle_min_width);
  // A car's box is no larger than a car: a box of two parked cars seen as one does not stretch
  // the track over both (the measured centre is anchored on the visible corner, as a view's).
  if (label() == kClassCar)
  {
    if (cfg.car_max_length > 0)
      L1 = std::min(L1, std::max(cfg.car_max_length, L0));
    if (cfg.car_max_width > 0)
      W1 = std::min(W1, std::max(cfg.car_max_width, W0));
  }
  m.dims = Eigen::Vector3d(L1, W1, smoothSize(dims_.z(), det.dimensions.z(), cfg));

  // Side of the visible corner along u and n (+1: toward +u / +n).
  double sx, sy;
  if (sensor)
  {
    const Eigen::Vector2d r = sensor->head<2>() - c_det;
    sx = signOr(r.dot(u), 1.0);
    sy = signOr(r.dot(n), 1.0);
  }
  else
  {
    // The visible corner is common to the track's box (size L0) and the detection (size l):
    // c_det - c_track = -s (l - L0) / 2 along each axis. Only trust this when the size
    // difference is clearly larger than the noise and the centre moved by about half of it;
    // otherwise no re-anchoring on that axis.
    const Eigen::Vector2d innov = c_det - filter_.position();
    const double min_diff = 4.0 * cfg.meas_pos_std;
    auto side = [&](double d_size, double d_centre) {
      if (std::abs(d_size) < min_diff || std::abs(d_centre) < 0.25 * std::abs(d_size))
        return 0.0;
      return -signOr(d_centre, 0.0) * signOr(d_size, 0.0);
    };
    sx = side(l - L0, innov.dot(u));
    sy = side(w - W0, innov.dot(n));
  }
  // (2) the size change moves the state's centre away from the visible corner.
  m.shift = -sx * (L1 - L0) / 2 * u - sy * (W1 - W0) / 2 * n;
  // (1) measured centre anchored on the visible corner with the smoothed size.
  m.z = c_det + sx * (l - L1) / 2 * u + sy * (w - W1) / 2 * n;

  // (3) partial views are noisier than the anchoring assumes.
  m.R = baseMeasurementNoise(cfg);
  m.partial = l * w < cfg.partial_view_area_ratio * L1 * W1;
  if (m.partial)
    m.R *= cfg.partial_view_noise_scale * cfg.partial_view_noise_scale;
  const double anchor_var = 0.25 * cfg.meas_size_std * cfg.meas_size_std;
  m.R += anchor_var * (sx * sx * u * u.transpose() + sy * sy * n * n.transpose());

  m.yaw_var = cfg.meas_yaw_std * cfg.meas_yaw_std;
  const double yaw_innov = std::abs(MotionFilter::wrapAngle(m.yaw - filter_.yaw()));
  const bool yaw_outlier =
      yaw_innov > 0.3 &&
      yaw_innov > cfg.yaw_outlier_sigma * std::sqrt(filter_.yawVariance() + m.yaw_var);
  m.use_yaw = yawObservable(det) && !yaw_outlier;
  return m;
}

double Track::gateDistance(const Detection& det, const Eigen::Vector3d* sensor,
                           const TrackerConfig& cfg) const
{
  // The same anchored innovation the update will see, so gate and update agree.
  // A box askew of the track is gated both as an anchored view and as the whole box: either
  // may be the right reading (a box fitted across a car; the track's own heading drifted).
  if (headingMisfit(det, cfg))
    return std::min(innovationNis(measureAs(det, sensor, cfg, true)), innovationNis(measureAs(det, sensor, cfg, false)));
  return innovationNis(measure(det, sensor, cfg));
}

Track::Innovation Track::innovation(const Measurement& m) const
{
  return { m.z - (filter_.position() + m.shift), filter_.innovationCovariance(m.R) };
}

void Track::update(const Detection& det, const Eigen::Vector3d* sensor, const TrackerConfig& cfg, double noise_scale)
{
  min_class_share_ = cfg.min_class_share;
  cyclist_min_travel_ = cfg.cyclist_min_travel;
  // A vehicle's partial view (see takesPartialView). On a still vehicle it is only a sign that
  // the vehicle is still there: the fragment's centre moved a parked car's track by up to half a
  // car length (parked speed p95 0.078 -> 0.119 m/s on the default scenario), so the track keeps
  // its state and is not counted as missed. A moving vehicle's track takes its position
  // (anchored on the view's sensor-facing corner, see measure()), with 4x the noise, as a
  // measurement (its motion model needs the position: coasting instead raised
  // the scenario's vehicle speed RMSE 0.27 -> 0.38 m/s), but not its heading or size (KITTI
  // vehicle MOTP 0.45 -> 0.42 m); the view never votes for its small class.
  const bool partial = isPartialView(det, cfg);
  const bool misfit = isMisfitView(det, cfg), heading_misfit = headingMisfit(det, cfg);
  // A misfit view (isMisfitView) is a whole vehicle fitted askew: its anchored position is kept
  // as a weak fix even on a still track, whose prediction otherwise drifts while it lasts.
  if (!(partial && isStill(cfg)) || misfit)
  {
    Measurement m = measureAs(det, sensor, cfg, partial);
    m.R *= noise_scale * noise_scale;
    if (partial)
    {
      // A moving vehicle's face: its heading is the face's, not the vehicle's, and its size is
      // not the vehicle's; the position is a weaker fix than a full view's. A misfit view holds
      // the track's heading: a still track's position fix alone turns it (the motion model's
      // heading is its velocity's, and a still track's velocity is noise).
      m.use_yaw = misfit;
      m.yaw = filter_.yaw();
      m.R *= 4.0;
    }
    else if (heading_misfit)
      m.use_yaw = yawObservable(det);  // agreeing misfit views: the track's heading is off
    // Normalised innovation squared (2 dof: 2 on average for a consistent filter), smoothed.
    if (!partial)
    {
      const Innovation in = innovation(m);
      nis_ema_ += 0.3 * (std::min(in.nis(), 100.0) - nis_ema_);
      // The CUSUM's sample: the same innovation along the heading, normalised.
      const Eigen::Vector2d u(std::cos(filter_.yaw()), std::sin(filter_.yaw()));
      const double var = u.dot(in.S * u);
      const double e = var > 0 ? u.dot(in.nu) / std::sqrt(var) : 0.0;
      cusum_ahead_ = std::max(0.0, cusum_ahead_ + e - cfg.maneuver_cusum_drift);
      cusum_behind_ = std::max(0.0, cusum_behind_ - e - cfg.maneuver_cusum_drift);
    }
    filter_.shiftPosition(m.shift);
    filter_.update(m.z, m.R, m.use_yaw, m.yaw, m.yaw_var, (m.partial || partial) && cfg.ctra_partial_hold_accel);
    filter_.resolveHeading(cfg);
    if (!partial)
      dims_ = m.dims;
    z_ += cfg.z_gain * (det.center.z() - z_);
    // Steady-state variance of a first-order low-pass with gain g on white noise: g / (2 - g).
    z_var_ = cfg.z_gain / (2.0 - cfg.z_gain) * cfg.meas_pos_std * cfg.meas_pos_std;
    // Class votes decay so that a track can change its mind, slowly.
    for (float& v : votes_)
      v *= 0.95f;
    if (!partial)
      votes_[det.label < kNumTrackClasses ? det.label : 0] += std::max(det.confidence, 0.1f);
  }

  if (!heading_misfit)
    misfit_run_ = 0;
  else if (!smallMisfit(det, cfg))  // a part fitted across the vehicle leaves the run as it is
  {
    misfit_run_ = agreesWithMisfits(det, cfg) ? misfit_run_ + 1 : 1;
    misfit_yaw_ = det.yaw;
  }
  max_travel_ = std::max(max_travel_, (filter_.position() - birth_position_).norm());
  if (sensor && have_birth_near_)
    near_travel_ = std::max(near_travel_, (nearCorner(det, *sensor) - birth_near_).norm());
  ++hits_;
  misses_ = 0;
  on_map_car_ = on_map_car_ && det.label == kClassCar && det.on_drivable_area;
  fewest_points_ = std::min(fewest_points_, det.num_points);
  on_map_truck_ = on_map_truck_ && isTruckOrBus(det.label) && det.on_drivable_area;
  const double length = std::max(det.dimensions.x(), det.dimensions.y());
  map_van_ = map_van_ && det.label == kClassTruck && det.on_drivable_area && length <= cfg.map_van_max_length &&
             std::fabs(length - first_length_) <= cfg.map_van_length_tolerance;
  // A truck or bus on the map only once it has moved: two parked cars seen as one 6-10 m box
  // are a truck by size, on the drivable area, and still.
  // A parked van: a truck's box of one steady length, still. Two parked cars seen as one box,
  // or a car merged with a tree, change their box's length as the view changes.
  const bool early = on_map_car_ || (map_van_ && isStill(cfg)) || movedOnMapAsTruck(cfg);
  const uint32_t needed = static_cast<uint32_t>(
      early && cfg.map_confirm_hits > 0 ? std::min(cfg.map_confirm_hits, cfg.confirm_hits) : cfg.confirm_hits);
  if (state_ == kTrackCoasting || (state_ == kTrackTentative && hits_ >= needed))
    state_ = kTrackConfirmed;
}

void Track::markMissed()
{
  ++misses_;
  if (state_ == kTrackConfirmed)
    state_ = kTrackCoasting;
}

bool Track::movedOnMapAsTruck(const TrackerConfig& cfg) const
{
  return on_map_truck_ && cfg.map_confirm_moving_travel > 0 &&
         std::max(max_travel_, near_travel_) >= cfg.map_confirm_moving_travel;
}

bool Track::expired(const TrackerConfig& cfg) const
{
  int limit = state_ == kTrackTentative ? cfg.tentative_max_misses : cfg.max_misses;
  if (state_ == kTrackTentative && cfg.map_tentative_max_misses > 0 && on_map_car_ && isStill(cfg))
    limit = std::max(limit, cfg.map_tentative_max_misses);
  if (state_ == kTrackTentative && cfg.map_moving_tentative_max_misses > 0 && on_map_truck_ &&
      (movedOnMapAsTruck(cfg) || !isStill(cfg)))
    limit = std::max(limit, cfg.map_moving_tentative_max_misses);
  if (state_ != kTrackTentative && cfg.still_max_misses > 0 && isStill(cfg))
    limit = std::max(limit, cfg.still_max_misses);
  return static_cast<int>(misses_) >= std::max(limit, 1);
}

uint8_t Track::label() const
{
  // The most voted known class, if it holds min_class_share of all votes.
  int best = 0;
  float total = votes_[0];
  for (int c = 1; c < kNumTrackClasses; ++c)
  {
    total += votes_[c];
    if (votes_[c] > 0 && (best == 0 || votes_[c] > votes_[best]))
      best = c;
  }
  if (best != 0 && votes_[best] < static_cast<float>(min_class_share_) * total)
    return kClassUnknown;
  return static_cast<uint8_t>(best);
}

TrackOutput Track::output(double stamp) const
{
  TrackOutput o;
  o.id = id_;
  o.label = label();
  if (o.label == kClassCyclist && max_travel_ < cyclist_min_travel_)
    o.label = kClassUnknown;  // a cyclist that has not moved yet (TrackerConfig::cyclist_min_travel)
  float total = 0;
  for (float v : votes_)
    total += v;
  o.label_confidence = total > 0 ? votes_[o.label] / total : 0.f;
  o.state = state_;
  o.center = Eigen::Vector3d(filter_.position().x(), filter_.position().y(), z_);
  o.dimensions = dims_;
  o.yaw = filter_.yaw();
  o.position_covariance.setZero();
  o.position_covariance.topLeftCorner<2, 2>() = filter_.positionCovariance();
  o.position_covariance(2, 2) = z_var_;  // the height is low-passed, not part of the KF
  const Eigen::Vector2d v = filter_.velocity();
  o.velocity = Eigen::Vector3d(v.x(), v.y(), 0.0);
  o.velocity_covariance.setZero();
  o.velocity_covariance.topLeftCorner<2, 2>() = filter_.velocityCovariance();
  o.velocity_covariance(2, 2) = 0.01;  // ground motion: vertical speed assumed ~0
  o.has_yaw_rate = filter_.hasYawRate();
  o.yaw_rate = filter_.yawRate();
  o.yaw_rate_variance = filter_.yawRateVariance();
  o.has_acceleration = filter_.hasAcceleration();
  const Eigen::Vector2d a = filter_.acceleration();
  o.acceleration = Eigen::Vector3d(a.x(), a.y(), 0.0);
  o.age = stamp - birth_stamp_;
  o.hits = hits_;
  o.consecutive_misses = misses_;
  return o;
}

}  // namespace lidar_tracking
