/**
 * @file floor_to_int.h
 * @brief floor() to an integer in the hot per-point loops.
 */
#pragma once

#include <cstdint>

namespace lidar_tracking
{
/// floor(v) as an integer, for |v| < 2^31: a truncation and a compare. Without SSE4.1's rounding
/// instruction (the x86-64 baseline this package is built for), std::floor is an inlined
/// sequence of a dozen instructions, and the grids take two or three per point.
inline int32_t floorToInt(float v)
{
  const int32_t t = static_cast<int32_t>(v);
  return t - (static_cast<float>(t) > v);
}
}  // namespace lidar_tracking
