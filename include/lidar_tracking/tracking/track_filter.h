/**
 * @file track_filter.h
 * @brief A track's motion estimator: one MotionFilter, or an interacting multiple model (IMM)
 *        of a Static and a moving (CTRA, or CTRV) filter.
 */
#pragma once

#include "lidar_tracking/tracking/motion_filter.h"

#include <array>

namespace lidar_tracking
{
/**
 * @brief Single-model filter or IMM {Static, CTRV}, behind one interface.
 *
 * Why an IMM: a moving-object model at rest turns centre noise into a speed of ~0.15 m/s RMS
 * (spikes of 0.4 m/s) with 0.15 m noise, while a parked car must read < 0.2 m/s. The IMM lets
 * the Static model take over for still objects (its velocity is exactly zero) and the CTRV
 * model for moving ones, with model probabilities from the position innovations' likelihoods.
 *
 * IMM details: model switching is a Markov chain with mean sojourn time imm_switch_time, so
 * the switch probability per step is 1 - exp(-dt / imm_switch_time), the moving -> static one
 * further scaled by exp(-v^2 / (2 imm_stop_speed^2)) since only a slow object can stop. Mixing is one-sided: the
 * Static filter is re-started each step from the mixture of both estimates (CTRV's [x y yaw],
 * headings mixed as angles, the Static heading modulo pi since it is a box heading), while the
 * CTRV filter keeps its own state: mixing the Static hypothesis' zero velocity into CTRV made
 * a single outlier near the Static prediction collapse a 10 m/s track (seen in the tests).
 * The per-update log-likelihood ratio is capped (imm_max_log_likelihood_ratio) for the same
 * reason. Outputs are the probability-weighted moments (velocity = p(CTRV) * CTRV velocity);
 * heading and its variance are CTRV's, which knows the direction of travel.
 */
class TrackFilter
{
public:
  /// @brief Starts the estimator, see MotionFilter::init().
  void init(MotionModel model, const Eigen::Vector2d& position, const Eigen::Matrix2d& position_cov,
            double yaw, double yaw_var, const TrackerConfig& cfg);
  /// @brief Switches the model at run time, carrying the estimate over.
  void setModel(MotionModel model, const TrackerConfig& cfg);

  /// @brief Predicts by dt; @p accel_scale multiplies every moving filter's accel_std.
  void predict(double dt, const TrackerConfig& cfg, double accel_scale = 1.0);
  Eigen::Matrix2d innovationCovariance(const Eigen::Matrix2d& R) const;
  void update(const Eigen::Vector2d& position, const Eigen::Matrix2d& R, bool use_yaw, double yaw,
              double yaw_var, bool hold_acceleration = false);
  void shiftPosition(const Eigen::Vector2d& delta);
  /// @brief MotionFilter::zeroAcceleration() of every moving filter.
  void zeroAcceleration();
  /// @brief MotionFilter::limitYawRate() of every moving filter.
  void limitYawRate(double max_curvature);
  bool resolveHeading(const TrackerConfig& cfg);

  MotionModel model() const { return model_; }
  bool isImm() const { return model_ == MotionModel::IMM; }
  /// @brief Probability of the Static model (IMM only; 0 otherwise).
  double staticProbability() const { return isImm() ? mu_[0] : 0.0; }
  /// @brief Probability of the agile CTRV filter within the moving hypothesis (0 without one).
  double agileProbability() const { return agile_ ? nu_[1] : 0.0; }

  Eigen::Vector2d position() const;
  Eigen::Matrix2d positionCovariance() const;
  double yaw() const { return main().yaw(); }
  double yawVariance() const { return main().yawVariance(); }
  Eigen::Vector2d velocity() const;
  Eigen::Matrix2d velocityCovariance() const;
  bool hasYawRate() const { return main().hasYawRate(); }
  double yawRate() const;
  double yawRateVariance() const;
  bool hasAcceleration() const { return main().hasAcceleration(); }
  Eigen::Vector2d acceleration() const { return main().acceleration(); }

private:
  /// The filter that carries heading and motion: CTRV for the IMM (the more probable of the
  /// smooth and the agile one), the only one otherwise.
  const MotionFilter& main() const { return isImm() ? f_[agile_ && nu_[1] > nu_[0] ? 2 : 1] : f_[0]; }
  /// @p f on every filter with a velocity: the moving pair of the IMM (the agile one kept in
  /// step even when off), or the only filter.
  template <class F>
  void forEachMoving(F&& f);
  void mix(double dt, const TrackerConfig& cfg);
  void mixMoving(double dt, const TrackerConfig& cfg);
  /// The agile filter as a copy of the CTRV one (when imm_agile_accel_scale > 1), even odds.
  void startAgile(const TrackerConfig& cfg);
  /// Moments of the moving hypothesis (the CTRV filter, or the mixture of the smooth and the
  /// agile one).
  Eigen::Vector2d movingPosition() const;
  Eigen::Vector2d movingVelocity() const;
  Eigen::Matrix2d movingVelocityCovariance() const;
  double movingYawRate() const;
  double movingYawRateVariance() const;
  double movingSpeed() const;

  MotionModel model_ = MotionModel::CTRV;
  /// IMM: [0] Static, [1] CTRV, [2] agile CTRV (when imm_agile_accel_scale > 1 at init);
  /// single model: [0]
  std::array<MotionFilter, 3> f_;
  std::array<double, 2> mu_{{1.0, 0.0}};
  bool agile_ = false;
  std::array<double, 2> nu_{{1.0, 0.0}};  ///< smooth / agile CTRV within the moving hypothesis
  double cfg_log_lr_cap_ = 3.0;  ///< imm_max_log_likelihood_ratio of the last predict()
};

}  // namespace lidar_tracking
