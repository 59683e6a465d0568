#include "lidar_tracking/sim/trajectory.h"

#include <algorithm>
#include <cmath>

namespace lidar_tracking
{
namespace sim
{
namespace
{
/// Pose at distance ds along a line (k = 0) or arc (curvature k) starting at (x0, y0, yaw0).
void advance(double x0, double y0, double yaw0, double k, double ds, double* x, double* y, double* yaw)
{
  if (k == 0)
  {
    *x = x0 + ds * std::cos(yaw0);
    *y = y0 + ds * std::sin(yaw0);
    *yaw = yaw0;
    return;
  }
  const double th = yaw0 + k * ds;
  *x = x0 + (std::sin(th) - std::sin(yaw0)) / k;
  *y = y0 + (std::cos(yaw0) - std::cos(th)) / k;
  *yaw = th;
}
}  // namespace

Path::Path(double x, double y, double yaw) : x0_(x), y0_(y), yaw0_(yaw) {}

void Path::end(double* x, double* y, double* yaw) const
{
  if (segs_.empty())
  {
    *x = x0_;
    *y = y0_;
    *yaw = yaw0_;
    return;
  }
  const Segment& g = segs_.back();
  advance(g.x0, g.y0, g.yaw0, g.curvature, g.length, x, y, yaw);
}

Path& Path::line(double length)
{
  double x, y, yaw;
  end(&x, &y, &yaw);
  segs_.push_back({ this->length(), length, 0.0, x, y, yaw });
  return *this;
}

Path& Path::arc(double radius, double angle)
{
  double x, y, yaw;
  end(&x, &y, &yaw);
  const double k = (angle >= 0 ? 1.0 : -1.0) / radius;
  segs_.push_back({ this->length(), radius * std::abs(angle), k, x, y, yaw });
  return *this;
}

Path& Path::laneChange(double offset, double length)
{
  // Two arcs of equal radius R and angle phi: forward 2 R sin(phi), sideways 2 R (1 - cos(phi)).
  // Dividing: tan(phi / 2) = offset / length.
  const double phi = 2.0 * std::atan(std::abs(offset) / length);
  const double radius = length / (2.0 * std::sin(phi));
  const double sign = offset >= 0 ? 1.0 : -1.0;
  arc(radius, sign * phi);
  return arc(radius, -sign * phi);
}

double Path::length() const
{
  return segs_.empty() ? 0.0 : segs_.back().s0 + segs_.back().length;
}


void Path::at(double s, double* x, double* y, double* yaw, double* curvature) const
{
  if (segs_.empty())
  {
    advance(x0_, y0_, yaw0_, 0.0, s, x, y, yaw);
    *curvature = 0;
    return;
  }
  // Segments are few (< 10): a linear scan beats anything clever.
  size_t i = 0;
  while (i + 1 < segs_.size() && s >= segs_[i + 1].s0)
    ++i;
  const Segment& g = segs_[i];
  const double ds = s - g.s0;
  if (ds < 0)
  {
    // Before the start: extend the first segment backwards, straight.
    advance(g.x0, g.y0, g.yaw0, 0.0, ds, x, y, yaw);
    *curvature = 0;
  }
  else if (ds > g.length && i + 1 == segs_.size())
  {
    // Past the end: finish the last segment, then go straight.
    double ex, ey, eyaw;
    advance(g.x0, g.y0, g.yaw0, g.curvature, g.length, &ex, &ey, &eyaw);
    advance(ex, ey, eyaw, 0.0, ds - g.length, x, y, yaw);
    *curvature = 0;
  }
  else
  {
    advance(g.x0, g.y0, g.yaw0, g.curvature, ds, x, y, yaw);
    *curvature = g.curvature;
  }
}

SpeedProfile::SpeedProfile(double v0) : v_(v0) {}

SpeedProfile& SpeedProfile::accelerateTo(double v, double a)
{
  const double dv = v - v_;
  if (std::abs(dv) < 1e-12 || a <= 0)
    return *this;
  const double acc = dv > 0 ? a : -a;
  const double dur = std::abs(dv) / a;
  phases_.push_back({ t_, dur, s_, v_, acc });
  s_ += v_ * dur + 0.5 * acc * dur * dur;
  t_ += dur;
  v_ = v;
  return *this;
}

SpeedProfile& SpeedProfile::hold(double duration)
{
  if (duration <= 0)
    return *this;
  phases_.push_back({ t_, duration, s_, v_, 0.0 });
  s_ += v_ * duration;
  t_ += duration;
  return *this;
}

SpeedProfile& SpeedProfile::holdUntil(double s)
{
  if (v_ > 1e-9 && s > s_)
    hold((s - s_) / v_);
  return *this;
}

SpeedProfile& SpeedProfile::stopAt(double s, double decel)
{
  if (v_ <= 1e-9)
    return *this;
  double brake = v_ * v_ / (2.0 * decel);
  if (brake > s - s_)
  {
    decel = v_ * v_ / (2.0 * std::max(s - s_, 1e-3));
    brake = s - s_;
  }
  holdUntil(s - brake);
  accelerateTo(0.0, decel);
  s_ = std::max(s_, s);  // remove rounding drift so later phases start exactly at s
  return *this;
}

void SpeedProfile::at(double t, double* s, double* v, double* a) const
{
  if (phases_.empty() || t < phases_.front().t0)
  {
    // Before the profile starts (or without one): constant initial speed, extrapolated.
    const double v0 = phases_.empty() ? v_ : phases_.front().v0;
    *s = v0 * t;
    *v = v0;
    *a = 0;
    return;
  }
  auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                             [](double tt, const Phase& p) { return tt < p.t0; });
  const Phase& p = *(it - 1);
  const double dt = t - p.t0;
  if (dt > p.duration && it == phases_.end())
  {
    // After the last phase: constant speed.
    const double vend = p.v0 + p.a * p.duration;
    *s = p.s0 + p.v0 * p.duration + 0.5 * p.a * p.duration * p.duration + vend * (dt - p.duration);
    *v = vend;
    *a = 0;
    return;
  }
  *s = p.s0 + p.v0 * dt + 0.5 * p.a * dt * dt;
  *v = p.v0 + p.a * dt;
  *a = p.a;
}

PlanarState Trajectory::at(double t) const
{
  PlanarState st;
  double v, a, k;
  profile_.at(t, &st.s, &v, &a);
  path_.at(st.s, &st.x, &st.y, &st.yaw, &k);
  const double c = std::cos(st.yaw), sn = std::sin(st.yaw);
  st.speed = v;
  st.vx = v * c;
  st.vy = v * sn;
  st.yaw_rate = k * v;
  st.yaw_accel = k * a;
  // Tangential plus centripetal (towards the centre of the turn, to the left for k > 0).
  const double an = k * v * v;
  st.ax = a * c - an * sn;
  st.ay = a * sn + an * c;
  st.yaw = std::atan2(sn, c);  // wrap to (-pi, pi]
  return st;
}
}  // namespace sim
}  // namespace lidar_tracking
