/**
 * @file trajectory.h
 * @brief Analytic trajectories: a path of straight lines and circular arcs (parametrised by
 * arc length) driven along by a piecewise-constant-acceleration speed profile.
 *
 * Both parts are closed-form, so position, heading, speed, yaw rate (curvature x speed) and
 * acceleration (tangential + centripetal) are exact at any time and consistent with each
 * other: finite differences of the positions reproduce the velocities.
 */
#pragma once

#include <vector>

namespace lidar_tracking
{
namespace sim
{
/// @brief Planar kinematic state of a road user at one instant.
struct PlanarState
{
  double x = 0, y = 0, yaw = 0;  ///< position (m) and heading (rad)
  double vx = 0, vy = 0;         ///< velocity over ground, m/s
  double ax = 0, ay = 0;         ///< acceleration, m/s^2
  double speed = 0;              ///< signed speed along the heading
  double yaw_rate = 0;           ///< rad/s
  double yaw_accel = 0;          ///< rad/s^2 (curvature x tangential acceleration)
  double s = 0;                  ///< arc length travelled, m
};

/// @brief A chain of lines and arcs from a start pose; extended straight past its end.
class Path
{
public:
  Path(double x, double y, double yaw);
  /// @brief Append a straight segment.
  Path& line(double length);
  /// @brief Append an arc turning by `angle` (rad, + = left) with the given radius.
  Path& arc(double radius, double angle);
  /// @brief Append an S-shaped lane change: two opposite arcs shifting sideways by `offset`
  /// (+ = left) over the forward distance `length`.
  Path& laneChange(double offset, double length);
  /// @brief Pose (x, y, yaw) and curvature at arc length s.
  void at(double s, double* x, double* y, double* yaw, double* curvature) const;
  double length() const;

private:
  struct Segment
  {
    double s0, length, curvature, x0, y0, yaw0;
  };
  void end(double* x, double* y, double* yaw) const;
  std::vector<Segment> segs_;
  double x0_, y0_, yaw0_;
};

/// @brief Speed along a path over time: phases of constant acceleration, built step by step.
class SpeedProfile
{
public:
  explicit SpeedProfile(double v0 = 0);
  /// @brief Change speed to v with |acceleration| a.
  SpeedProfile& accelerateTo(double v, double a);
  /// @brief Keep the current speed for a duration.
  SpeedProfile& hold(double duration);
  /// @brief Keep the current speed until the arc length reaches s.
  SpeedProfile& holdUntil(double s);
  /// @brief Cruise, then brake with `decel` so as to stand still exactly at arc length s.
  SpeedProfile& stopAt(double s, double decel);
  /// @brief Stand still (or keep speed) for a duration.
  SpeedProfile& wait(double duration) { return hold(duration); }
  /// @brief Arc length, speed and acceleration at time t (constant speed after the last phase).
  void at(double t, double* s, double* v, double* a) const;
  double endTime() const { return t_; }

private:
  struct Phase
  {
    double t0, duration, s0, v0, a;
  };
  std::vector<Phase> phases_;
  double t_ = 0, s_ = 0, v_ = 0;
};

/// @brief A path and a speed profile: the full planar state at any time.
class Trajectory
{
public:
  Trajectory(Path path, SpeedProfile profile) : path_(std::move(path)), profile_(std::move(profile)) {}
  PlanarState at(double t) const;

private:
  Path path_;
  SpeedProfile profile_;
};
}  // namespace sim
}  // namespace lidar_tracking
