/**
 * @file object_conversion.h
 * @brief Between core detection/track types and lidar_tracking messages.
 */
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <std_msgs/ColorRGBA.h>

#include "lidar_tracking/DetectedObject.h"
#include "lidar_tracking/core/box_fitting.h"

namespace lidar_tracking
{
/// Quaternion of a pure rotation by @p yaw about z.
geometry_msgs::Quaternion yawToQuaternion(double yaw);
/// Yaw of a quaternion (rotation about z).
double quaternionToYaw(const geometry_msgs::Quaternion& q);

/// Fills the geometry of a DetectedObject from a fitted box.
void toMsg(const FittedBox& box, DetectedObject& msg);

/// A bright, stable colour for an id (golden-ratio hue steps, so neighbours differ).
std_msgs::ColorRGBA colorForId(uint32_t id, float alpha = 1.0f);
}  // namespace lidar_tracking
