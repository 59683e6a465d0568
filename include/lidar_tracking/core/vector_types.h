/**
 * @file vector_types.h
 * @brief GCC / Clang vector types shared by the hot loops (ground bins, box fitting).
 */
#pragma once

#include <cstdint>
#include <cstring>

// Helpers returning eight-float vectors are inlined into AVX clones and SSE code alike, so the
// ABI note GCC gives for them (an AVX vector returned without AVX) does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace lidar_tracking
{
namespace simd
{
typedef float Float4 __attribute__((vector_size(16)));
typedef int32_t Int4 __attribute__((vector_size(16)));
typedef float Float8 __attribute__((vector_size(32)));
typedef int32_t Int8 __attribute__((vector_size(32)));
typedef float Float16 __attribute__((vector_size(64)));

/// A vector of floats from @p p, which need not be aligned.
template <class V>
inline V load(const float* p)
{
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
}  // namespace simd
}  // namespace lidar_tracking
