#pragma once
/// @file
/// Where a navigator's time goes, summed over its calls, for benchmarks and the simulator's per-run
/// breakdown (results.json `timing`). Steady-clock wall time of the calling thread's work [s].

#include <chrono>

namespace glassnav {

/// Seconds spent per stage of a navigator (Navigator or the contact-based baseline) [s].
struct NavigatorTiming {
  double depth_insertion = 0.0;  ///< VolumetricMap::insertDepth [s]
  double detection = 0.0;        ///< GlassDetector::detect [s]
  double surface_map = 0.0;      ///< GlassSurfaceMap::integrate [s]
  /// The planner: A*, minimum-snap, time allocation and the plans' own collision checks [s].
  double planning = 0.0;
  double total = 0.0;  ///< every call into the navigator (frames, depth, detections, step) [s]
  /// What the navigator's own logic took: total minus the stages above [s].
  double own() const { return total - depth_insertion - detection - surface_map - planning; }
};

/// Adds the time from construction to destruction to `seconds`.
class ScopedTimer {
 public:
  explicit ScopedTimer(double& seconds) : seconds_(seconds), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& seconds_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace glassnav
