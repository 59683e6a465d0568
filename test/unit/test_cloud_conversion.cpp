// Validation of incoming PointCloud2 messages: every malformed layout is rejected by name,
// NaN/Inf points are dropped, optional fields are read whatever their type.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "lidar_tracking/ros/cloud_conversion.h"

using lidar_tracking::Cloud;
using lidar_tracking::ConversionReport;
using lidar_tracking::fromPointCloud2;
using sensor_msgs::PointField;

namespace
{
PointField field(const char* name, uint32_t offset, uint8_t type)
{
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

/// A well-formed cloud of n points: x y z intensity float32, ring uint16, padded to 24 bytes.
sensor_msgs::PointCloud2 goodCloud(uint32_t n)
{
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = "lidar";
  msg.header.stamp = ros::Time(100, 500000000);
  msg.height = 1;
  msg.width = n;
  msg.fields = { field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
                 field("z", 8, PointField::FLOAT32), field("intensity", 12, PointField::FLOAT32),
                 field("ring", 16, PointField::UINT16) };
  msg.point_step = 24;
  msg.row_step = msg.point_step * n;
  msg.data.assign(msg.row_step, 0);
  for (uint32_t i = 0; i < n; ++i)
  {
    const float xyzi[4] = { 1.0f + i, 2.0f * i, -1.5f, 7.0f };
    const uint16_t ring = static_cast<uint16_t>(i % 64);
    std::memcpy(&msg.data[i * 24], xyzi, 16);
    std::memcpy(&msg.data[i * 24 + 16], &ring, 2);
  }
  return msg;
}

void setX(sensor_msgs::PointCloud2& msg, uint32_t i, float v)
{
  std::memcpy(&msg.data[i * msg.point_step], &v, 4);
}
}  // namespace

TEST(CloudConversion, ConvertsAGoodCloud)
{
  Cloud out;
  const ConversionReport r = fromPointCloud2(goodCloud(10), out);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.points_in, 10u);
  EXPECT_EQ(out.size(), 10u);
  EXPECT_TRUE(r.has_intensity);
  EXPECT_TRUE(r.has_ring);
  EXPECT_FALSE(r.has_label);
  EXPECT_FLOAT_EQ(out.points[3].x, 4.0f);
  EXPECT_FLOAT_EQ(out.points[3].y, 6.0f);
  EXPECT_FLOAT_EQ(out.points[3].z, -1.5f);
  EXPECT_FLOAT_EQ(out.points[3].intensity, 7.0f);
  EXPECT_EQ(out.points[3].ring, 3);
  EXPECT_EQ(out.points[3].label, 0u);
  EXPECT_EQ(out.header.frame_id, "lidar");
  EXPECT_EQ(out.header.stamp, 100500000u);  // microseconds
}

TEST(CloudConversion, RejectsMissingCoordinate)
{
  auto msg = goodCloud(4);
  msg.fields.erase(msg.fields.begin() + 2);  // z
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("'z'"), std::string::npos) << r.error;
  EXPECT_TRUE(out.empty());
}

TEST(CloudConversion, RejectsNoFieldsAtAll)
{
  auto msg = goodCloud(4);
  msg.fields.clear();
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("'x'"), std::string::npos) << r.error;
}

TEST(CloudConversion, RejectsWrongPointStep)
{
  auto msg = goodCloud(4);
  msg.point_step = 12;  // ring at 16 and intensity at 12 do not fit
  msg.row_step = 48;
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("point_step"), std::string::npos) << r.error;
}

TEST(CloudConversion, RejectsRowStepSmallerThanRow)
{
  auto msg = goodCloud(4);
  msg.row_step = 20;
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("row_step"), std::string::npos) << r.error;
}

TEST(CloudConversion, RejectsTruncatedData)
{
  auto msg = goodCloud(4);
  msg.data.resize(msg.data.size() - 1);
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("bytes"), std::string::npos) << r.error;
  EXPECT_TRUE(out.empty());
}

TEST(CloudConversion, RejectsWidthLargerThanData)
{
  auto msg = goodCloud(4);
  msg.width = 1000000;
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_FALSE(r.ok);
}

TEST(CloudConversion, RejectsIntegerCoordinates)
{
  auto msg = goodCloud(4);
  msg.fields[0].datatype = PointField::INT16;
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("INT16"), std::string::npos) << r.error;
}

TEST(CloudConversion, RejectsBigEndian)
{
  auto msg = goodCloud(4);
  msg.is_bigendian = true;
  Cloud out;
  EXPECT_FALSE(fromPointCloud2(msg, out).ok);
}

TEST(CloudConversion, DropsNanAndInfPoints)
{
  auto msg = goodCloud(6);
  setX(msg, 1, std::numeric_limits<float>::quiet_NaN());
  setX(msg, 4, std::numeric_limits<float>::infinity());
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.non_finite, 2u);
  EXPECT_EQ(out.size(), 4u);
  for (const auto& p : out.points)
    EXPECT_TRUE(std::isfinite(p.x));
}

TEST(CloudConversion, ZeroPointsIsAnEmptyValidCloud)
{
  auto msg = goodCloud(0);
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(out.header.frame_id, "lidar");
}

TEST(CloudConversion, ReadsDoubleCoordinatesAndMissingRing)
{
  sensor_msgs::PointCloud2 msg;
  msg.height = 2;
  msg.width = 2;
  msg.fields = { field("x", 0, PointField::FLOAT64), field("y", 8, PointField::FLOAT64),
                 field("z", 16, PointField::FLOAT64), field("label", 24, PointField::UINT32) };
  msg.point_step = 28;
  msg.row_step = 60;  // padded rows
  msg.data.assign(120, 0);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c)
    {
      const double xyz[3] = { 10.0 * r + c, 1.0, 2.0 };
      const uint32_t label = 1000 + r;
      std::memcpy(&msg.data[r * 60 + c * 28], xyz, 24);
      std::memcpy(&msg.data[r * 60 + c * 28 + 24], &label, 4);
    }
  Cloud out;
  const auto rep = fromPointCloud2(msg, out);
  ASSERT_TRUE(rep.ok) << rep.error;
  ASSERT_EQ(out.size(), 4u);
  EXPECT_FLOAT_EQ(out.points[3].x, 11.0f);
  EXPECT_EQ(out.points[3].label, 1001u);
  EXPECT_EQ(out.points[3].ring, lidar_tracking::kRingUnknown);
  EXPECT_FALSE(rep.has_intensity);
}

TEST(CloudConversion, RoundTripsThroughToPointCloud2)
{
  Cloud in;
  in.header.frame_id = "lidar";
  in.header.stamp = 123456789;
  for (int i = 0; i < 5; ++i)
  {
    lidar_tracking::PointXYZIRL p;
    p.x = i;
    p.y = -i;
    p.z = 0.5f * i;
    p.intensity = 3.0f;
    p.ring = static_cast<uint16_t>(i);
    p.label = 1000u + i;
    in.points.push_back(p);
  }
  sensor_msgs::PointCloud2 msg;
  lidar_tracking::toPointCloud2(in, msg);
  Cloud out;
  const auto r = fromPointCloud2(msg, out);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out.header.stamp, in.header.stamp);
  EXPECT_EQ(out.points[4].label, 1004u);
  EXPECT_EQ(out.points[4].ring, 4);
  EXPECT_FLOAT_EQ(out.points[4].y, -4.0f);
}
