// Conversions between core results and messages: yaw <-> quaternion, track fields and
// covariance layout, the ego-relative velocity of a rotating ego.
#include <gtest/gtest.h>

#include <cmath>

#include "lidar_tracking/ros/object_conversion.h"

using namespace lidar_tracking;

TEST(ObjectConversion, YawQuaternionRoundTrip)
{
  for (double yaw : { -3.0, -1.2, 0.0, 0.4, 1.57, 3.1 })
    EXPECT_NEAR(quaternionToYaw(yawToQuaternion(yaw)), yaw, 1e-9);
}

TEST(ObjectConversion, TrackFieldsAndRowMajorCovariance)
{
  TrackOutput t;
  t.id = 42;
  t.label = kClassCar;
  t.state = kTrackConfirmed;
  t.center = Eigen::Vector3d(1, 2, 3);
  t.dimensions = Eigen::Vector3d(4.5, 1.8, 1.5);
  t.yaw = 0.7;
  t.velocity = Eigen::Vector3d(5, -1, 0);
  t.velocity_covariance << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  t.has_yaw_rate = true;
  t.yaw_rate = 0.2;
  t.hits = 7;
  TrackedObject o;
  toMsg(t, o);
  EXPECT_EQ(o.id, 42u);
  EXPECT_EQ(o.label, TrackedObject::CLASS_CAR);
  EXPECT_EQ(o.state, TrackedObject::STATE_CONFIRMED);
  EXPECT_DOUBLE_EQ(o.pose.position.y, 2.0);
  EXPECT_NEAR(quaternionToYaw(o.pose.orientation), 0.7, 1e-9);
  EXPECT_DOUBLE_EQ(o.dimensions.x, 4.5);
  EXPECT_DOUBLE_EQ(o.velocity_covariance[1], 2.0);  // row 0, column 1
  EXPECT_DOUBLE_EQ(o.velocity_covariance[3], 4.0);  // row 1, column 0
  EXPECT_TRUE(o.has_yaw_rate);
  EXPECT_EQ(o.hits, 7u);
}

TEST(ObjectConversion, RelativeVelocityOfATurningEgo)
{
  // Ego at the origin driving 10 m/s along x and turning at 0.5 rad/s; an object 4 m to its
  // left moving with the ego's rigid body (v = (10 - 0.5 * 4, 0)) is still relative to it.
  const Eigen::Vector3d rel = velocityRelativeToEgo(Eigen::Vector3d(0, 4, 0), Eigen::Vector3d(8, 0, 0),
                                                    Eigen::Vector3d::Zero(), Eigen::Vector3d(10, 0, 0), 0.5);
  EXPECT_NEAR(rel.norm(), 0.0, 1e-12);
  // A parked object seen from the same ego moves backwards relative to it.
  const Eigen::Vector3d still = velocityRelativeToEgo(Eigen::Vector3d(0, 4, 0), Eigen::Vector3d::Zero(),
                                                      Eigen::Vector3d::Zero(), Eigen::Vector3d(10, 0, 0), 0.5);
  EXPECT_NEAR(still.x(), -8.0, 1e-12);
}

TEST(ObjectConversion, GroundGridRoundTripAndMalformedMessages)
{
  GroundHeightGrid grid;
  grid.origin_x = -3.0f, grid.origin_y = 2.0f, grid.resolution = 0.5f, grid.width = 3, grid.height = 2;
  grid.z = { 0.1f, std::nanf(""), 0.3f, 0.4f, 0.5f, 0.6f };
  lidar_tracking::GroundGrid msg;
  toMsg(grid, msg);
  GroundHeightGrid back;
  ASSERT_TRUE(fromMsg(msg, back));
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_FLOAT_EQ(back.origin_x, -3.0f);
  EXPECT_FLOAT_EQ(back.resolution, 0.5f);
  EXPECT_TRUE(std::isnan(back.z[1]));
  EXPECT_FLOAT_EQ(back.z[5], 0.6f);
  // Sizes that disagree, no resolution or no origin: refused, the grid untouched.
  lidar_tracking::GroundGrid bad = msg;
  bad.heights.pop_back();
  EXPECT_FALSE(fromMsg(bad, back));
  bad = msg;
  bad.width = 0xFFFFFFFFu;
  EXPECT_FALSE(fromMsg(bad, back));
  bad = msg;
  bad.resolution = 0.0f;
  EXPECT_FALSE(fromMsg(bad, back));
  bad = msg;
  bad.origin_x = std::nanf("");
  EXPECT_FALSE(fromMsg(bad, back));
  EXPECT_EQ(back.width, 3);
}
