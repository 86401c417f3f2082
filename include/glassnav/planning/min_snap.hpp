#pragma once
/// @file
/// Minimum-snap trajectories: piecewise 7th-order polynomials in x, y, z through waypoints, minimising
/// ∫‖d⁴p/dt⁴‖² dt for given segment durations. Solved in closed form (Richter et al. 2013): the free
/// derivatives (velocity, acceleration, jerk) at interior waypoints and the jerk at both ends are the
/// unknowns of a symmetric positive definite banded system (half-bandwidth 5), factored once by banded
/// Cholesky and solved for the three axes, so the cost grows linearly with the number of segments.

#include "glassnav/planning/yaw.hpp"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace glassnav {

/// Velocity and acceleration at one end of a trajectory (the position is the waypoint).
struct EndpointDerivatives {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< [m/s²]
};

/// One polynomial piece: p(t) = Σ_k coefficients.col(k) · t^k in local time t ∈ [0, duration].
struct PolynomialSegment {
  double duration = 0.0;                                                           ///< T [s]
  Eigen::Matrix<double, 3, 8> coefficients = Eigen::Matrix<double, 3, 8>::Zero();  ///< rows x, y, z [m/s^k]
};

/// Scratch memory of MinSnapTrajectory::solve: kept across the solves of one problem size (an
/// optimiser's evaluations), it lets them allocate nothing. Holds no state between calls.
class MinSnapWorkspace {
  friend class MinSnapTrajectory;
  std::vector<double> band_;                                            // the banded system
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> unknowns_;  // right-hand sides, then solution
};

/// A piecewise polynomial position trajectory, with an optional yaw profile.
class MinSnapTrajectory {
 public:
  MinSnapTrajectory() = default;
  /// Takes segments as they are (each duration must be finite and > 0).
  explicit MinSnapTrajectory(std::vector<PolynomialSegment> segments);

  /// The minimum-snap trajectory through `waypoints` (M+1 points) with `durations` (M values [s] > 0).
  /// Positions are met exactly at segment ends; derivatives 1…6 are continuous at interior waypoints;
  /// start and end velocity/acceleration are as given and the jerk there is free (snap = 0 there, the
  /// natural boundary condition). Throws glassnav::Error for mismatched sizes or non-finite input.
  static MinSnapTrajectory solve(const std::vector<Eigen::Vector3d>& waypoints,
                                 const std::vector<double>& durations, const EndpointDerivatives& start = {},
                                 const EndpointDerivatives& end = {});
  /// The same solve into `out`, reusing its memory and `workspace`'s (bit-identical to the above; `out`
  /// loses its yaw profile, and is unspecified when this throws).
  static void solve(const std::vector<Eigen::Vector3d>& waypoints, const std::vector<double>& durations,
                    const EndpointDerivatives& start, const EndpointDerivatives& end, MinSnapTrajectory& out,
                    MinSnapWorkspace& workspace);

  /// A straight segment from `from` at constant velocity `velocity` for `duration` [s].
  static MinSnapTrajectory constantVelocity(const Eigen::Vector3d& from, const Eigen::Vector3d& velocity,
                                            double duration);

  /// d^order p / dt^order at t [m/s^order]; t is clamped to [0, duration()]. order in [0, 7].
  Eigen::Vector3d derivative(double t, int order) const;
  Eigen::Vector3d position(double t) const { return derivative(t, 0); }      ///< [m]
  Eigen::Vector3d velocity(double t) const { return derivative(t, 1); }      ///< [m/s]
  Eigen::Vector3d acceleration(double t) const { return derivative(t, 2); }  ///< [m/s²]
  Eigen::Vector3d jerk(double t) const { return derivative(t, 3); }          ///< [m/s³]
  Eigen::Vector3d snap(double t) const { return derivative(t, 4); }          ///< [m/s⁴]

  /// Yaw at t [rad]: the yaw profile where one was set, else 0.
  double yaw(double t) const { return yaw_ ? yaw_->yaw(t) : 0.0; }
  /// Yaw rate at t [rad/s]: from the yaw profile, else 0.
  double yawRate(double t) const { return yaw_ ? yaw_->yawRate(t) : 0.0; }
  void setYaw(YawProfile profile) { yaw_ = std::move(profile); }
  const std::optional<YawProfile>& yawProfile() const { return yaw_; }

  double duration() const { return total_duration_; }  ///< [s]
  bool empty() const { return segments_.empty(); }
  const std::vector<PolynomialSegment>& segments() const { return segments_; }
  /// Start time of segment i in trajectory time [s].
  double segmentStart(size_t i) const { return starts_.at(i); }
  /// Index of the segment that contains t (the later one at a boundary) and the local time there.
  std::pair<size_t, double> locate(double t) const;

  /// ∫‖snap‖² dt over the whole trajectory, exact from the coefficients [m²/s⁷].
  double snapCost() const;
  /// Arc length, Gauss–Legendre quadrature of the speed (8 nodes on quarter segments) [m].
  double length() const;
  /// Largest ‖velocity‖ / ‖acceleration‖ over samples every `interval` [s] plus segment ends.
  double maxVelocity(double interval = 0.01) const;      ///< [m/s]
  double maxAcceleration(double interval = 0.01) const;  ///< [m/s²]

 private:
  std::vector<PolynomialSegment> segments_;
  std::vector<double> starts_;
  double total_duration_ = 0.0;
  std::optional<YawProfile> yaw_;
  void index();  // starts_ and total_duration_ from segments_, which it checks
  double maxNorm(int order, double interval) const;
};

namespace detail {
/// The symmetric 8×8 matrix H with ∫₀¹ (p⁗(τ))² dτ = dᵀ H d for the unit-interval polynomial whose end
/// derivatives are d = (p, p', p'', p''') at τ = 0 then at τ = 1. Exposed for tests.
const Eigen::Matrix<double, 8, 8>& unitHermiteSnapCost();
/// Coefficients of the unit-interval polynomial from its end derivatives (inverse of the end map).
const Eigen::Matrix<double, 8, 8>& unitHermiteInverse();
}  // namespace detail

}  // namespace glassnav

#include "glassnav/planning/detail/min_snap_impl.hpp"
#include "glassnav/planning/detail/yaw_impl.hpp"
