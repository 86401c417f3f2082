#pragma once
/// @file
/// Stopping and holding: what the navigator commands when no feasible path remains
/// (subsec:exp_two_glass: "the vehicle stops and hovers safely") or when its goal is dropped.

#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/planning/collision_checker.hpp"
#include "glassnav/planning/motion_planner.hpp"
#include "glassnav/planning/replanner.hpp"

#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// A trajectory that holds `position` [m] at `yaw` [rad] (zero velocity) for `duration` [s] and, since
/// trajectories clamp their time, for ever after.
MinSnapTrajectory holdTrajectory(const Eigen::Vector3d& position, double yaw, double duration = 1.0);

/// A planned stop.
struct StopPlan {
  MinSnapTrajectory trajectory;                             ///< ends at rest at `stop_position`
  Eigen::Vector3d stop_position = Eigen::Vector3d::Zero();  ///< where the vehicle comes to rest [m]
  bool verified_free = false;  ///< every sample was free in the checker (true when no checker was given)
  bool within_limits = false;  ///< the braking respects v_m and a_m (false only for the last-resort hold)
  std::string message;         ///< what was done, for logs
};

/// Brings the vehicle to rest from `state`: below `rest_speed` [m/s] a hold where it is; otherwise one
/// closed-form minimum-snap braking segment along the direction of travel, ending at rest, over
/// config.braking's distances and durations (by default 1.5, 2, 3 or 4 times v²/(2·a_m) in 1 to 2.2 times
/// the constant-deceleration time). The first candidate within
/// v_m and a_m whose samples every `check_step` [m] are free in `checker` (when given) is taken, else
/// the first within the limits, else the one exceeding them least (within_limits false). Holds the
/// stop position afterwards at the current yaw. Bounded work: at most 16 candidate segments.
StopPlan planStop(const VehicleState& state, const PlanningConfig& config, const CollisionChecker* checker,
                  double rest_speed = 0.05, double check_step = 0.05);

/// The braking of planStop toward directions turned off the direction of travel about the world z axis,
/// by each of `angles` [rad] to either side in turn: the first candidate within v_m and a_m whose samples
/// are free in `checker`, or nothing (also at rest, and when travelling straight up or down). A stop
/// straight on that would come nearer to a surface, or reach unobserved space, may still end in verified
/// space turned away from it.
std::optional<StopPlan> planVeeringStop(const VehicleState& state, const PlanningConfig& config,
                                        const CollisionChecker& checker, const std::vector<double>& angles,
                                        double rest_speed = 0.05, double check_step = 0.05);

/// planStop against `checker`; when its braking path is not verified free, a stop that `planner` plans
/// (MotionPlanner::planStopAt, collision-checked) to the braking point, else back to the current
/// position, where that point is free in `checker` (message "a planned stop"). The time spent in the
/// planner is added to `planning_seconds` [s]. Used alike by the navigator and the contact-based baseline.
StopPlan brakeToRest(const VehicleState& state, const CollisionChecker& checker, MotionPlanner& planner,
                     double rest_speed, double& planning_seconds);

/// Distance from `p` [m] to the nearest occupied (or glass) voxel centre of `map`, searched up to
/// `limit` [m] (returned when nothing is nearer).
double voxelClearance(const VolumetricMap& map, const Eigen::Vector3d& p, double limit);

/// How stepOutTarget searches.
struct StepOutConfig {
  /// How far beyond the map's collision radius a step out may go: the map's clearance round voxel
  /// centres is collision_radius + res/2, so two voxels leave it from anywhere the body fits [voxels].
  double reach_voxels = 2.0;
  /// The march step outward: half a voxel finds the nearest way out without skipping a voxel [voxels].
  double step_voxels = 0.5;

  /// Throws glassnav::Error naming the field and its value.
  void validate() const;
};

/// Where a vehicle at rest inside the map's clearance but physically clear steps out to, so that a plan
/// can start again. The map's clearance (collision_radius + res/2 round voxel centres) is wider than the
/// vehicle's sphere: braked to rest in it late, the vehicle is not in danger, yet no plan starts there.
/// Along each of the 26 lattice directions it marches outward in steps of `config.step_voxels`, up to
/// collision_radius + `config.reach_voxels`, while the sphere of `vehicle_radius` + res/2 stays clear of
/// mapped voxels; the first point `free` accepts is that direction's candidate; the nearest wins, ties by
/// clearance. Nothing when the vehicle is really too close (inside that sphere) or no direction leads out.
std::optional<Eigen::Vector3d> stepOutTarget(const VolumetricMap& map, const CollisionChecker& free,
                                             const Eigen::Vector3d& position, double vehicle_radius,
                                             const StepOutConfig& config = StepOutConfig{});

}  // namespace glassnav
