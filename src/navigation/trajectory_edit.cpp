// Trajectory edits the navigator applies before it commits a plan: a slice of a trajectory as its own
// trajectory, a turn on the spot, a turn to the first heading before moving, and that heading
// (committed_safety.hpp).
#include "glassnav/navigation/committed_safety.hpp"

#include "glassnav/error.hpp"
#include "glassnav/planning/yaw.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace glassnav {

namespace {

// Coefficients of p(a + s) in s, from those of p(t) (Taylor shift of a degree-7 polynomial).
Eigen::Matrix<double, 3, 8> shifted(const Eigen::Matrix<double, 3, 8>& c, double a) {
  Eigen::Matrix<double, 3, 8> out = Eigen::Matrix<double, 3, 8>::Zero();
  double binom[8][8] = {};
  for (int n = 0; n < 8; ++n) {
    binom[n][0] = 1.0;
    for (int k = 1; k <= n; ++k) binom[n][k] = binom[n - 1][k - 1] + (k < n ? binom[n - 1][k] : 0.0);
  }
  for (int j = 0; j < 8; ++j)
    for (int k = j; k < 8; ++k) out.col(j) += binom[k][j] * std::pow(a, k - j) * c.col(k);
  return out;
}

// `out` gets a yaw profile sampled every ~`interval` from `yaw_at(t)`, unwrapped so that it interpolates
// the short way between samples.
template <typename F>
void sampleYaw(MinSnapTrajectory& out, double interval, F&& yaw_at) {
  const int n = std::max(1, static_cast<int>(std::ceil(out.duration() / interval)));
  const double dt = out.duration() / n;
  std::vector<double> yaw;
  yaw.reserve(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double y = yaw_at(k * dt);
    yaw.push_back(yaw.empty() ? y : yaw.back() + wrapAngle(y - wrapAngle(yaw.back())));
  }
  out.setYaw(YawProfile(dt, std::move(yaw)));
}

}  // namespace

MinSnapTrajectory spliceTrajectory(const MinSnapTrajectory& trajectory, double tau0, double tau1,
                                   const MinSnapTrajectory& tail, double yaw_interval) {
  if (trajectory.empty() || tail.empty()) fail("spliceTrajectory: empty trajectory");
  tau0 = std::clamp(tau0, 0.0, trajectory.duration());
  tau1 = std::clamp(tau1, tau0, trajectory.duration());
  std::vector<PolynomialSegment> pieces;
  constexpr double kMin = 1e-6;  // [s] shorter remnants are dropped (the tail starts there anyway)
  for (size_t i = 0; i < trajectory.segments().size(); ++i) {
    const double s0 = trajectory.segmentStart(i), s1 = s0 + trajectory.segments()[i].duration;
    const double a = std::max(tau0, s0), b = std::min(tau1, s1);
    if (b - a < kMin) continue;
    PolynomialSegment p;
    p.duration = b - a;
    p.coefficients = shifted(trajectory.segments()[i].coefficients, a - s0);
    pieces.push_back(p);
  }
  const double head = tau1 - tau0;
  for (const PolynomialSegment& p : tail.segments()) pieces.push_back(p);
  MinSnapTrajectory out(std::move(pieces));
  sampleYaw(out, yaw_interval, [&](double t) { return t < head ? trajectory.yaw(tau0 + t) : tail.yaw(t - head); });
  return out;
}

namespace {

// Time-optimal rest-to-rest turn by `angle` [rad] (signed, not wrapped) within the yaw limits: a triangle
// or trapezoid rate profile. Returns its duration and the angle turned at t.
struct TurnProfile {
  double duration = 0.0;
  double abs_angle, sign, rate_limit, acc;
  bool triangle;
  TurnProfile(double angle, const DynamicLimits& limits)
      : abs_angle(std::abs(angle)), sign(angle < 0 ? -1.0 : 1.0), rate_limit(limits.max_yaw_rate),
        acc(limits.max_yaw_acceleration) {
    triangle = abs_angle <= rate_limit * rate_limit / acc;
    duration = triangle ? 2.0 * std::sqrt(abs_angle / acc) : abs_angle / rate_limit + rate_limit / acc;
  }
  double operator()(double t) const {
    const double peak = triangle ? std::sqrt(abs_angle * acc) : rate_limit;
    const double ta = peak / acc;
    double d;
    if (t <= ta) {
      d = 0.5 * acc * t * t;
    } else if (t <= duration - ta) {
      d = 0.5 * acc * ta * ta + peak * (t - ta);
    } else {
      const double r = duration - t;
      d = abs_angle - 0.5 * acc * r * r;
    }
    return sign * std::clamp(d, 0.0, abs_angle);
  }
};

PolynomialSegment holdSegment(const Eigen::Vector3d& position, double duration) {
  PolynomialSegment hold;
  hold.duration = duration;
  hold.coefficients.col(0) = position;
  return hold;
}

}  // namespace

MinSnapTrajectory turnFirst(const MinSnapTrajectory& trajectory, double start_yaw, const DynamicLimits& limits,
                            double yaw_interval) {
  if (trajectory.empty()) fail("turnFirst: empty trajectory");
  const TurnProfile turn(wrapAngle(trajectory.yaw(0.0) - start_yaw), limits);
  if (turn.duration < 1e-6) return trajectory;
  std::vector<PolynomialSegment> pieces{holdSegment(trajectory.position(0.0), turn.duration)};
  for (const PolynomialSegment& p : trajectory.segments()) pieces.push_back(p);
  MinSnapTrajectory out(std::move(pieces));
  sampleYaw(out, yaw_interval,
            [&](double t) { return t < turn.duration ? start_yaw + turn(t) : trajectory.yaw(t - turn.duration); });
  return out;
}

MinSnapTrajectory turnOnSpot(const Eigen::Vector3d& position, double start_yaw, double angle,
                             const DynamicLimits& limits, double yaw_interval) {
  if (!position.allFinite() || !std::isfinite(start_yaw) || !std::isfinite(angle))
    fail("turnOnSpot: position, start yaw and angle must be finite (got angle ", angle, " rad)");
  const TurnProfile turn(angle, limits);
  MinSnapTrajectory out({holdSegment(position, std::max(turn.duration, 1e-3))});
  // Sampled finely enough that the unwrapped profile never skips the way round: at most a quarter turn
  // between samples at the largest yaw rate.
  sampleYaw(out, std::min(yaw_interval, 0.5 * M_PI / limits.max_yaw_rate), [&](double t) { return start_yaw + turn(std::min(t, turn.duration)); });
  return out;
}

std::optional<double> firstHeading(const MinSnapTrajectory& trajectory, double min_distance,
                                   double sample_interval) {
  if (!(std::isfinite(min_distance) && min_distance > 0 && std::isfinite(sample_interval) && sample_interval > 0))
    fail("firstHeading: min_distance (", min_distance, " m) and sample_interval (", sample_interval,
         " s) must be finite and > 0");
  if (trajectory.empty()) return std::nullopt;
  const Eigen::Vector3d p0 = trajectory.position(0.0);
  const double dt = sample_interval;
  for (double t = dt;; t += dt) {
    const double ts = std::min(t, trajectory.duration());
    const Eigen::Vector3d d = trajectory.position(ts) - p0;
    if (std::hypot(d.x(), d.y()) >= min_distance) return std::atan2(d.y(), d.x());
    if (ts >= trajectory.duration()) return std::nullopt;
  }
}

}  // namespace glassnav
