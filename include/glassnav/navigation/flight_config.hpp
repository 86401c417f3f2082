#pragma once
/// @file
/// The parameters every navigator flies with, in one block: the proposed Navigator (NavigatorConfig) and
/// the contact-based baseline (ContactBasedConfig) both derive from FlightConfig, so a baseline that
/// flies "as the navigator" takes the navigator's block with one assignment instead of copying fields,
/// and both validate it the same way.

#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/navigation/stop.hpp"
#include "glassnav/planning/motion_planner.hpp"
#include "glassnav/planning/planning_config.hpp"
#include "glassnav/planning/vehicle_geometry.hpp"

#include <string>

namespace glassnav {

/// Goal, rest, collision-check, planning and map parameters shared by the navigators.
struct FlightConfig {
  double goal_tolerance = 0.15;  ///< the goal is reached within this distance [m]
  /// Below this speed the vehicle counts as at rest (stop and hover; a slower start is planned
  /// rest-to-rest) [m/s].
  double rest_speed = 0.05;
  /// A* keeps this far inside the map bounds (MotionPlannerConfig::bounds_margin) so that smooth
  /// trajectories do not overshoot them; a plan whose start or goal lies in the margin is retried
  /// without it, one still colliding after the waypoint insertions with twice the margin [m].
  double bounds_margin = 0.1;
  /// New depth is checked against the remaining trajectory at most this often (0: every step); a
  /// collision within `collision_horizon` triggers a replan [s].
  double collision_check_interval = 0.2;
  double collision_horizon = 4.0;  ///< look-ahead of that check [s]
  /// Dynamics, replanner, safety check, touch action (tab:params): motionPlanningDefaults(), the planning
  /// module's defaults except time_allocation.max_scaling_iterations = 4 (it bounds the time-scaling
  /// search, see docs/NAVIGATION.md). planning.vehicle_radius is the body sphere (VehicleGeometry).
  PlanningConfig planning = motionPlanningDefaults();
  /// The MotionPlanner's own parameters (moving ends, lead leg, state clipping, margin retries).
  MotionPlannerTuning motion_tuning;
  /// Octree, collision radius (the body sphere plus the map's clearance, VehicleGeometry), bounds.
  VolumetricMapConfig volumetric;
  /// How a vehicle braked to rest inside the map's clearance steps out of it (stepOutTarget).
  StepOutConfig step_out;

  /// Writes `geometry` into the copies this block holds: planning.vehicle_radius = body_radius,
  /// volumetric.collision_radius = collisionRadius(), volumetric.resolution and planning.search.resolution
  /// = resolution. Throws glassnav::Error for an invalid geometry.
  void setGeometry(const VehicleGeometry& geometry);
  /// The MotionPlanner configuration: `planning`, `bounds_margin`, `rest_speed` and `motion_tuning`.
  MotionPlannerConfig motionPlanner() const;
  /// Validates the fields, the parts (planning, motion_tuning, volumetric) and the cross-field rules:
  /// volumetric.collision_radius >= planning.vehicle_radius. Errors name the fields as `owner`.<field>
  /// with their values (glassnav::Error).
  void validate(const std::string& owner = "FlightConfig") const;
};

}  // namespace glassnav
