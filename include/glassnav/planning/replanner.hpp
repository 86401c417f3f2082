#pragma once
/// @file
/// The standard trajectory of subsec:navigation: A* on the inflated map → line-of-sight pruning →
/// minimum-snap with time allocation → sampled collision check; a segment that hits the map gets the
/// midpoint of its A* sub-path as an extra waypoint and the problem is solved again; when
/// `max_insertions` do not clear it, the trajectory stops at every waypoint (straight legs along the
/// collision-free path). Yaw faces the direction of travel within its limits.

#include "glassnav/planning/collision_checker.hpp"
#include "glassnav/planning/path_search.hpp"
#include "glassnav/planning/time_allocation.hpp"

#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// State of the vehicle where a plan starts.
struct VehicleState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< [m/s²]
  double yaw = 0.0;                                        ///< [rad]
  double yaw_rate = 0.0;                                   ///< [rad/s]
};

/// How a plan ends.
struct GoalOptions {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< velocity at the goal [m/s]
  std::optional<double> yaw;  ///< yaw at the goal; unset: face the travel direction [rad]
};

/// Outcome of one replan.
struct ReplanResult {
  PlanStatus status = PlanStatus::NoPath;  ///< Ok or why not
  MinSnapTrajectory trajectory;            ///< with yaw; set for Ok and for InCollision (last attempt)
  std::vector<Eigen::Vector3d> path;       ///< A* path [m]
  std::vector<Eigen::Vector3d>
      waypoints;                  ///< waypoints of `trajectory` after pruning, insertion, splitting [m]
  long expansions = 0;            ///< A* expansions [-]
  int insertions = 0;             ///< waypoints inserted to clear collisions [-]
  bool stop_and_go = false;  ///< insertions did not clear the map: the trajectory stops at every waypoint
  int evaluations = 0;            ///< NLopt evaluations over all attempts [-]
  double max_velocity = 0.0;      ///< sampled [m/s]
  double max_acceleration = 0.0;  ///< sampled [m/s²]
  std::optional<double> collision_time;  ///< InCollision: first colliding sample [s]
  std::string message;                   ///< why it failed, empty when ok

  bool ok() const { return status == PlanStatus::Ok; }
};

/// Composes PathSearch and generateTrajectory against one CollisionChecker (kept by reference; it
/// must outlive the replanner and may change between calls, e.g. a map that keeps growing).
class Replanner {
 public:
  explicit Replanner(const CollisionChecker& checker, PlanningConfig config = {});

  /// Plan from `start` to `goal` [m].
  ReplanResult plan(const VehicleState& start, const Eigen::Vector3d& goal, const GoalOptions& options = {});
  /// Plan from `start` through every point of `goals` in order (each is passed exactly).
  ReplanResult planThrough(const VehicleState& start, const std::vector<Eigen::Vector3d>& goals,
                           const GoalOptions& options = {});

  /// Earliest sample time [s] at which `trajectory` is not free (samples every
  /// config.search.check_step / v_m seconds from `t_begin`), or nothing.
  std::optional<double> firstCollision(const MinSnapTrajectory& trajectory, double t_begin = 0.0) const;

  const PlanningConfig& config() const { return config_; }
  const CollisionChecker& checker() const { return checker_; }

 private:
  // The last resort after max_insertions: rest at every waypoint; nothing when it collides too.
  std::optional<TrajectoryResult> stopAndGo(const std::vector<Eigen::Vector3d>& points,
                                            const EndpointDerivatives& begin, const EndpointDerivatives& finish,
                                            int& evaluations) const;

  const CollisionChecker& checker_;
  PlanningConfig config_;
  PathSearch search_;
};

}  // namespace glassnav
