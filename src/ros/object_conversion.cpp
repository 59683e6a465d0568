#include "lidar_tracking/ros/object_conversion.h"

#include <cmath>

namespace lidar_tracking
{
geometry_msgs::Quaternion yawToQuaternion(double yaw)
{
  geometry_msgs::Quaternion q;
  q.w = std::cos(0.5 * yaw);
  q.z = std::sin(0.5 * yaw);
  q.x = q.y = 0.0;
  return q;
}

double quaternionToYaw(const geometry_msgs::Quaternion& q)
{
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

void toMsg(const FittedBox& box, DetectedObject& msg)
{
  msg.pose.position.x = box.center.x();
  msg.pose.position.y = box.center.y();
  msg.pose.position.z = box.center.z();
  msg.pose.orientation = yawToQuaternion(box.yaw);
  msg.dimensions.x = box.dimensions.x();
  msg.dimensions.y = box.dimensions.y();
  msg.dimensions.z = box.dimensions.z();
  msg.centroid.x = box.centroid.x();
  msg.centroid.y = box.centroid.y();
  msg.centroid.z = box.centroid.z();
  msg.num_points = box.num_points;
  msg.footprint.points.clear();
  for (const auto& v : box.footprint)
  {
    geometry_msgs::Point32 p;
    p.x = v.x();
    p.y = v.y();
    p.z = box.min_z;
    msg.footprint.points.push_back(p);
  }
}

std_msgs::ColorRGBA colorForId(uint32_t id, float alpha)
{
  const double h = std::fmod(id * 0.618033988749895, 1.0) * 6.0;
  const int i = static_cast<int>(h);
  const float f = static_cast<float>(h - i), v = 0.95f, s = 0.8f;
  const float p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  std_msgs::ColorRGBA c;
  c.a = alpha;
  switch (i % 6)
  {
    case 0: c.r = v; c.g = t; c.b = p; break;
    case 1: c.r = q; c.g = v; c.b = p; break;
    case 2: c.r = p; c.g = v; c.b = t; break;
    case 3: c.r = p; c.g = q; c.b = v; break;
    case 4: c.r = t; c.g = p; c.b = v; break;
    default: c.r = v; c.g = p; c.b = q; break;
  }
  return c;
}
}  // namespace lidar_tracking
