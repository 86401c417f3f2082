#pragma once
// Definitions of yaw.hpp, included at the end of min_snap.hpp (header-only: glassnav::min_snap): planYaw
// needs the complete MinSnapTrajectory, and yaw.hpp ends by including min_snap.hpp.

#include "glassnav/planning/yaw.hpp"

#include "glassnav/error.hpp"
#include "glassnav/planning/min_snap.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

inline double wrapAngle(double angle) {
  // Within [−π, π] the remainder is the angle itself (quotient 0, ties to even): skip the libm call.
  double a = std::abs(angle) <= M_PI ? angle : std::remainder(angle, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

inline YawProfile::YawProfile(double interval, std::vector<double> yaw_unwrapped)
    : interval_(interval), samples_(std::move(yaw_unwrapped)) {
  if (!std::isfinite(interval) || !(interval > 0))
    fail("YawProfile: interval must be finite and > 0 s (got ", interval, ")");
  if (samples_.empty()) fail("YawProfile: needs at least one sample");
  for (size_t i = 0; i < samples_.size(); ++i)
    if (!std::isfinite(samples_[i])) fail("YawProfile: sample ", i, " is not finite");
}

inline YawProfile YawProfile::constant(double yaw, double duration) {
  if (!std::isfinite(duration) || duration < 0)
    fail("YawProfile::constant: duration must be >= 0 s (got ", duration, ")");
  return duration > 0 ? YawProfile(duration, {yaw, yaw}) : YawProfile(1.0, {yaw});
}

inline double YawProfile::yaw(double t) const {
  if (samples_.empty()) return 0.0;
  if (samples_.size() == 1 || !(t > 0)) return wrapAngle(samples_.front());
  const double s = t / interval_;
  const size_t k = std::min(static_cast<size_t>(s), samples_.size() - 2);
  const double f = std::min(1.0, s - static_cast<double>(k));
  return wrapAngle(samples_[k] + f * (samples_[k + 1] - samples_[k]));
}

inline double YawProfile::yawRate(double t) const {
  if (samples_.size() < 2 || t < 0 || t > duration()) return 0.0;
  const size_t k = std::min(static_cast<size_t>(t / interval_), samples_.size() - 2);
  return (samples_[k + 1] - samples_[k]) / interval_;
}

inline double YawProfile::maxRate() const {
  double m = 0.0;
  for (size_t k = 0; k + 1 < samples_.size(); ++k)
    m = std::max(m, std::abs(samples_[k + 1] - samples_[k]) / interval_);
  return m;
}

inline double YawProfile::maxAcceleration() const {
  double m = 0.0;
  for (size_t k = 0; k + 2 < samples_.size(); ++k)
    m = std::max(m,
                 std::abs(samples_[k + 2] - 2.0 * samples_[k + 1] + samples_[k]) / (interval_ * interval_));
  return m;
}

namespace detail {

// Time-optimal rotation time through |e| from rest to rest [s].
inline double turnTime(double e, double rate, double accel) {
  e = std::abs(e);
  return e <= rate * rate / accel ? 2.0 * std::sqrt(e / accel) : e / rate + rate / accel;
}

// trajectory.velocity(t) for t that never decrease: the segment found by stepping on from the last one
// rather than by bisection, the same local time and the same Horner sums (k·c_k is what
// fallingFactorial(k, 1)·c_k computes), so the same bits.
class VelocityCursor {
 public:
  explicit VelocityCursor(const MinSnapTrajectory& trajectory) : traj_(trajectory) {}
  Eigen::Vector3d operator()(double t) {
    const auto& segments = traj_.segments();
    size_t i = 0;
    double tl = 0.0;
    if (t >= traj_.duration()) {  // as locate(): the end of the last segment
      i = segments.size() - 1;
      tl = segments.back().duration;
    } else if (t > 0) {
      // locate() takes the last segment starting at or before t.
      while (i_ + 1 < segments.size() && traj_.segmentStart(i_ + 1) <= t) ++i_;
      i = i_;
      tl = std::min(t - traj_.segmentStart(i), segments[i].duration);
    }
    const auto& c = segments[i].coefficients;
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int k = kOrder - 1; k >= 1; --k) r = r * tl + static_cast<double>(k) * c.col(k);
    return r;
  }

 private:
  const MinSnapTrajectory& traj_;
  size_t i_ = 0;
};

}  // namespace detail

inline YawProfile planYaw(const MinSnapTrajectory& trajectory, double start_yaw, double start_rate,
                          std::optional<double> final_yaw, const PlanningConfig& config) {
  config.validate();
  if (!std::isfinite(start_yaw) || !std::isfinite(start_rate))
    fail("planYaw: start yaw and rate must be finite");
  if (final_yaw && !std::isfinite(*final_yaw)) fail("planYaw: final yaw must be finite");
  const double w_max = config.limits.max_yaw_rate, a_max = config.limits.max_yaw_acceleration;
  const double total = trajectory.empty() ? 0.0 : trajectory.duration();
  const int n = std::max(1, static_cast<int>(std::ceil(total / config.yaw_sample_interval)));
  const double dt = total > 0 ? total / n : config.yaw_sample_interval;
  // Finishing the turn to final_yaw may take longer than the trajectory: the vehicle then hovers.
  const int extra_max =
      final_yaw ? static_cast<int>(std::ceil((2.0 * M_PI / w_max + 2.0 * w_max / a_max) / dt)) : 0;

  std::vector<double> yaw;
  yaw.reserve(static_cast<size_t>(n + extra_max) + 1);
  yaw.push_back(start_yaw);
  double rate = std::clamp(start_rate, -w_max, w_max);
  double heading = start_yaw;
  detail::VelocityCursor velocity(trajectory);
  for (int k = 0; k < n + extra_max; ++k) {
    const double t = std::min(total, k * dt);
    const double y = yaw.back();
    if (!trajectory.empty() && k < n) {
      const Eigen::Vector3d v = velocity(t);
      if (std::hypot(v.x(), v.y()) > config.heading_min_speed) heading = std::atan2(v.y(), v.x());
    }
    double desired = heading;
    if (final_yaw) {
      const double remaining = total - t;
      if (k >= n ||
          remaining <= detail::turnTime(wrapAngle(*final_yaw - y), w_max, a_max) + std::abs(rate) / a_max)
        desired = *final_yaw;
    }
    const double e = wrapAngle(desired - y);
    if (k >= n && std::abs(e) < 1e-4 && std::abs(rate) <= a_max * dt) break;
    // Bang-bang: the fastest rate from which the remaining error can still be braked to rest.
    double target = std::copysign(std::min(w_max, std::sqrt(2.0 * a_max * std::abs(e))), e);
    if (std::abs(e) < a_max * dt * dt) target = e / dt;
    rate += std::clamp(target - rate, -a_max * dt, a_max * dt);
    rate = std::clamp(rate, -w_max, w_max);
    yaw.push_back(y + rate * dt);
  }
  return YawProfile(dt, std::move(yaw));
}

}  // namespace glassnav
