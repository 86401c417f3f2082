#pragma once
/// @file
/// Time allocation for minimum-snap trajectories: long legs are split, a trapezoidal velocity profile
/// gives the first durations, NLopt refines them (snap cost + time weight, feasibility against v_m and
/// a_m), and the result is checked by sampling and time-scaled until the limits hold.

#include "glassnav/planning/min_snap.hpp"
#include "glassnav/planning/planning_config.hpp"

#include <string>
#include <vector>

namespace glassnav {

/// A generated trajectory with what it took to make it.
struct TrajectoryResult {
  PlanStatus status = PlanStatus::Infeasible;  ///< Ok, or Infeasible with `message`
  MinSnapTrajectory trajectory;                ///< meaningful when ok()
  std::vector<Eigen::Vector3d> waypoints;      ///< waypoints after splitting long legs [m]
  std::vector<int> leg_of_segment;             ///< for each segment, the index of the input leg it lies on
  double max_velocity = 0.0;                   ///< sampled ‖v‖ maximum [m/s]
  double max_acceleration = 0.0;               ///< sampled ‖a‖ maximum [m/s²]
  bool within_limits = false;                  ///< max_velocity ≤ v_m and max_acceleration ≤ a_m
  double initial_duration = 0.0;  ///< total of the trapezoidal start (see TimeAllocationConfig) [s]
  int evaluations = 0;            ///< NLopt objective evaluations [-]
  int scaling_iterations = 0;     ///< rounds of the final limit check [-]
  std::string message;            ///< why it failed, empty when ok

  bool ok() const { return status == PlanStatus::Ok; }
};

/// Splits every leg longer than `max_length` [m] into equal pieces. `leg_of_segment`, when given,
/// receives the input leg of each output segment. Throws glassnav::Error for non-finite input.
std::vector<Eigen::Vector3d> splitLongLegs(const std::vector<Eigen::Vector3d>& waypoints, double max_length,
                                           std::vector<int>* leg_of_segment = nullptr);

/// Durations of a velocity profile along the polyline: speed at most v_m, slower at corners
/// (v_m·(1 + cos θ)/2 for a turn by θ, at least `corner_speed_fraction`·v_m, see
/// TimeAllocationConfig::corner_speed_fraction), start and end at the given speeds, accelerating at a_m
/// (forward and backward passes), trapezoidal within each segment; no duration below `min_duration` [s].
std::vector<double> trapezoidalDurations(const std::vector<Eigen::Vector3d>& waypoints, double start_speed,
                                         double end_speed, const DynamicLimits& limits, double min_duration,
                                         double corner_speed_fraction = 0.2);

/// The full pipeline: split, trapezoid, NLopt refinement, sampled limit check with time scaling.
/// Consecutive waypoints closer than 1 µm are merged first (a zero-length leg has no duration).
/// Infeasible when the start already exceeds the limits or the scaling does not converge.
/// Throws glassnav::Error for invalid input (fewer than 2 waypoints, non-finite values, bad config).
TrajectoryResult generateTrajectory(const std::vector<Eigen::Vector3d>& waypoints,
                                    const EndpointDerivatives& start, const EndpointDerivatives& end,
                                    const DynamicLimits& limits, const TimeAllocationConfig& config = {});

/// Fixed durations: exactly one segment per leg, no splitting, no scaling; the limits are only
/// measured (`within_limits`), status is Ok.
TrajectoryResult solveWithDurations(const std::vector<Eigen::Vector3d>& waypoints,
                                    const std::vector<double>& durations, const EndpointDerivatives& start,
                                    const EndpointDerivatives& end, const DynamicLimits& limits,
                                    double check_interval = 0.01);

}  // namespace glassnav
