#include "lidar_tracking/ros/object_conversion.h"

#include <algorithm>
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

void toMsg(const GroundHeightGrid& grid, lidar_tracking::GroundGrid& msg)
{
  msg.origin_x = grid.origin_x;
  msg.origin_y = grid.origin_y;
  msg.resolution = grid.resolution;
  msg.width = static_cast<uint32_t>(std::max(grid.width, 0));
  msg.height = static_cast<uint32_t>(std::max(grid.height, 0));
  msg.heights = grid.z;
}

bool fromMsg(const lidar_tracking::GroundGrid& msg, GroundHeightGrid& grid)
{
  if (static_cast<uint64_t>(msg.width) * msg.height != msg.heights.size() || msg.width > (1u << 20) ||
      msg.height > (1u << 20) || !(msg.resolution > 0.0f) || !std::isfinite(msg.origin_x) || !std::isfinite(msg.origin_y))
    return false;
  grid.origin_x = msg.origin_x;
  grid.origin_y = msg.origin_y;
  grid.resolution = msg.resolution;
  grid.width = static_cast<int>(msg.width);
  grid.height = static_cast<int>(msg.height);
  grid.z = msg.heights;
  return true;
}

void toMsg(const TrackOutput& t, TrackedObject& o)
{
  o.id = t.id;
  o.label = t.label;
  o.label_confidence = t.label_confidence;
  o.state = t.state;
  o.pose.position.x = t.center.x();
  o.pose.position.y = t.center.y();
  o.pose.position.z = t.center.z();
  o.pose.orientation = yawToQuaternion(t.yaw);
  o.yaw = t.yaw;
  o.dimensions.x = t.dimensions.x();
  o.dimensions.y = t.dimensions.y();
  o.dimensions.z = t.dimensions.z();
  o.velocity.x = t.velocity.x();
  o.velocity.y = t.velocity.y();
  o.velocity.z = t.velocity.z();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
    {
      o.position_covariance[3 * r + c] = t.position_covariance(r, c);
      o.velocity_covariance[3 * r + c] = t.velocity_covariance(r, c);
    }
  o.velocity_relative = o.velocity;
  o.has_yaw_rate = t.has_yaw_rate;
  o.yaw_rate = t.yaw_rate;
  o.yaw_rate_variance = t.yaw_rate_variance;
  o.has_acceleration = t.has_acceleration;
  o.acceleration.x = t.acceleration.x();
  o.acceleration.y = t.acceleration.y();
  o.acceleration.z = t.acceleration.z();
  o.age = t.age;
  o.hits = t.hits;
  o.consecutive_misses = t.consecutive_misses;
}

Eigen::Vector3d velocityRelativeToEgo(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                                      const Eigen::Vector3d& ego_position, const Eigen::Vector3d& ego_velocity,
                                      double ego_yaw_rate)
{
  const Eigen::Vector3d r = position - ego_position;
  return velocity - (ego_velocity + Eigen::Vector3d(-ego_yaw_rate * r.y(), ego_yaw_rate * r.x(), 0.0));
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
