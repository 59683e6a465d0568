/**
 * @file param_helpers.h
 * @brief Reading and checking nodelet parameters.
 */
#pragma once

#include <ros/ros.h>

#include <string>

#include "lidar_tracking/core/memory_tuning.h"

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

/// Reads ~retain_freed_memory (default true) and, when true, keeps freed heap memory in the
/// process from then on (retainFreedMemory: process-wide, so one stage that asks for it sets
/// it for the whole nodelet manager; no stage undoes it).
inline void applyMemoryParam(const ros::NodeHandle& pnh)
{
  bool retain = true;
  pnh.param("retain_freed_memory", retain, retain);
  if (!retain)
    return;
  std::string what;
  if (retainFreedMemory(&what))
    ROS_INFO_STREAM_ONCE("retain_freed_memory: " << what);
  else
    ROS_WARN_STREAM_ONCE("retain_freed_memory: " << what);
}
}  // namespace lidar_tracking
