#include "lidar_tracking/core/memory_tuning.h"

#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace lidar_tracking
{
bool retainFreedMemory(std::string* what)
{
#if defined(__GLIBC__)
  // 32 MB is the most glibc takes for the mmap threshold (half its arena heap's size): a
  // 1M-point cloud of 32-byte points.
  constexpr int kMmapThreshold = 32 << 20, kTrimThreshold = 1 << 30;
  static std::once_flag once;
  static bool ok = false;
  std::call_once(once, [] { ok = mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1 && mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1; });
  if (what)
    *what = ok ? "glibc M_MMAP_THRESHOLD 32 MB, M_TRIM_THRESHOLD 1 GB: freed memory stays in the process"
               : "glibc mallopt refused M_MMAP_THRESHOLD / M_TRIM_THRESHOLD";
  return ok;
#else
  if (what)
    *what = "not glibc: the allocator's defaults stay";
  return false;
#endif
}
}  // namespace lidar_tracking
