/**
 * @file param_helpers.h
 * @brief Reading and checking nodelet parameters.
 */
#pragma once

#include <ros/ros.h>

#include <string>

namespace lidar_tracking
{
/// Reads a float parameter through a double (rosparam has no float).
inline float paramFloat(const ros::NodeHandle& pnh, const std::string& name, float fallback)
{
  double v = fallback;
  pnh.param(name, v, static_cast<double>(fallback));
  return static_cast<float>(v);
}

/// Reads a topic-independent frame name; a leading slash is dropped as tf2 wants.
inline std::string paramFrame(const ros::NodeHandle& pnh, const std::string& name, const std::string& fallback)
{
  std::string frame;
  pnh.param(name, frame, fallback);
  if (!frame.empty() && frame[0] == '/')
    frame.erase(0, 1);
  return frame;
}
}  // namespace lidar_tracking
