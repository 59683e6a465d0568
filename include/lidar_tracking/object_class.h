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

/// Car, truck or bus.
inline bool isVehicleClass(uint8_t l) { return l == kClassCar || l == kClassTruck || l == kClassBus; }
/// Cyclist or pedestrian.
inline bool isPersonClass(uint8_t l) { return l == kClassCyclist || l == kClassPedestrian; }
}  // namespace lidar_tracking
