// Trajectories and ground truth: velocities, yaw rates and accelerations agree with finite
// differences of positions and yaws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lidar_tracking/sim/presets.h"
#include "lidar_tracking/sim/trajectory.h"

using namespace lidar_tracking::sim;

namespace
{
double wrap(double a)
{
  return std::atan2(std::sin(a), std::cos(a));
}
}  // namespace

TEST(SimTrajectory, StopAtStopsExactly)
{
  SpeedProfile p = SpeedProfile(8).stopAt(37.5, 2.0).wait(2.0);
  double s, v, a;
  p.at(p.endTime(), &s, &v, &a);
  EXPECT_NEAR(s, 37.5, 1e-9);
  EXPECT_NEAR(v, 0.0, 1e-12);
  p.at(2.0, &s, &v, &a);
  EXPECT_NEAR(s, 16.0, 1e-9);
  EXPECT_NEAR(v, 8.0, 1e-12);
}

TEST(SimTrajectory, LaneChangeEndsShiftedAndStraight)
{
  Path path = Path(0, 0, 0).laneChange(3.5, 40).line(10);
  double x, y, yaw, k;
  path.at(path.length(), &x, &y, &yaw, &k);
  EXPECT_NEAR(x, 50.0, 1e-9);
  EXPECT_NEAR(y, 3.5, 1e-9);
  EXPECT_NEAR(yaw, 0.0, 1e-9);
}

TEST(SimTrajectory, DerivativesMatchFiniteDifferences)
{
  const Trajectory tr(Path(-5, 2, 0.3).line(10).arc(8, M_PI / 2).laneChange(-3, 25).line(50),
                      SpeedProfile(3).accelerateTo(9, 2).hold(1).stopAt(40, 3).wait(1).accelerateTo(5, 1));
  const double h = 1e-5;
  for (double t = 0.013; t < 14; t += 0.05)
  {
    const PlanarState a = tr.at(t - h), b = tr.at(t), c = tr.at(t + h);
    EXPECT_NEAR((c.x - a.x) / (2 * h), b.vx, 1e-4) << t;
    EXPECT_NEAR((c.y - a.y) / (2 * h), b.vy, 1e-4) << t;
    // Yaw rate and acceleration may jump at segment/phase ends: the difference quotient is then
    // an average of the two sides.
    const double dyaw = wrap(c.yaw - a.yaw) / (2 * h);
    EXPECT_GE(dyaw, std::min(a.yaw_rate, c.yaw_rate) - 1e-4) << t;
    EXPECT_LE(dyaw, std::max(a.yaw_rate, c.yaw_rate) + 1e-4) << t;
    const double dax = (c.vx - a.vx) / (2 * h);
    EXPECT_GE(dax, std::min(a.ax, c.ax) - 1e-3) << t;
    EXPECT_LE(dax, std::max(a.ax, c.ax) + 1e-3) << t;
  }
}

TEST(SimTrajectory, PresetGroundTruthMatchesFiniteDifferences)
{
  for (const std::string& name : presetNames())
  {
    World w;
    buildPreset(name, 3, &w);
    const double h = 1e-4;
    int checked = 0;
    for (double t = 0.05; t < 20; t += 0.25)
    {
      const auto a = w.objectsAt(t - h), b = w.objectsAt(t), c = w.objectsAt(t + h);
      ASSERT_EQ(a.size(), b.size());
      ASSERT_EQ(c.size(), b.size());
      for (size_t i = 0; i < b.size(); ++i)
      {
        EXPECT_NEAR((c[i].planar.x - a[i].planar.x) / (2 * h), b[i].planar.vx, 1e-3) << name << " id " << b[i].id;
        EXPECT_NEAR((c[i].planar.y - a[i].planar.y) / (2 * h), b[i].planar.vy, 1e-3) << name << " id " << b[i].id;
        // vz jumps where the ground has a kink (the crown meets a dropped kerb): bracket it.
        const double dz = (c[i].z - a[i].z) / (2 * h);
        EXPECT_GE(dz, std::min(a[i].vz, c[i].vz) - 2e-3) << name << " id " << b[i].id << " t " << t;
        EXPECT_LE(dz, std::max(a[i].vz, c[i].vz) + 2e-3) << name << " id " << b[i].id << " t " << t;
        const double dyaw = wrap(c[i].planar.yaw - a[i].planar.yaw) / (2 * h);
        EXPECT_GE(dyaw, std::min(a[i].planar.yaw_rate, c[i].planar.yaw_rate) - 1e-3);
        EXPECT_LE(dyaw, std::max(a[i].planar.yaw_rate, c[i].planar.yaw_rate) + 1e-3);
        ++checked;
      }
    }
    EXPECT_GT(checked, 500) << name;
  }
}
