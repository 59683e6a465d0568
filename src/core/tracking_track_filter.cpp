/**
 * @file tracking_track_filter.cpp
 * @brief Single-model pass-through and the Static + CTRA/CTRV IMM (see track_filter.h).
 */
#include "lidar_tracking/tracking/track_filter.h"

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace
{
using Vec = MotionFilter::Vec;
using Mat = MotionFilter::Mat;

/// Index of CTRV state entries that the Static state [x y yaw] shares.
constexpr int kCtrvOfStatic[3] = {0, 1, 3};

/// The IMM's moving model: CTRV, or CTRA with imm_accel_state.
MotionModel movingModel(const TrackerConfig& cfg)
{
  return cfg.imm_accel_state ? MotionModel::CTRA : MotionModel::CTRV;
}

/// CTRV (or CTRA) -> Static coordinates; heading modulo pi nearest the Static heading.
void ctrvToStatic(const MotionFilter& c, double ref_yaw, Vec& x, Mat& P)
{
  x = Vec::Zero(3);
  P = Mat::Zero(3, 3);
  for (int r = 0; r < 3; ++r)
  {
    x(r) = c.state()(kCtrvOfStatic[r]);
    for (int k = 0; k < 3; ++k)
      P(r, k) = c.covariance()(kCtrvOfStatic[r], kCtrvOfStatic[k]);
  }
  x(2) = MotionFilter::nearestModuloPi(x(2), ref_yaw);
}
}  // namespace

void TrackFilter::init(MotionModel model, const Eigen::Vector2d& position,
                       const Eigen::Matrix2d& position_cov, double yaw, double yaw_var,
                       const TrackerConfig& cfg)
{
  model_ = model;
  if (isImm())
  {
    f_[0].init(MotionModel::Static, position, position_cov, yaw, yaw_var, cfg);
    f_[1].init(movingModel(cfg), position, position_cov, yaw, yaw_var, cfg);
    mu_ = {cfg.imm_initial_static_prob, 1.0 - cfg.imm_initial_static_prob};
    startAgile(cfg);
  }
  else
  {
    f_[0].init(model, position, position_cov, yaw, yaw_var, cfg);
    mu_ = {1.0, 0.0};
  }
}

void TrackFilter::startAgile(const TrackerConfig& cfg)
{
  agile_ = cfg.imm_agile_accel_scale > 1.0;
  f_[2] = f_[1];
  nu_ = agile_ ? std::array<double, 2>{{0.5, 0.5}} : std::array<double, 2>{{1.0, 0.0}};
}

void TrackFilter::setModel(MotionModel model, const TrackerConfig& cfg)
{
  if (model == model_)
    return;
  if (isImm())
  {
    // Keep the motion filter, converted to the new single model.
    f_[0] = main();
    f_[0].convert(model, cfg);
    mu_ = {1.0, 0.0};
    agile_ = false;
    nu_ = {1.0, 0.0};
  }
  else if (model == MotionModel::IMM)
  {
    MotionFilter moving = f_[0];
    moving.convert(movingModel(cfg), cfg);
    f_[0].init(MotionModel::Static, moving.position(), moving.positionCovariance(), moving.yaw(),
               moving.yawVariance(), cfg);
    f_[1] = moving;
    mu_ = {0.5, 0.5};
    startAgile(cfg);
  }
  else
  {
    f_[0].convert(model, cfg);
  }
  model_ = model;
}

void TrackFilter::mix(double dt, const TrackerConfig& cfg)
{
  // Markov switching over dt: p(i -> j != i) = 1 - exp(-dt / T). An object can only stop
  // from a low speed, so the moving -> static probability fades with CTRV's speed; otherwise a
  // single outlier near the Static prediction (one sweep behind a fast car) makes the Static
  // hypothesis win and the reported speed dip.
  const double p_switch = 1.0 - std::exp(-dt / std::max(cfg.imm_switch_time, 1e-3));
  const double v_ratio = movingSpeed() / std::max(cfg.imm_stop_speed, 1e-3);
  const double p_stop = p_switch * std::exp(-0.5 * v_ratio * v_ratio);
  const double c_static = (1 - p_switch) * mu_[0] + p_stop * mu_[1];
  const double c_ctrv = 1.0 - c_static;

  // Only the Static hypothesis is re-mixed (re-started from CTRV's estimate). CTRV keeps its
  // own state: mixing the Static state's zero velocity into it after one outlier that happens
  // to sit near the Static prediction collapses a 10 m/s track to a few m/s (seen in tests).
  const double w_static = c_static > 1e-12 ? (1 - p_switch) * mu_[0] / c_static : 1.0;
  const double w[2] = {w_static, 1.0 - w_static};
  Vec from_ctrv;
  Mat P_from_ctrv;
  ctrvToStatic(main(), f_[0].yaw(), from_ctrv, P_from_ctrv);
  // Fixed-size copies: the Static state is [x y yaw]; headings are averaged as offsets from
  // the Static heading.
  const double ref = f_[0].yaw();
  Eigen::Vector3d xs[2] = {Eigen::Vector3d(f_[0].state()), Eigen::Vector3d(from_ctrv)};
  const Eigen::Matrix3d Ps[2] = {Eigen::Matrix3d(f_[0].covariance()), Eigen::Matrix3d(P_from_ctrv)};
  for (Eigen::Vector3d& x : xs)
    x(2) = MotionFilter::wrapAngle(x(2) - ref);
  Eigen::Vector3d mean = w[0] * xs[0] + w[1] * xs[1];
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 2; ++i)
  {
    const Eigen::Vector3d d = xs[i] - mean;
    P += w[i] * (Ps[i] + d * d.transpose());
  }
  mean(2) += ref;
  f_[0].setState(Vec(mean), Mat(P));
  mu_ = {c_static, c_ctrv};
}

void TrackFilter::mixMoving(double dt, const TrackerConfig& cfg)
{
  // Standard IMM mixing of the smooth and the agile CTRV filter (same state layout): each
  // starts the step from the mixture of both, weighted by the chance that it was the other.
  const double p = 1.0 - std::exp(-dt / std::max(cfg.imm_agile_switch_time, 1e-3));
  const double c[2] = {(1 - p) * nu_[0] + p * nu_[1], p * nu_[0] + (1 - p) * nu_[1]};
  const Vec xs[2] = {f_[1].state(), f_[2].state()};
  const Mat Ps[2] = {f_[1].covariance(), f_[2].covariance()};
  const int yi = f_[1].yawIndex();
  for (int j = 0; j < 2; ++j)
  {
    const double w0 = (j == 0 ? 1 - p : p) * nu_[0] / std::max(c[j], 1e-12);
    const double w[2] = {w0, 1.0 - w0};
    // Headings as offsets from the receiving filter's own.
    const double ref = xs[j](yi);
    Vec d[2] = {xs[0], xs[1]};
    for (Vec& x : d)
      x(yi) = MotionFilter::wrapAngle(x(yi) - ref);
    const Vec mean = w[0] * d[0] + w[1] * d[1];
    Mat P = Mat::Zero(xs[j].size(), xs[j].size());
    for (int i = 0; i < 2; ++i)
    {
      const Vec e = d[i] - mean;
      P += w[i] * (Ps[i] + e * e.transpose());
    }
    Vec x = mean;
    x(yi) += ref;
    f_[1 + j].setState(x, P);
  }
  nu_ = {c[0], c[1]};
}

void TrackFilter::predict(double dt, const TrackerConfig& cfg, double accel_scale)
{
  if (!(dt > 0))
    return;
  cfg_log_lr_cap_ = cfg.imm_max_log_likelihood_ratio;
  if (isImm())
  {
    const MotionModel moving = movingModel(cfg);
    if (f_[1].model() != moving)  // imm_accel_state reconfigured
    {
      f_[1].convert(moving, cfg);
      f_[2].convert(moving, cfg);
    }
    mix(dt, cfg);
    if (agile_)
      mixMoving(dt, cfg);
  }
  f_[0].predict(dt, cfg, accel_scale);
  if (isImm())
  {
    f_[1].predict(dt, cfg, accel_scale);
    if (agile_)
      f_[2].predict(dt, cfg, accel_scale * std::max(cfg.imm_agile_accel_scale, 1.0));
  }
}

void TrackFilter::update(const Eigen::Vector2d& position, const Eigen::Matrix2d& R, bool use_yaw,
                         double yaw, double yaw_var, bool hold_acceleration)
{
  if (!isImm())
  {
    f_[0].update(position, R, use_yaw, yaw, yaw_var, hold_acceleration);
    return;
  }
  const double l0 = f_[0].update(position, R, use_yaw, yaw, yaw_var);
  double l1 = f_[1].update(position, R, use_yaw, yaw, yaw_var, hold_acceleration);
  if (agile_)
  {
    // The moving hypothesis' likelihood is the mixture's; within it, Bayes on the two filters.
    const double l2 = f_[2].update(position, R, use_yaw, yaw, yaw_var, hold_acceleration);
    const double m = std::max(l1, l2);
    const double a1 = nu_[0] * std::exp(l1 - m), a2 = nu_[1] * std::exp(l2 - m);
    const double q1 = std::clamp(a1 / (a1 + a2), 1e-3, 1.0 - 1e-3);
    nu_ = {q1, 1.0 - q1};
    l1 = m + std::log(a1 + a2);
  }
  // Bayes with the log-likelihood ratio, capped so that one outlier cannot flip the model.
  const double cap = std::max(cfg_log_lr_cap_, 0.0);
  const double lr = std::clamp(l0 - l1, -cap, cap);
  const double a = mu_[0] * std::exp(lr), b = mu_[1];
  // A floor keeps either model able to come back.
  const double p0 = std::clamp(a / (a + b), 1e-4, 1.0 - 1e-4);
  mu_ = {p0, 1.0 - p0};
}

Eigen::Matrix2d TrackFilter::innovationCovariance(const Eigen::Matrix2d& R) const
{
  return positionCovariance() + R;
}

void TrackFilter::shiftPosition(const Eigen::Vector2d& delta)
{
  f_[0].shiftPosition(delta);
  if (isImm())
  {
    f_[1].shiftPosition(delta);
    f_[2].shiftPosition(delta);
  }
}

template <class F>
void TrackFilter::forEachMoving(F&& f)
{
  if (!isImm())
  {
    f(f_[0]);
    return;
  }
  f(f_[1]);
  f(f_[2]);
}

void TrackFilter::limitYawRate(double max_curvature)
{
  forEachMoving([&](MotionFilter& m) { m.limitYawRate(max_curvature); });
}

void TrackFilter::zeroAcceleration()
{
  forEachMoving([](MotionFilter& m) { m.zeroAcceleration(); });
}

bool TrackFilter::resolveHeading(const TrackerConfig& cfg)
{
  // Only the moving model has a direction of travel; the Static heading stays a box heading.
  // The smooth and the agile filter turn together, so that their mixing stays meaningful.
  if (!isImm())
    return f_[0].resolveHeading(cfg);
  if (!agile_)
    return f_[1].resolveHeading(cfg);
  const int lead = nu_[1] > nu_[0] ? 2 : 1;
  if (!f_[lead].resolveHeading(cfg))
    return false;
  f_[3 - lead].flipHeading();
  return true;
}

Eigen::Vector2d TrackFilter::movingPosition() const
{
  return agile_ ? Eigen::Vector2d(nu_[0] * f_[1].position() + nu_[1] * f_[2].position()) : f_[1].position();
}

Eigen::Vector2d TrackFilter::movingVelocity() const
{
  return agile_ ? Eigen::Vector2d(nu_[0] * f_[1].velocity() + nu_[1] * f_[2].velocity()) : f_[1].velocity();
}

Eigen::Matrix2d TrackFilter::movingVelocityCovariance() const
{
  if (!agile_)
    return f_[1].velocityCovariance();
  const Eigen::Vector2d v = movingVelocity();
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (int j = 0; j < 2; ++j)
  {
    const Eigen::Vector2d d = f_[1 + j].velocity() - v;
    C += nu_[j] * (f_[1 + j].velocityCovariance() + d * d.transpose());
  }
  return C;
}

double TrackFilter::movingYawRate() const
{
  return agile_ ? nu_[0] * f_[1].yawRate() + nu_[1] * f_[2].yawRate() : f_[1].yawRate();
}

double TrackFilter::movingYawRateVariance() const
{
  if (!agile_)
    return f_[1].yawRateVariance();
  const double w = movingYawRate();
  double var = 0.0;
  for (int j = 0; j < 2; ++j)
  {
    const double d = f_[1 + j].yawRate() - w;
    var += nu_[j] * (f_[1 + j].yawRateVariance() + d * d);
  }
  return var;
}

double TrackFilter::movingSpeed() const
{
  return agile_ ? nu_[0] * f_[1].state()(2) + nu_[1] * f_[2].state()(2) : f_[1].state()(2);
}

Eigen::Vector2d TrackFilter::position() const
{
  if (!isImm())
    return f_[0].position();
  return mu_[0] * f_[0].position() + mu_[1] * movingPosition();
}

Eigen::Matrix2d TrackFilter::positionCovariance() const
{
  if (!isImm())
    return f_[0].positionCovariance();
  const Eigen::Vector2d p = position();
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  const auto add = [&](double w, const MotionFilter& f) {
    const Eigen::Vector2d d = f.position() - p;
    P += w * (f.positionCovariance() + d * d.transpose());
  };
  add(mu_[0], f_[0]);
  if (agile_)
  {
    add(mu_[1] * nu_[0], f_[1]);
    add(mu_[1] * nu_[1], f_[2]);
  }
  else
    add(mu_[1], f_[1]);
  return P;
}

Eigen::Vector2d TrackFilter::velocity() const
{
  if (!isImm())
    return f_[0].velocity();
  return mu_[1] * movingVelocity();  // the Static model's velocity is zero
}

Eigen::Matrix2d TrackFilter::velocityCovariance() const
{
  if (!isImm())
    return f_[0].velocityCovariance();
  const Eigen::Vector2d v = velocity(), vc = movingVelocity();
  return mu_[1] * (movingVelocityCovariance() + (vc - v) * (vc - v).transpose()) + mu_[0] * v * v.transpose();
}

double TrackFilter::yawRate() const
{
  return isImm() ? mu_[1] * movingYawRate() : f_[0].yawRate();
}

double TrackFilter::yawRateVariance() const
{
  if (!isImm())
    return f_[0].yawRateVariance();
  const double w = yawRate(), wc = movingYawRate();
  return mu_[1] * (movingYawRateVariance() + (wc - w) * (wc - w)) + mu_[0] * w * w;
}
}  // namespace lidar_tracking
