#pragma once
// Definitions of min_snap.hpp, included at its end (header-only: glassnav::min_snap).

#include "glassnav/planning/min_snap.hpp"

#include "glassnav/error.hpp"
#include "glassnav/planning/detail/banded_cholesky.hpp"
#include "glassnav/planning/detail/hermite_tables.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace glassnav {

namespace detail {

inline constexpr int kOrder = 8;  // coefficients per axis and segment (degree 7)

// n!/(n−k)!, tabulated for the degrees used here (n, k < 8).
inline constexpr std::array<std::array<double, 8>, 8> kFalling = [] {
  std::array<std::array<double, 8>, 8> t{};
  for (int n = 0; n < 8; ++n)
    for (int k = 0; k < 8; ++k) {
      double f = 1.0;
      for (int i = 0; i < k; ++i) f *= n - i;
      t[n][k] = f;
    }
  return t;
}();

inline double fallingFactorial(int n, int k) {
  return kFalling[n][k];
}

// Row of the map from unit-interval coefficients to the order-th derivative at τ.
inline Eigen::Matrix<double, 1, 8> derivativeRow(int order, double tau) {
  Eigen::Matrix<double, 1, 8> r = Eigen::Matrix<double, 1, 8>::Zero();
  for (int n = order; n < kOrder; ++n) r(n) = fallingFactorial(n, order) * std::pow(tau, n - order);
  return r;
}

inline bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

// The two unit-interval matrices: tables (hermite_tables.hpp), not computed here.
inline const Eigen::Matrix<double, 8, 8>& unitHermiteInverse() {
  static const Eigen::Matrix<double, 8, 8> inv =
      Eigen::Map<const Eigen::Matrix<double, 8, 8, Eigen::RowMajor>>(kUnitHermiteInverse);
  return inv;
}

inline const Eigen::Matrix<double, 8, 8>& unitHermiteSnapCost() {
  static const Eigen::Matrix<double, 8, 8> h =
      Eigen::Map<const Eigen::Matrix<double, 8, 8, Eigen::RowMajor>>(kUnitHermiteSnapCost);
  return h;
}

}  // namespace detail

inline MinSnapTrajectory::MinSnapTrajectory(std::vector<PolynomialSegment> segments)
    : segments_(std::move(segments)) {
  index();
}

inline void MinSnapTrajectory::index() {
  starts_.clear();
  total_duration_ = 0.0;
  starts_.reserve(segments_.size());
  for (size_t i = 0; i < segments_.size(); ++i) {
    const double t = segments_[i].duration;
    if (!std::isfinite(t) || !(t > 0))
      fail("MinSnapTrajectory: segment ", i, " duration must be finite and > 0 s (got ", t, ")");
    if (!segments_[i].coefficients.allFinite())
      fail("MinSnapTrajectory: segment ", i, " has non-finite coefficients");
    starts_.push_back(total_duration_);
    total_duration_ += t;
  }
}

namespace detail {

using SnapSystem = detail::BandedCholesky;
using SnapRhs = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

inline void checkSolveInput(const std::vector<Eigen::Vector3d>& waypoints,
                            const std::vector<double>& durations, const EndpointDerivatives& start,
                            const EndpointDerivatives& end) {
  if (waypoints.size() < 2)
    fail("MinSnapTrajectory::solve: need at least 2 waypoints (got ", waypoints.size(), ")");
  if (durations.size() + 1 != waypoints.size())
    fail("MinSnapTrajectory::solve: ", waypoints.size(), " waypoints need ", waypoints.size() - 1,
         " durations (got ", durations.size(), ")");
  for (size_t i = 0; i < waypoints.size(); ++i)
    if (!finite(waypoints[i])) fail("MinSnapTrajectory::solve: waypoint ", i, " is not finite");
  for (size_t i = 0; i < durations.size(); ++i)
    if (!std::isfinite(durations[i]) || !(durations[i] > 0))
      fail("MinSnapTrajectory::solve: duration ", i, " must be finite and > 0 s (got ", durations[i], ")");
  if (!finite(start.velocity) || !finite(start.acceleration) || !finite(end.velocity) ||
      !finite(end.acceleration))
    fail("MinSnapTrajectory::solve: start/end velocity and acceleration must be finite");
}

// The problem and where its unknowns sit: jerk at the start; velocity, acceleration, jerk at interior
// waypoints; jerk at the end. Neighbouring waypoints couple, so |i − j| ≤ 5.
struct SnapProblem {
  const std::vector<Eigen::Vector3d>& waypoints;
  const std::vector<double>& durations;
  const EndpointDerivatives& start;
  const EndpointDerivatives& end;
  int m;  // segments

  // Unknown of derivative d at waypoint k, or −1 where it is given.
  int index(int k, int d) const {
    if (k == 0) return d == 3 ? 0 : -1;
    if (k == m) return d == 3 ? 1 + 3 * (m - 1) : -1;
    return d >= 1 ? 1 + 3 * (k - 1) + (d - 1) : -1;
  }
  Eigen::Vector3d fixedValue(int k, int d) const {
    if (d == 0) return waypoints[k];
    const EndpointDerivatives& e = k == 0 ? start : end;
    return d == 1 ? e.velocity : e.acceleration;
  }
};

// Segment i costs T⁻⁷ (S d)ᵀ H₁ (S d) with S = diag(1, T, T², T³, 1, T, T², T³); entry (a, b) is
// w·H₁(a, b)·S_a·S_b, multiplied in that order.
struct SegmentScale {
  double t;                     // T
  std::array<double, 8> power;  // T^k, k = 0…7, by repeated multiplication
  double w;                     // T⁻⁷

  explicit SegmentScale(double duration) : t(duration) {
    power[0] = 1.0;
    for (int k = 1; k < kOrder; ++k) power[k] = power[k - 1] * t;
    w = 1.0 / (power[3] * power[3] * t);
  }
  // All 64 entries at once (vectorised), each with the three products in the order above.
  Eigen::Matrix<double, 8, 8> cost() const {
    Eigen::Array<double, 8, 1> s;
    s << 1.0, power[1], power[2], power[3], 1.0, power[1], power[2], power[3];
    return ((w * detail::unitHermiteSnapCost().array()).colwise() * s).rowwise() * s.transpose();
  }
};

// Adds segment i's cost: the terms between unknowns to the lower band, those with a given value to
// the right-hand side. Any segment; interior ones take the faster path below.
inline void addSegment(const SnapProblem& p, int i, const Eigen::Matrix<double, 8, 8>& h, SnapSystem& system,
                       SnapRhs& rhs) {
  std::array<int, 8> g;
  std::array<Eigen::Vector3d, 8> fixed;
  for (int l = 0; l < 8; ++l) {
    g[l] = p.index(i + l / 4, l % 4);
    if (g[l] < 0) fixed[l] = p.fixedValue(i + l / 4, l % 4);
  }
  for (int a = 0; a < 8; ++a) {
    if (g[a] < 0) continue;
    for (int b = 0; b < 8; ++b) {
      if (g[b] < 0)
        rhs.row(g[a]) -= h(a, b) * fixed[b].transpose();
      else if (g[b] <= g[a])
        system.at(g[a], g[b]) += h(a, b);
    }
  }
}

// A segment between two interior waypoints: the positions (local 0 and 4) are given, the other six
// are the unknowns base … base + 5 in local order. The same sums as addSegment, in the same order.
inline void addInteriorSegment(const SnapProblem& p, int i, const Eigen::Matrix<double, 8, 8>& h,
                               SnapSystem& system, SnapRhs& rhs) {
  static constexpr std::array<int, 6> kFree{1, 2, 3, 5, 6, 7};
  const int base = p.index(i, 1);
  const Eigen::Vector3d& p0 = p.waypoints[i];
  const Eigen::Vector3d& p1 = p.waypoints[i + 1];
  double* band = &system.at(base, base);  // row base + r starts at band + r·kWidth
  double* r = rhs.data() + 3 * base;
  for (int ra = 0; ra < 6; ++ra) {
    const int a = kFree[ra];
    for (int c = 0; c < 3; ++c) r[3 * ra + c] -= h(a, 0) * p0[c];
    for (int c = 0; c < 3; ++c) r[3 * ra + c] -= h(a, 4) * p1[c];
    for (int rb = 0; rb <= ra; ++rb) band[ra * SnapSystem::kWidth + (ra - rb)] += h(a, kFree[rb]);
  }
}

// End derivatives of segment i, scaled by S: rows p, T·v, T²·a, T³·j at its start, then at its end.
inline Eigen::Matrix<double, 8, 3> scaledEnds(const SnapProblem& p, int i, const SegmentScale& s,
                                              const SnapRhs& rhs) {
  Eigen::Matrix<double, 8, 3> x;
  const bool interior = i > 0 && i + 1 < p.m;
  for (int l = 0; l < 8; ++l) {
    const int k = i + l / 4, d = l % 4;
    if (d == 0) {
      x.row(l) = p.waypoints[k].transpose();  // S_0 = 1
    } else if (interior) {
      x.row(l) = s.power[d] * rhs.row(p.index(i, 1) + 3 * (l / 4) + d - 1);
    } else {
      const int gi = p.index(k, d);
      const Eigen::Vector3d value = gi < 0 ? p.fixedValue(k, d) : Eigen::Vector3d(rhs.row(gi).transpose());
      x.row(l) = s.power[d] * value.transpose();
    }
  }
  return x;
}

// Coefficients of segment i from its solved end derivatives: in τ = t / T they are H⁻¹ x, whose
// first four are x over k! exactly (so p(0) is the waypoint to the last bit rather than up to the
// round-off of the inverse); only the last four need the product. Then c_k = (·) / T^k.
inline void segmentFrom(const SnapProblem& p, int i, const SegmentScale& s, const SnapRhs& rhs,
                        PolynomialSegment& out) {
  const Eigen::Matrix<double, 8, 3> x = scaledEnds(p, i, s, rhs);
  const Eigen::Matrix<double, 4, 3> high = detail::unitHermiteInverse().bottomRows<4>().lazyProduct(x);
  out.duration = s.t;
  auto& c = out.coefficients;
  c.col(0) = x.row(0).transpose();               // /0! /T⁰
  c.col(1) = x.row(1).transpose() / s.power[1];  // /1!
  c.col(2) = (0.5 * x.row(2).transpose()) / s.power[2];
  c.col(3) = (x.row(3).transpose() / 6.0) / s.power[3];
  for (int k = 4; k < kOrder; ++k) c.col(k) = high.row(k - 4).transpose() / s.power[k];
}

}  // namespace detail

inline MinSnapTrajectory MinSnapTrajectory::solve(const std::vector<Eigen::Vector3d>& waypoints,
                                                  const std::vector<double>& durations,
                                                  const EndpointDerivatives& start,
                                                  const EndpointDerivatives& end) {
  MinSnapTrajectory out;
  MinSnapWorkspace workspace;
  solve(waypoints, durations, start, end, out, workspace);
  return out;
}

inline void MinSnapTrajectory::solve(const std::vector<Eigen::Vector3d>& waypoints,
                                     const std::vector<double>& durations, const EndpointDerivatives& start,
                                     const EndpointDerivatives& end, MinSnapTrajectory& out,
                                     MinSnapWorkspace& workspace) {
  detail::checkSolveInput(waypoints, durations, start, end);
  const int m = static_cast<int>(durations.size());
  const detail::SnapProblem problem{waypoints, durations, start, end, m};
  const int n = 3 * (m - 1) + 2;
  detail::SnapSystem system(n, std::move(workspace.band_));
  detail::SnapRhs& rhs = workspace.unknowns_;
  rhs.setZero(n, 3);
  for (int i = 0; i < m; ++i) {
    const Eigen::Matrix<double, 8, 8> h = detail::SegmentScale(durations[i]).cost();
    if (i > 0 && i + 1 < m)
      detail::addInteriorSegment(problem, i, h, system, rhs);
    else
      detail::addSegment(problem, i, h, system, rhs);
  }
  const bool factored = system.factor();
  if (factored) system.solve(rhs);
  workspace.band_ = std::move(system).release();
  if (!factored)
    fail("MinSnapTrajectory::solve: the snap system is not positive definite (durations too extreme?)");

  out.segments_.resize(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i)  // the scale again rather than stored: the same products, no allocation
    detail::segmentFrom(problem, i, detail::SegmentScale(durations[i]), rhs, out.segments_[i]);
  out.yaw_.reset();
  out.index();
}

inline MinSnapTrajectory MinSnapTrajectory::constantVelocity(const Eigen::Vector3d& from,
                                                             const Eigen::Vector3d& velocity,
                                                             double duration) {
  PolynomialSegment s;
  s.duration = duration;
  s.coefficients.col(0) = from;
  s.coefficients.col(1) = velocity;
  return MinSnapTrajectory({s});
}

inline std::pair<size_t, double> MinSnapTrajectory::locate(double t) const {
  if (segments_.empty()) fail("MinSnapTrajectory: the trajectory is empty");
  if (!(t > 0)) return {0, 0.0};
  if (t >= total_duration_) return {segments_.size() - 1, segments_.back().duration};
  const auto it = std::upper_bound(starts_.begin(), starts_.end(), t);
  const size_t i = static_cast<size_t>(it - starts_.begin()) - 1;
  return {i, std::min(t - starts_[i], segments_[i].duration)};
}

inline Eigen::Vector3d MinSnapTrajectory::derivative(double t, int order) const {
  if (order < 0 || order >= detail::kOrder)
    fail("MinSnapTrajectory::derivative: order must be in [0, 7] (got ", order, ")");
  const auto [i, tl] = locate(t);
  const auto& c = segments_[i].coefficients;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (int k = detail::kOrder - 1; k >= order; --k)
    r = r * tl + detail::fallingFactorial(k, order) * c.col(k);
  return r;
}

inline double MinSnapTrajectory::snapCost() const {
  // ∫₀ᵀ snap² = Σ_{k,l ≥ 4} k!/(k−4)! · l!/(l−4)! · c_k·c_l · T^(k+l−7) / (k+l−7).
  static const std::array<std::array<double, 4>, 4> w = [] {
    std::array<std::array<double, 4>, 4> m{};
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 4; ++l)
        m[k][l] = detail::fallingFactorial(k + 4, 4) * detail::fallingFactorial(l + 4, 4) / (k + l + 1);
    return m;
  }();
  double cost = 0.0;
  for (const auto& s : segments_) {
    std::array<double, 7> tp;  // T^1 … T^7
    tp[0] = s.duration;
    for (int i = 1; i < 7; ++i) tp[i] = tp[i - 1] * s.duration;
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 4; ++l)
        cost += w[k][l] * s.coefficients.col(k + 4).dot(s.coefficients.col(l + 4)) * tp[k + l];
  }
  return cost;
}

inline double MinSnapTrajectory::length() const {
  static constexpr std::array<double, 8> x{-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                           -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                           0.7966664774136267,  0.9602898564975363};
  static constexpr std::array<double, 8> w{0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                           0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                           0.2223810344533745, 0.1012285362903763};
  double total = 0.0;
  for (size_t i = 0; i < segments_.size(); ++i) {
    const double quarter = segments_[i].duration / 4.0;
    for (int q = 0; q < 4; ++q)
      for (int k = 0; k < 8; ++k) {
        const double t = starts_[i] + quarter * (q + 0.5 * (x[k] + 1.0));
        total += 0.5 * quarter * w[k] * velocity(t).norm();
      }
  }
  return total;
}

inline double MinSnapTrajectory::maxNorm(int order, double interval) const {
  if (!(interval > 0)) fail("MinSnapTrajectory: sampling interval must be > 0 s (got ", interval, ")");
  double best = 0.0;
  std::vector<double> values;
  for (size_t i = 0; i < segments_.size(); ++i) {
    const double t = segments_[i].duration;
    // At most a million samples a segment: memory and time stay bounded for any duration, and the
    // golden-section refinement below still finds a peak between samples.
    const int n = static_cast<int>(std::clamp(std::ceil(t / interval), 2.0, 1e6));
    // Derivative coefficients once per segment, then Horner per sample.
    Eigen::Matrix<double, 3, 8> d = Eigen::Matrix<double, 3, 8>::Zero();
    for (int k = order; k < detail::kOrder; ++k)
      d.col(k - order) = detail::fallingFactorial(k, order) * segments_[i].coefficients.col(k);
    const int degree = detail::kOrder - 1 - order;
    auto norm2 = [&](double tl) {
      Eigen::Vector3d r = d.col(degree);
      for (int k = degree - 1; k >= 0; --k) r = r * tl + d.col(k);
      return r.squaredNorm();
    };
    values.resize(n + 1);
    for (int s = 0; s <= n; ++s) values[s] = norm2(t * s / n);
    for (int s = 0; s <= n; ++s) {
      best = std::max(best, values[s]);
      // Refine interior local maxima by golden-section search, so that a peak between samples is not
      // underestimated (the limit check must not pass a trajectory that exceeds the limit).
      // A peak just inside a segment end shows as a maximum at the end sample: refine one-sided there.
      if ((s > 0 && values[s] < values[s - 1]) || (s < n && values[s] < values[s + 1])) continue;
      double a = t * std::max(0, s - 1) / n, b = t * std::min(n, s + 1) / n;
      constexpr double g = 0.6180339887498949;
      double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = norm2(x1), f2 = norm2(x2);
      for (int it = 0; it < 40 && b - a > 1e-12 * (1 + t); ++it) {
        if (f1 > f2) {
          b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = norm2(x1);
        } else {
          a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = norm2(x2);
        }
      }
      best = std::max({best, f1, f2});
    }
  }
  return std::sqrt(best);
}

inline double MinSnapTrajectory::maxVelocity(double interval) const {
  return maxNorm(1, interval);
}
inline double MinSnapTrajectory::maxAcceleration(double interval) const {
  return maxNorm(2, interval);
}

}  // namespace glassnav
