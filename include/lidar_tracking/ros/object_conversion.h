/**
 * @file object_conversion.h
 * @brief Between core detection/track types and lidar_tracking messages.
 */
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <std_msgs/ColorRGBA.h>

#include <Eigen/Core>

#include "lidar_tracking/DetectedObject.h"
#include "lidar_tracking/GroundGrid.h"
#include "lidar_tracking/TrackedObject.h"
#include "lidar_tracking/core/box_fitting.h"
#include "lidar_tracking/core/ground_grid.h"
#include "lidar_tracking/tracking/tracking_types.h"

namespace lidar_tracking
{
/// Quaternion of a pure rotation by @p yaw about z.
geometry_msgs::Quaternion yawToQuaternion(double yaw);
/// Yaw of a quaternion (rotation about z).
double quaternionToYaw(const geometry_msgs::Quaternion& q);

/// Fills the geometry of a DetectedObject from a fitted box.
void toMsg(const FittedBox& box, DetectedObject& msg);

/// Ground grid to and from its message (header left to the caller).
void toMsg(const GroundHeightGrid& grid, lidar_tracking::GroundGrid& msg);
/// False (and @p grid untouched) when the message's sizes disagree: heights must hold width x height values.
bool fromMsg(const lidar_tracking::GroundGrid& msg, GroundHeightGrid& grid);

/// Fills a TrackedObject from a tracker output (all but velocity_relative, which needs the ego).
void toMsg(const TrackOutput& track, TrackedObject& msg);

/**
 * @brief Velocity of an object relative to the ego vehicle: its velocity minus the ego's
 * rigid-body velocity at the object's position (v_ego + yaw_rate x r), all in the fixed frame.
 */
Eigen::Vector3d velocityRelativeToEgo(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                                      const Eigen::Vector3d& ego_position, const Eigen::Vector3d& ego_velocity,
                                      double ego_yaw_rate);

/// A bright, stable colour for an id (golden-ratio hue steps, so neighbours differ).
std_msgs::ColorRGBA colorForId(uint32_t id, float alpha = 1.0f);
}  // namespace lidar_tracking
