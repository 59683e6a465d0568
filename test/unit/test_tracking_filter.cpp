/**
 * @file test_tracking_filter.cpp
 * @brief Convergence of every motion model on noiseless and noisy synthetic motion, and the
 *        model-vs-trajectory error table that picked the default model (printed).
 */
#include "lidar_tracking/tracking/track_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using lidar_tracking::MotionFilter;
using lidar_tracking::MotionModel;
using lidar_tracking::TrackFilter;
using lidar_tracking::TrackerConfig;

namespace
{
struct Truth
{
  Eigen::Vector2d p, v;
  double yaw, yaw_rate;
};

enum class Motion { Still, Straight, Accelerating, Circle };

/// Ground truth at t (s) for the four synthetic motions (10 Hz sweeps, 15 s).
Truth truthAt(Motion m, double t)
{
  Truth s{};
  switch (m)
  {
    case Motion::Still:
      s.p = {12.0, -3.0};
      s.v.setZero();
      s.yaw = 0.7;
      s.yaw_rate = 0;
      break;
    case Motion::Straight:
    {
      const Eigen::Vector2d dir(std::cos(0.5), std::sin(0.5));
      s.p = Eigen::Vector2d(-20, 5) + 10.0 * t * dir;
      s.v = 10.0 * dir;
      s.yaw = 0.5;
      s.yaw_rate = 0;
      break;
    }
    case Motion::Accelerating:
    {
      // 3 m/s plus 1.5 m/s^2 along a fixed heading (reverse-ish direction on purpose).
      const double yaw = 2.5;
      const Eigen::Vector2d dir(std::cos(yaw), std::sin(yaw));
      s.p = Eigen::Vector2d(10, 0) + (3.0 * t + 0.75 * t * t) * dir;
      s.v = (3.0 + 1.5 * t) * dir;
      s.yaw = yaw;
      s.yaw_rate = 0;
      break;
    }
    case Motion::Circle:
    {
      // 8 m/s on a 26.7 m radius: yaw rate 0.3 rad/s.
      const double v = 8.0, w = 0.3, r = v / w;
      const double yaw = -1.0 + w * t;
      s.p = Eigen::Vector2d(5, 5) + r * Eigen::Vector2d(std::sin(yaw), -std::cos(yaw));
      s.v = v * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
      s.yaw = MotionFilter::wrapAngle(yaw);
      s.yaw_rate = w;
      break;
    }
  }
  return s;
}

struct Errors
{
  double pos_rmse = 0, speed_rmse = 0, vel_rmse = 0, yaw_rate_rmse = 0, heading_err_max = 0;
};

/// Runs one filter along a motion; errors are taken after a 3 s settling time.
Errors run(MotionModel model, Motion motion, double pos_std, double yaw_std, unsigned seed,
           const TrackerConfig& cfg = TrackerConfig())
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::bernoulli_distribution flip(0.5);
  const double dt = 0.1;
  TrackFilter f;
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * std::max(pos_std * pos_std, 1e-4);
  const double yaw_var = std::max(yaw_std * yaw_std, 1e-4);
  Errors e;
  int count = 0;
  for (int k = 0; k <= 150; ++k)
  {
    const double t = k * dt;
    const Truth s = truthAt(motion, t);
    const Eigen::Vector2d z = s.p + pos_std * Eigen::Vector2d(n01(rng), n01(rng));
    // Detected heading: noisy and ambiguous by pi.
    const double zyaw = s.yaw + yaw_std * n01(rng) + (flip(rng) ? M_PI : 0.0);
    if (k == 0)
      f.init(model, z, R, zyaw, yaw_var, cfg);
    else
    {
      f.predict(dt, cfg);
      f.update(z, R, true, zyaw, yaw_var);
      f.resolveHeading(cfg);
    }
    if (t < 3.0)
      continue;
    ++count;
    const Eigen::Vector2d dp = f.position() - s.p, dv = f.velocity() - s.v;
    e.pos_rmse += dp.squaredNorm();
    e.vel_rmse += dv.squaredNorm();
    const double ds = f.velocity().norm() - s.v.norm();
    e.speed_rmse += ds * ds;
    const double dw = f.yawRate() - s.yaw_rate;
    e.yaw_rate_rmse += dw * dw;
    if (s.v.norm() > 1.0)
      e.heading_err_max =
          std::max(e.heading_err_max, std::abs(MotionFilter::wrapAngle(f.yaw() - s.yaw)));
  }
  e.pos_rmse = std::sqrt(e.pos_rmse / count);
  e.vel_rmse = std::sqrt(e.vel_rmse / count);
  e.speed_rmse = std::sqrt(e.speed_rmse / count);
  e.yaw_rate_rmse = std::sqrt(e.yaw_rate_rmse / count);
  return e;
}

/// Mean of the errors over several noise seeds.
Errors runSeeds(MotionModel model, Motion motion, double pos_std, double yaw_std,
               const TrackerConfig& cfg = TrackerConfig())
{
  Errors sum;
  const int seeds = 10;
  for (int s = 0; s < seeds; ++s)
  {
    const Errors e = run(model, motion, pos_std, yaw_std, 100 + s, cfg);
    sum.pos_rmse += e.pos_rmse / seeds;
    sum.speed_rmse += e.speed_rmse / seeds;
    sum.vel_rmse += e.vel_rmse / seeds;
    sum.yaw_rate_rmse += e.yaw_rate_rmse / seeds;
    sum.heading_err_max = std::max(sum.heading_err_max, e.heading_err_max);
  }
  return sum;
}

const char* name(MotionModel m)
{
  switch (m)
  {
    case MotionModel::Static: return "Static";
    case MotionModel::ConstantVelocity: return "CV";
    case MotionModel::ConstantAcceleration: return "CA";
    case MotionModel::CTRV: return "CTRV";
    case MotionModel::IMM: return "IMM";
    case MotionModel::CTRA: return "CTRA";
  }
  return "?";
}
const char* name(Motion m)
{
  switch (m)
  {
    case Motion::Still: return "still";
    case Motion::Straight: return "straight";
    case Motion::Accelerating: return "accel";
    case Motion::Circle: return "circle";
  }
  return "?";
}
}  // namespace

TEST(MotionFilter, AngleHelpers)
{
  EXPECT_NEAR(MotionFilter::wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(MotionFilter::wrapAngle(-M_PI / 2 - 2 * M_PI), -M_PI / 2, 1e-12);
  EXPECT_NEAR(MotionFilter::nearestModuloPi(0.1 + M_PI, 0.0), 0.1, 1e-12);
  EXPECT_NEAR(MotionFilter::nearestModuloPi(-0.1, M_PI), M_PI - 0.1, 1e-12);
  EXPECT_NEAR(std::abs(MotionFilter::nearestModuloPi(3.0, -3.0)), 3.0, 1e-12);
}

TEST(MotionFilter, StaticNoiseless)
{
  const Errors e = run(MotionModel::Static, Motion::Still, 0, 0, 1);
  EXPECT_LT(e.pos_rmse, 1e-6);
  EXPECT_LT(e.speed_rmse, 1e-9);
}

TEST(MotionFilter, ConstantVelocityNoiselessStraight)
{
  const Errors e = run(MotionModel::ConstantVelocity, Motion::Straight, 0, 0, 1);
  EXPECT_LT(e.pos_rmse, 0.01);
  EXPECT_LT(e.vel_rmse, 0.02);
  EXPECT_LT(e.heading_err_max, 0.01);
}

TEST(MotionFilter, ConstantAccelerationNoiselessAccelerating)
{
  const Errors e = run(MotionModel::ConstantAcceleration, Motion::Accelerating, 0, 0, 1);
  EXPECT_LT(e.pos_rmse, 0.01);
  EXPECT_LT(e.vel_rmse, 0.02);
  EXPECT_LT(e.heading_err_max, 0.01);
}

TEST(MotionFilter, CtrvNoiselessCircle)
{
  const Errors e = run(MotionModel::CTRV, Motion::Circle, 0, 0, 1);
  EXPECT_LT(e.pos_rmse, 0.01);
  EXPECT_LT(e.speed_rmse, 0.02);
  EXPECT_LT(e.yaw_rate_rmse, 0.005);
  EXPECT_LT(e.heading_err_max, 0.01);
}

TEST(MotionFilter, CtraNoiselessAcceleratingAndCircle)
{
  // Without the acceleration's decay CTRA holds a steady acceleration exactly; it still turns.
  TrackerConfig cfg;
  cfg.ctra_accel_time = 0.0;
  const Errors a = run(MotionModel::CTRA, Motion::Accelerating, 0, 0, 1, cfg);
  EXPECT_LT(a.pos_rmse, 0.01);
  EXPECT_LT(a.speed_rmse, 0.02);
  EXPECT_LT(a.heading_err_max, 0.01);
  const Errors c = run(MotionModel::CTRA, Motion::Circle, 0, 0, 1, cfg);
  EXPECT_LT(c.speed_rmse, 0.02);
  EXPECT_LT(c.yaw_rate_rmse, 0.005);
  // CTRV lags the same acceleration.
  EXPECT_GT(run(MotionModel::CTRV, Motion::Accelerating, 0, 0, 1, cfg).speed_rmse, 5 * a.speed_rmse);
}

TEST(MotionFilter, CtraZeroAccelerationKeepsTheSpeed)
{
  TrackerConfig cfg;
  cfg.ctra_accel_time = 0.0;
  MotionFilter f;
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 0.01;
  f.init(MotionModel::CTRA, {0, 0}, R, 0.0, 0.01, cfg);
  for (int k = 1; k <= 40; ++k)
  {
    const double t = 0.1 * k;
    f.predict(0.1, cfg);
    f.update({5 * t + t * t, 0.0}, R, true, 0.0, 0.01);
  }
  EXPECT_NEAR(f.acceleration().x(), 2.0, 0.1);
  const double v = f.velocity().x();
  f.zeroAcceleration();
  EXPECT_EQ(f.acceleration().norm(), 0.0);
  EXPECT_EQ(f.velocity().x(), v);
  f.predict(0.5, cfg);
  EXPECT_NEAR(f.velocity().x(), v, 1e-9);
  MotionFilter ctrv;  // nothing to zero
  ctrv.init(MotionModel::CTRV, {0, 0}, R, 0.0, 0.01, cfg);
  ctrv.zeroAcceleration();
  EXPECT_EQ(ctrv.state().size(), 5);
}

TEST(MotionFilter, YawRateLimitedByCurvatureTimesSpeed)
{
  // A vehicle turns only as it moves: limitYawRate(k) clamps |yaw rate| to k |speed|.
  TrackerConfig cfg;
  for (MotionModel m : {MotionModel::CTRV, MotionModel::CTRA})
  {
    MotionFilter f;
    f.init(m, {0, 0}, Eigen::Matrix2d::Identity() * 0.01, 0.0, 0.01, cfg);
    MotionFilter::Vec x = f.state();
    x(2) = 0.0, x(4) = 1.2;  // still, but spinning
    f.setState(x, f.covariance());
    f.limitYawRate(0.25);
    EXPECT_EQ(f.yawRate(), 0.0);
    x(2) = -4.0, x(4) = -1.2;  // 4 m/s (backwards along its heading): at most 1 rad/s
    f.setState(x, f.covariance());
    f.limitYawRate(0.25);
    EXPECT_NEAR(f.yawRate(), -1.0, 1e-12);
    x(4) = 0.3;
    f.setState(x, f.covariance());
    f.limitYawRate(0.25);
    EXPECT_NEAR(f.yawRate(), 0.3, 1e-12);  // a turn within the limit is left alone
    f.limitYawRate(0.0);                    // off
    EXPECT_NEAR(f.yawRate(), 0.3, 1e-12);
  }
}

TEST(MotionFilter, ImmWithAccelerationStateOnNoisyMotion)
{
  // imm_accel_state (the IMM's moving hypothesis CTRA, default jerk and decay): an
  // accelerating car's speed with less error than the CTRV IMM's, a still one still.
  TrackerConfig ctra, ctrv;
  ctra.imm_accel_state = true;
  ctrv.imm_accel_state = false;
  const Errors base = runSeeds(MotionModel::IMM, Motion::Accelerating, 0.15, 0.1, ctrv);
  const Errors acc = runSeeds(MotionModel::IMM, Motion::Accelerating, 0.15, 0.1, ctra);
  std::printf("accelerating 1.5 m/s^2: IMM speed RMSE %.3f, with CTRA %.3f m/s\n", base.speed_rmse,
              acc.speed_rmse);
  EXPECT_LT(acc.speed_rmse, base.speed_rmse);
  EXPECT_LT(runSeeds(MotionModel::IMM, Motion::Still, 0.15, 0.1, ctra).speed_rmse, 0.2);
  EXPECT_LT(runSeeds(MotionModel::IMM, Motion::Straight, 0.15, 0.1, ctra).speed_rmse, 0.3);
}

TEST(MotionFilter, NoisyConvergenceOfEachModelOnItsMotion)
{
  // 0.15 m centre noise and 0.1 rad heading noise (with random pi flips), 10 seeds.
  const Errors st = runSeeds(MotionModel::Static, Motion::Still, 0.15, 0.1);
  EXPECT_LT(st.pos_rmse, 0.1);
  const Errors cv = runSeeds(MotionModel::ConstantVelocity, Motion::Straight, 0.15, 0.1);
  EXPECT_LT(cv.speed_rmse, 0.3);
  EXPECT_LT(cv.heading_err_max, 0.4);
  const Errors ca = runSeeds(MotionModel::ConstantAcceleration, Motion::Accelerating, 0.15, 0.1);
  EXPECT_LT(ca.speed_rmse, 0.4);
  EXPECT_LT(ca.heading_err_max, 0.4);
  const Errors ct = runSeeds(MotionModel::CTRV, Motion::Circle, 0.15, 0.1);
  EXPECT_LT(ct.speed_rmse, 0.3);
  EXPECT_LT(ct.yaw_rate_rmse, 0.1);
  EXPECT_LT(ct.heading_err_max, 0.4);
  // A still object must look still with the default model (CV / CA: see the printed table,
  // their unconstrained 2-D velocity is noisier at rest).
  EXPECT_LT(runSeeds(MotionModel::CTRV, Motion::Still, 0.15, 0.1).speed_rmse, 0.2);
  EXPECT_LT(runSeeds(MotionModel::ConstantVelocity, Motion::Still, 0.15, 0.1).speed_rmse, 0.3);
}

TEST(MotionFilter, ModelComparisonTable)
{
  // Not an assertion: the numbers behind the default model choice (README).
  std::printf("%-7s %-9s %9s %9s %9s %11s %9s\n", "model", "motion", "pos_rmse", "spd_rmse",
              "vel_rmse", "yawrt_rmse", "hdg_max");
  for (MotionModel m : {MotionModel::Static, MotionModel::ConstantVelocity,
                        MotionModel::ConstantAcceleration, MotionModel::CTRV, MotionModel::CTRA, MotionModel::IMM})
    for (Motion mo : {Motion::Still, Motion::Straight, Motion::Accelerating, Motion::Circle})
    {
      const Errors e = runSeeds(m, mo, 0.15, 0.1);
      std::printf("%-7s %-9s %9.3f %9.3f %9.3f %11.3f %9.3f\n", name(m), name(mo), e.pos_rmse,
                  e.speed_rmse, e.vel_rmse, e.yaw_rate_rmse, e.heading_err_max);
    }
}

TEST(MotionFilter, ConvertCarriesVelocity)
{
  TrackerConfig cfg;
  MotionFilter f;
  f.init(MotionModel::ConstantVelocity, {0, 0}, Eigen::Matrix2d::Identity() * 0.02, 0.0, 0.01,
         cfg);
  for (int k = 1; k <= 30; ++k)
  {
    f.predict(0.1, cfg);
    f.update({0.5 * k, 0.0}, Eigen::Matrix2d::Identity() * 0.02, true, 0.0, 0.01);
  }
  f.convert(MotionModel::CTRV, cfg);
  EXPECT_NEAR(f.velocity().x(), 5.0, 0.1);
  f.convert(MotionModel::ConstantAcceleration, cfg);
  EXPECT_NEAR(f.velocity().x(), 5.0, 0.1);
  EXPECT_NEAR(f.position().x(), 15.0, 0.1);
}

TEST(MotionFilter, ImmNoiselessCircleAndStill)
{
  const Errors c = run(MotionModel::IMM, Motion::Circle, 0, 0, 1);
  EXPECT_LT(c.speed_rmse, 0.02);
  EXPECT_LT(c.yaw_rate_rmse, 0.005);
  const Errors s = run(MotionModel::IMM, Motion::Still, 0, 0, 1);
  EXPECT_LT(s.speed_rmse, 1e-3);
}

namespace
{
struct StopAndGo
{
  double parked_max = 0, moving_err_max = 0, p_static = 0;
};

StopAndGo stopAndGo(MotionModel model)
{
  // 8 m/s, brake at 4 m/s^2 to a stop at t = 2 s, parked until 6 s, then 2 m/s^2 again.
  TrackerConfig cfg;
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.15);
  TrackFilter f;
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 0.0225;
  double x = 0, v = 8;
  double parked_max = 0, moving_err_max = 0;
  for (int k = 0; k <= 100; ++k)
  {
    const double t = k * 0.1;
    if (k > 0)
    {
      const double a = t <= 2.0 ? -4.0 : (t > 6.0 ? 2.0 : 0.0);
      x += v * 0.1 + 0.5 * a * 0.01;
      v = std::max(0.0, v + a * 0.1);
    }
    const Eigen::Vector2d z(x + n(rng), n(rng));
    if (k == 0)
      f.init(model, z, R, 0.0, 0.01, cfg);
    else
    {
      f.predict(0.1, cfg);
      f.update(z, R, true, 0.0, 0.01);
      f.resolveHeading(cfg);
    }
    if (t >= 3.5 && t <= 6.0)
      parked_max = std::max(parked_max, f.velocity().norm());
    if (t >= 7.5)
      moving_err_max = std::max(moving_err_max, std::abs(f.velocity().norm() - v));
  }
  return StopAndGo{parked_max, moving_err_max, f.staticProbability()};
}
}  // namespace

TEST(MotionFilter, ImmStopAndGo)
{
  const StopAndGo imm = stopAndGo(MotionModel::IMM), ctrv = stopAndGo(MotionModel::CTRV);
  std::printf("stop-and-go: IMM parked max %.3f, moving max error %.3f, final p(static) %.4f | "
              "CTRV parked max %.3f, moving max error %.3f m/s\n",
              imm.parked_max, imm.moving_err_max, imm.p_static, ctrv.parked_max,
              ctrv.moving_err_max);
  EXPECT_LT(imm.parked_max, 0.2);
  // Restarting costs the IMM little against CTRV alone (both lag a 2 m/s^2 acceleration).
  EXPECT_LT(imm.moving_err_max, ctrv.moving_err_max + 0.3);
  EXPECT_LT(imm.p_static, 0.01);
}
