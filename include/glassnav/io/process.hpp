#pragma once
/// @file
/// Process resource figures reported by glassnav-bench and glassnav-sim.

#include <sys/resource.h>

namespace glassnav {

/// Peak resident set size of this process so far [MB] (getrusage; Linux reports KiB).
inline double peakRssMb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

}  // namespace glassnav
