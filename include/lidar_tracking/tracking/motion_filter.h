/**
 * @file motion_filter.h
 * @brief One Kalman-filter framework for the four motion models (Static, CV, CA: linear KF;
 *        CTRV: EKF) of a track's ground-plane (BEV) state in the fixed frame.
 */
#pragma once

#include "lidar_tracking/tracking/tracking_types.h"

#include <Eigen/Core>

namespace lidar_tracking
{
/**
 * @brief Kalman filter of one track's BEV motion: position, heading and what the model adds.
 *
 * State layouts (position is always [0, 1], so the position measurement matrix is the same for
 * every model; the heading index is yawIndex()):
 *  - Static:               [x y yaw]
 *  - ConstantVelocity:     [x y vx vy yaw]
 *  - ConstantAcceleration: [x y vx vy ax ay yaw]
 *  - CTRV:                 [x y v yaw yaw_rate]   (v signed along yaw)
 *  - CTRA:                 [x y v yaw yaw_rate a] (a: dv/dt, along yaw like v)
 *
 * The measurement is always linear (x, y and optionally yaw), only the CTRV prediction is
 * non-linear (EKF with the analytic Jacobian, with the straight-line limit for |yaw_rate|
 * ~ 0). Matrices have a fixed maximum size so nothing is heap-allocated per update.
 * Noise parameters are read from the TrackerConfig passed to each call, so a live reconfigure
 * takes effect immediately.
 */
class MotionFilter
{
public:
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 7, 1>;
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 7>;

  /// @brief Starts a filter at a measured position / heading, velocity zero with init_speed_std.
  void init(MotionModel model, const Eigen::Vector2d& position, const Eigen::Matrix2d& position_cov,
            double yaw, double yaw_var, const TrackerConfig& cfg);

  /// @brief Re-creates the filter with another model, carrying over position, heading,
  ///        velocity and their covariances (live reconfigure of the model).
  void convert(MotionModel model, const TrackerConfig& cfg);

  /// @brief Propagates the state by dt seconds (dt <= 0 does nothing); @p accel_scale
  ///        multiplies cfg.accel_std (a manoeuvring or agile filter).
  void predict(double dt, const TrackerConfig& cfg, double accel_scale = 1.0);

  /// @brief Covariance of the predicted position measurement, H P H^T + R.
  Eigen::Matrix2d innovationCovariance(const Eigen::Matrix2d& R) const;

  /**
   * @brief Measurement update with a position and, when use_yaw, a heading that is only known
   *        modulo pi (the candidate nearest the current heading is used).
   *        With @p hold_acceleration a CTRA filter's acceleration takes no gain (a partial
   *        view's centre is biased: its steps are no sign of braking).
   * @return log-likelihood of the position innovation (for model probabilities of an IMM)
   */
  double update(const Eigen::Vector2d& position, const Eigen::Matrix2d& R, bool use_yaw,
              double yaw, double yaw_var, bool hold_acceleration = false);

  /// @brief Overwrites state and covariance (IMM mixing); sizes must match the model.
  void setState(const Vec& x, const Mat& P);

  /// @brief Moves the position without touching velocity or covariance (re-anchoring).
  void shiftPosition(const Eigen::Vector2d& delta);

  /// @brief CTRA: the acceleration to zero, its variance kept and its correlations dropped
  ///        (a missed sweep; other models: nothing).
  void zeroAcceleration();

  /// @brief CTRV / CTRA: the yaw rate clamped to max_curvature times the speed (a vehicle turns
  ///        only as it moves); its covariance is kept. Other models: nothing.
  void limitYawRate(double max_curvature);

  /**
   * @brief Turns the heading by pi when the object clearly moves against it (speed above
   *        cfg.heading_flip_min_speed and 3 sigma). Returns true when it flipped.
   */
  bool resolveHeading(const TrackerConfig& cfg);

  /// @brief The same motion with the heading turned by pi (CTRV: v -> -v; others: heading only).
  void flipHeading();

  MotionModel model() const { return model_; }
  int yawIndex() const { return yaw_index_; }
  const Vec& state() const { return x_; }
  const Mat& covariance() const { return P_; }

  Eigen::Vector2d position() const { return x_.head<2>(); }
  Eigen::Matrix2d positionCovariance() const { return P_.topLeftCorner<2, 2>(); }
  double yaw() const { return x_(yaw_index_); }
  double yawVariance() const { return P_(yaw_index_, yaw_index_); }
  Eigen::Vector2d velocity() const;
  Eigen::Matrix2d velocityCovariance() const;
  bool hasYawRate() const { return turning(); }
  double yawRate() const;
  double yawRateVariance() const;
  bool hasAcceleration() const
  {
    return model_ == MotionModel::ConstantAcceleration || model_ == MotionModel::CTRA;
  }
  Eigen::Vector2d acceleration() const;

  /// @brief Wraps an angle to (-pi, pi].
  static double wrapAngle(double a);
  /// @brief The angle among measured + k*pi nearest to reference, wrapped to (-pi, pi].
  static double nearestModuloPi(double measured, double reference);

private:
  /// CTRV or CTRA: the speed along the heading, a yaw rate, the EKF prediction.
  bool turning() const { return model_ == MotionModel::CTRV || model_ == MotionModel::CTRA; }
  void predictCtrv(double dt, const TrackerConfig& cfg, double accel_scale);
  void symmetrize();

  MotionModel model_ = MotionModel::ConstantVelocity;
  int yaw_index_ = 4;
  Vec x_;
  Mat P_;
};

}  // namespace lidar_tracking
