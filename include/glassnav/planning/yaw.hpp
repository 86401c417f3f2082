#pragma once
/// @file
/// Yaw planned separately from position (subsec:navigation): facing the direction of travel within the
/// yaw-rate and yaw-acceleration limits, or constant (touch actions).

#include "glassnav/planning/planning_config.hpp"

#include <optional>
#include <vector>

namespace glassnav {

class MinSnapTrajectory;

/// Yaw sampled at a fixed interval, linearly interpolated in between. Stored unwrapped so that the
/// rate is the finite difference of neighbouring samples.
class YawProfile {
 public:
  YawProfile() = default;
  /// Samples yaw[k] at t = k·interval [rad], interval [s] > 0, at least one sample.
  YawProfile(double interval, std::vector<double> yaw_unwrapped);
  /// The same yaw for `duration` [s].
  static YawProfile constant(double yaw, double duration);

  /// Yaw at t, wrapped to (−π, π] [rad]; t is clamped to [0, duration()].
  double yaw(double t) const;
  /// Yaw rate at t [rad/s] (0 outside the profile).
  double yawRate(double t) const;
  double duration() const {
    return interval_ * static_cast<double>(samples_.empty() ? 0 : samples_.size() - 1);
  }
  double interval() const { return interval_; }
  const std::vector<double>& samples() const { return samples_; }
  bool empty() const { return samples_.empty(); }
  /// Largest |rate| and |rate change|/interval over the samples [rad/s], [rad/s²].
  double maxRate() const;
  double maxAcceleration() const;

 private:
  double interval_ = 0.01;
  std::vector<double> samples_;
};

/// Wraps an angle to (−π, π] [rad].
double wrapAngle(double angle);

/// Yaw that turns toward the direction of horizontal travel of `trajectory` (held where the horizontal
/// speed is below `config.heading_min_speed`), starting from `start_yaw` turning at `start_rate`, and
/// toward `final_yaw` where one is given and the vehicle is slow or near the end. The tracking law is
/// time-optimal bang-bang (rate ≤ ξ̇_m, rate change ≤ ξ̈_m per second), so both limits hold exactly.
YawProfile planYaw(const MinSnapTrajectory& trajectory, double start_yaw, double start_rate,
                   std::optional<double> final_yaw, const PlanningConfig& config);

}  // namespace glassnav

// planYaw's definition needs the complete MinSnapTrajectory: the definitions of this header come at the end
// of min_snap.hpp, which includes this header at its top and is included here.
#include "glassnav/planning/min_snap.hpp"
