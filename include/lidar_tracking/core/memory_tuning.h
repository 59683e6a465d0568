/**
 * @file memory_tuning.h
 * @brief Keeping freed heap memory in the process between sweeps.
 */
#pragma once

#include <string>

namespace lidar_tracking
{
/**
 * Every stage allocates its output cloud afresh for each sweep (a published cloud belongs to
 * its subscribers), a few MB for a 120k-point sweep. With glibc's defaults such a block is
 * mapped from the kernel and, once freed, handed back (unmapped, or trimmed off the top of the
 * heap), so the next sweep's block faults in again page by page: on a 2-core EPYC about 1000
 * page faults and 2 ms of a 120k-point sweep's prefilter alone. This raises glibc's mmap
 * threshold to 32 MB (its most) and its trim threshold to 1 GB for the whole process (the nodelet
 * manager): blocks come from the heap and freed ones are reused. The process keeps its peak
 * heap (tens of MB for the pipeline). Idempotent; @p what (if given) says what was done.
 * Returns false where the C library has no such settings (not glibc).
 */
bool retainFreedMemory(std::string* what = nullptr);
}  // namespace lidar_tracking
