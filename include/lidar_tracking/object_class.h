/**
 * @file object_class.h
 * @brief Class labels of road users, the same values as the DetectedObject / TrackedObject
 * CLASS_* message constants.
 */
#pragma once

#include <cstdint>

namespace lidar_tracking
{
enum ObjectClass : uint8_t
{
  kClassUnknown = 0,
  kClassCar = 1,
  kClassTruck = 2,
  kClassBus = 3,
  kClassCyclist = 4,
  kClassPedestrian = 5,
  kNumObjectClasses = 6
};
}  // namespace lidar_tracking
