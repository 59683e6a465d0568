/**
 * @file tracking_motion_filter.cpp
 * @brief Static / CV / CA linear Kalman filters and the CTRV EKF (see motion_filter.h).
 */
#include "lidar_tracking/tracking/motion_filter.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace
{
int stateSize(MotionModel m)
{
  switch (m)
  {
    case MotionModel::Static: return 3;
    case MotionModel::ConstantVelocity: return 5;
    case MotionModel::ConstantAcceleration: return 7;
    case MotionModel::CTRV: return 5;
    case MotionModel::CTRA: return 6;
    case MotionModel::IMM: return 5;  // a MotionFilter is never IMM; TrackFilter handles it
  }
  return 5;
}

int yawIndexOf(MotionModel m)
{
  switch (m)
  {
    case MotionModel::Static: return 2;
    case MotionModel::ConstantVelocity: return 4;
    case MotionModel::ConstantAcceleration: return 6;
    case MotionModel::CTRV: return 3;
    case MotionModel::CTRA: return 3;
    case MotionModel::IMM: return 3;
  }
  return 4;
}
}  // namespace

double MotionFilter::wrapAngle(double a)
{
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0)
    a += 2.0 * M_PI;
  return a - M_PI;
}

double MotionFilter::nearestModuloPi(double measured, double reference)
{
  double d = wrapAngle(measured - reference);
  if (d > M_PI / 2)
    d -= M_PI;
  else if (d <= -M_PI / 2)
    d += M_PI;
  return wrapAngle(reference + d);
}

void MotionFilter::init(MotionModel model_in, const Eigen::Vector2d& position,
                        const Eigen::Matrix2d& position_cov, double yaw, double yaw_var,
                        const TrackerConfig& cfg)
{
  // IMM is composed of several MotionFilters (TrackFilter); alone it means its CTRV part.
  const MotionModel model = model_in == MotionModel::IMM ? MotionModel::CTRV : model_in;
  model_ = model;
  const int n = stateSize(model);
  yaw_index_ = yawIndexOf(model);
  x_ = Vec::Zero(n);
  P_ = Mat::Zero(n, n);
  x_.head<2>() = position;
  P_.topLeftCorner<2, 2>() = position_cov;
  x_(yaw_index_) = wrapAngle(yaw);
  P_(yaw_index_, yaw_index_) = yaw_var;
  const double sv2 = cfg.init_speed_std * cfg.init_speed_std;
  switch (model)
  {
    case MotionModel::Static: break;
    case MotionModel::ConstantVelocity: P_(2, 2) = P_(3, 3) = sv2; break;
    case MotionModel::ConstantAcceleration:
      P_(2, 2) = P_(3, 3) = sv2;
      P_(4, 4) = P_(5, 5) = cfg.init_accel_std * cfg.init_accel_std;
      break;
    case MotionModel::CTRV:
    case MotionModel::CTRA:
    case MotionModel::IMM:
      P_(2, 2) = sv2;
      P_(4, 4) = cfg.init_yaw_rate_std * cfg.init_yaw_rate_std;
      if (model == MotionModel::CTRA)
        P_(5, 5) = cfg.init_accel_std * cfg.init_accel_std;
      break;
  }
}

void MotionFilter::convert(MotionModel model_in, const TrackerConfig& cfg)
{
  const MotionModel model = model_in == MotionModel::IMM ? MotionModel::CTRV : model_in;
  if (model == model_)
    return;
  const Eigen::Vector2d p = position(), v = velocity();
  const Eigen::Matrix2d pc = positionCovariance(), vc = velocityCovariance();
  const double yaw_now = yaw(), yaw_var = yawVariance();
  init(model, p, pc, yaw_now, yaw_var, cfg);
  // Cross-covariances are dropped on purpose: a conservative restart of the new model.
  if (model == MotionModel::ConstantVelocity || model == MotionModel::ConstantAcceleration)
  {
    x_.segment<2>(2) = v;
    P_.block<2, 2>(2, 2) = vc + Eigen::Matrix2d::Identity() * 0.25;
  }
  else if (model == MotionModel::CTRV || model == MotionModel::CTRA)
  {
    const double speed = v.norm();
    if (speed > 1e-3)
    {
      // Keep the heading and carry the signed speed along it.
      const Eigen::Vector2d dir(std::cos(yaw_now), std::sin(yaw_now));
      x_(2) = v.dot(dir);
      P_(2, 2) = dir.dot(vc * dir) + 0.25;
    }
  }
}

void MotionFilter::predict(double dt, const TrackerConfig& cfg, double accel_scale)
{
  if (!(dt > 0))
    return;
  if (turning())
  {
    predictCtrv(dt, cfg, accel_scale);
    return;
  }
  const int n = static_cast<int>(x_.size());
  Mat F = Mat::Identity(n, n);
  Mat Q = Mat::Zero(n, n);
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const double yaw_q = cfg.yaw_walk_std * cfg.yaw_walk_std * dt;
  switch (model_)
  {
    case MotionModel::Static:
      Q(0, 0) = Q(1, 1) = cfg.static_walk_std * cfg.static_walk_std * dt;
      break;
    case MotionModel::ConstantVelocity:
    {
      F(0, 2) = F(1, 3) = dt;
      // Piecewise-constant white acceleration: G = [dt^2/2, dt] per axis.
      const double qa = cfg.accel_std * cfg.accel_std * accel_scale * accel_scale;
      for (int a = 0; a < 2; ++a)
      {
        Q(a, a) = qa * dt2 * dt2 / 4;
        Q(a, a + 2) = Q(a + 2, a) = qa * dt3 / 2;
        Q(a + 2, a + 2) = qa * dt2;
      }
      break;
    }
    case MotionModel::ConstantAcceleration:
    {
      F(0, 2) = F(1, 3) = dt;
      F(0, 4) = F(1, 5) = dt2 / 2;
      F(2, 4) = F(3, 5) = dt;
      // Piecewise-constant white jerk: G = [dt^3/6, dt^2/2, dt] per axis.
      const double qj = cfg.jerk_std * cfg.jerk_std;
      const double g[3] = {dt3 / 6, dt2 / 2, dt};
      for (int a = 0; a < 2; ++a)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            Q(a + 2 * r, a + 2 * c) = qj * g[r] * g[c];
      break;
    }
    case MotionModel::CTRV:
    case MotionModel::CTRA:
    case MotionModel::IMM: break;
  }
  Q(yaw_index_, yaw_index_) = yaw_q;
  x_ = F.lazyProduct(x_).eval();
  x_(yaw_index_) = wrapAngle(x_(yaw_index_));
  const Mat FP = F.lazyProduct(P_);
  P_ = FP.lazyProduct(F.transpose()) + Q;
  symmetrize();
}

void MotionFilter::predictCtrv(double dt, const TrackerConfig& cfg, double accel_scale)
{
  // CTRA: the position moves with the step's mean speed v + a dt / 2 (exact for a straight
  // line), the speed by a dt, and the acceleration decays with ctra_accel_time.
  const bool accel = model_ == MotionModel::CTRA;
  const int n = accel ? 6 : 5;
  const double a = accel ? x_(5) : 0.0;
  const double v = x_(2) + 0.5 * a * dt, psi = x_(3), w = x_(4);
  const double s0 = std::sin(psi), c0 = std::cos(psi);
  Mat F = Mat::Identity(n, n);
  if (std::abs(w) > 1e-4)
  {
    const double psi1 = psi + w * dt;
    const double s1 = std::sin(psi1), c1 = std::cos(psi1);
    x_(0) += v / w * (s1 - s0);
    x_(1) += v / w * (c0 - c1);
    F(0, 2) = (s1 - s0) / w;
    F(0, 3) = v / w * (c1 - c0);
    F(0, 4) = v * dt * c1 / w - v * (s1 - s0) / (w * w);
    F(1, 2) = (c0 - c1) / w;
    F(1, 3) = v / w * (s1 - s0);
    F(1, 4) = v * dt * s1 / w - v * (c0 - c1) / (w * w);
  }
  else
  {
    // Straight-line limit; the yaw-rate column keeps its first-order term so the filter can
    // still learn a turn that starts from zero yaw rate.
    x_(0) += v * c0 * dt;
    x_(1) += v * s0 * dt;
    F(0, 2) = c0 * dt;
    F(1, 2) = s0 * dt;
    F(0, 3) = -v * s0 * dt;
    F(1, 3) = v * c0 * dt;
    F(0, 4) = -0.5 * v * dt * dt * s0;
    F(1, 4) = 0.5 * v * dt * dt * c0;
  }
  x_(3) = wrapAngle(psi + w * dt);
  F(3, 4) = dt;
  if (accel)
  {
    // d(position)/da = d(position)/dv * dt / 2 (v above is the step's mean speed).
    F(0, 5) = 0.5 * dt * F(0, 2);
    F(1, 5) = 0.5 * dt * F(1, 2);
    const double decay = cfg.ctra_accel_time > 0 ? std::exp(-dt / cfg.ctra_accel_time) : 1.0;
    x_(2) += a * dt;
    F(2, 5) = dt;
    x_(5) = a * decay;
    F(5, 5) = decay;
  }

  // Longitudinal acceleration and yaw acceleration noise, mapped through their effect on the
  // state over one step.
  // CTRA adds a white jerk on the acceleration.
  Eigen::Matrix<double, 6, 3> G = Eigen::Matrix<double, 6, 3>::Zero();
  G(0, 0) = 0.5 * dt * dt * c0;
  G(1, 0) = 0.5 * dt * dt * s0;
  G(2, 0) = dt;
  G(3, 1) = 0.5 * dt * dt;
  G(4, 1) = dt;
  G(0, 2) = dt * dt * dt / 6.0 * c0;
  G(1, 2) = dt * dt * dt / 6.0 * s0;
  G(2, 2) = 0.5 * dt * dt;
  G(5, 2) = dt;
  const double accel_std = cfg.accel_std * accel_scale, jerk_std = accel ? cfg.ctra_jerk_std * accel_scale : 0.0;
  const Eigen::Vector3d q(accel_std * accel_std, cfg.yaw_accel_std * cfg.yaw_accel_std, jerk_std * jerk_std);
  Mat Q = (G.topRows(n) * q.asDiagonal() * G.topRows(n).transpose()).eval();
  // A small heading walk covers the detector's heading that is not exactly the motion direction.
  Q(3, 3) += 0.01 * cfg.yaw_walk_std * cfg.yaw_walk_std * dt;
  const Mat FP = F.lazyProduct(P_);
  P_ = FP.lazyProduct(F.transpose()) + Q;
  symmetrize();
}

Eigen::Matrix2d MotionFilter::innovationCovariance(const Eigen::Matrix2d& R) const
{
  return P_.topLeftCorner<2, 2>() + R;
}

double MotionFilter::update(const Eigen::Vector2d& position, const Eigen::Matrix2d& R,
                            bool use_yaw, double yaw, double yaw_var, bool hold_acceleration)
{
  // Position-only likelihood: comparable between models whatever their heading handling.
  const Eigen::Matrix2d S_pos = P_.topLeftCorner<2, 2>() + R;
  const Eigen::Vector2d nu = position - x_.head<2>();
  const double log_lik = -0.5 * nu.dot(S_pos.inverse() * nu) -
                         0.5 * std::log(std::max(S_pos.determinant(), 1e-300)) -
                         std::log(2.0 * M_PI);

  const int n = static_cast<int>(x_.size());
  const int m = use_yaw ? 3 : 2;
  using MeasVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
  using MeasMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
  using Gain = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 3>;

  MeasVec innov(m);
  innov.head<2>() = position - x_.head<2>();
  MeasMat S(m, m);
  S.setZero();
  S.topLeftCorner<2, 2>() = R;
  // P H^T: H only selects x, y (and yaw), so P H^T is a column selection of P.
  Gain PHt(n, m);
  PHt.col(0) = P_.col(0);
  PHt.col(1) = P_.col(1);
  if (use_yaw)
  {
    innov(2) = wrapAngle(nearestModuloPi(yaw, x_(yaw_index_)) - x_(yaw_index_));
    S(2, 2) = yaw_var;
    PHt.col(2) = P_.col(yaw_index_);
  }
  // S = H P H^T + R
  for (int r = 0; r < m; ++r)
  {
    const int ir = r < 2 ? r : yaw_index_;
    for (int c = 0; c < m; ++c)
      S(r, c) += PHt(ir, c);
  }
  // Closed-form fixed-size inverse: the dynamic-size LU path costs more than the whole update.
  MeasMat S_inv(m, m);
  if (m == 2)
    S_inv = Eigen::Matrix2d(S).inverse();
  else
    S_inv = Eigen::Matrix3d(S).inverse();
  Gain K = PHt.lazyProduct(S_inv);
  // A sub-optimal gain (the acceleration's row zeroed): the Joseph form below stays exact.
  if (hold_acceleration && model_ == MotionModel::CTRA)
    K.row(5).setZero();
  x_ += K.lazyProduct(innov);
  x_(yaw_index_) = wrapAngle(x_(yaw_index_));
  // Joseph form keeps P positive definite despite rounding: P = (I-KH) P (I-KH)^T + K R K^T.
  Mat IKH = Mat::Identity(n, n);
  for (int c = 0; c < m; ++c)
    IKH.col(c < 2 ? c : yaw_index_) -= K.col(c);
  MeasMat Rm = MeasMat::Zero(m, m);
  Rm.topLeftCorner<2, 2>() = R;
  if (use_yaw)
    Rm(2, 2) = yaw_var;
  const Mat IKHP = IKH.lazyProduct(P_);
  P_ = IKHP.lazyProduct(IKH.transpose()) + K.lazyProduct(Rm).lazyProduct(K.transpose());
  symmetrize();
  return log_lik;
}

void MotionFilter::setState(const Vec& x, const Mat& P)
{
  x_ = x;
  x_(yaw_index_) = wrapAngle(x_(yaw_index_));
  P_ = P;
  symmetrize();
}

void MotionFilter::shiftPosition(const Eigen::Vector2d& delta) { x_.head<2>() += delta; }

void MotionFilter::limitYawRate(double max_curvature)
{
  if (!turning() || !(max_curvature > 0))
    return;
  const double limit = max_curvature * std::abs(x_(2));
  x_(4) = std::clamp(x_(4), -limit, limit);
}

void MotionFilter::zeroAcceleration()
{
  if (model_ != MotionModel::CTRA)
    return;
  x_(5) = 0.0;
  const double var = P_(5, 5);
  P_.row(5).setZero();
  P_.col(5).setZero();
  P_(5, 5) = var;
}

bool MotionFilter::resolveHeading(const TrackerConfig& cfg)
{
  if (model_ == MotionModel::Static)
    return false;
  if (turning())
  {
    const double sigma = std::sqrt(std::max(P_(2, 2), 0.0));
    if (x_(2) >= -std::max(cfg.heading_flip_min_speed, 3.0 * sigma))
      return false;
    flipHeading();
    return true;
  }
  const Eigen::Vector2d v = velocity();
  const double speed = v.norm();
  if (speed < cfg.heading_flip_min_speed)
    return false;
  const Eigen::Vector2d dir = v / speed;
  const double sigma = std::sqrt(std::max(dir.dot(velocityCovariance() * dir), 0.0));
  if (speed < 3.0 * sigma)
    return false;
  const double heading = x_(yaw_index_);
  if (std::cos(std::atan2(v.y(), v.x()) - heading) >= 0)
    return false;
  // Adding a constant leaves the covariance unchanged.
  x_(yaw_index_) = wrapAngle(heading + M_PI);
  return true;
}

void MotionFilter::flipHeading()
{
  if (turning())
  {
    // v -> -v, yaw -> yaw + pi describes the same motion; the Jacobian diag(1,1,-1,1,1) only
    // flips the sign of v's cross-covariances (CTRA: and of a's).
    x_(2) = -x_(2);
    x_(3) = wrapAngle(x_(3) + M_PI);
    P_.row(2) *= -1.0;
    P_.col(2) *= -1.0;
    if (model_ == MotionModel::CTRA)
    {
      x_(5) = -x_(5);
      P_.row(5) *= -1.0;
      P_.col(5) *= -1.0;
    }
    return;
  }
  x_(yaw_index_) = wrapAngle(x_(yaw_index_) + M_PI);
}

Eigen::Vector2d MotionFilter::velocity() const
{
  switch (model_)
  {
    case MotionModel::Static: return Eigen::Vector2d::Zero();
    case MotionModel::CTRV:
    case MotionModel::CTRA:
    case MotionModel::IMM: return x_(2) * Eigen::Vector2d(std::cos(x_(3)), std::sin(x_(3)));
    default: return x_.segment<2>(2);
  }
}

Eigen::Matrix2d MotionFilter::velocityCovariance() const
{
  switch (model_)
  {
    case MotionModel::Static:
      return Eigen::Matrix2d::Zero();
    case MotionModel::CTRV:
    case MotionModel::CTRA:
    case MotionModel::IMM:
    {
      // First-order propagation of (v, yaw) to (vx, vy).
      const double c = std::cos(x_(3)), s = std::sin(x_(3)), v = x_(2);
      Eigen::Matrix2d J;
      J << c, -v * s, s, v * c;
      return J * P_.block<2, 2>(2, 2) * J.transpose();
    }
    default: return P_.block<2, 2>(2, 2);
  }
}

double MotionFilter::yawRate() const { return turning() ? x_(4) : 0.0; }
double MotionFilter::yawRateVariance() const { return turning() ? P_(4, 4) : 0.0; }

Eigen::Vector2d MotionFilter::acceleration() const
{
  if (model_ == MotionModel::CTRA)
    return x_(5) * Eigen::Vector2d(std::cos(x_(3)), std::sin(x_(3)));
  return model_ == MotionModel::ConstantAcceleration ? Eigen::Vector2d(x_.segment<2>(4))
                                                     : Eigen::Vector2d::Zero();
}

void MotionFilter::symmetrize() { P_ = 0.5 * (P_ + P_.transpose()).eval(); }

}  // namespace lidar_tracking
