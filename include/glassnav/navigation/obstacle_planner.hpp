#pragma once
/// @file
/// Planning and free-space queries over the volumetric map plus a set of glass surfaces treated as
/// obstacles. Every query names its obstacle set as a value (ObstacleSet): there is no current set that
/// one caller configures and another inherits. The navigator plans all its trajectories through one
/// ObstaclePlanner (its MotionPlanner keeps its search buffers across queries).

#include "glassnav/map/glass_surface_map.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/navigation/stop.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"
#include "glassnav/planning/motion_planner.hpp"

#include <functional>
#include <optional>
#include <set>
#include <vector>

namespace glassnav {

/// Surfaces (GlassSurface::id of the surface map) treated as obstacles by one query.
using ObstacleSet = std::set<int>;

class ObstaclePlanner {
 public:
  /// Plans on `map` (kept by reference, may grow between queries) with the surfaces of `surfaces`
  /// named by each query as obstacles within `clearance` [m] of their polygons (SurfaceObstacles).
  /// Validates `config` and `clearance` (glassnav::Error).
  ObstaclePlanner(const VolumetricMap& map, const GlassSurfaceMap& surfaces, double clearance,
                  MotionPlannerConfig config);
  ObstaclePlanner(const ObstaclePlanner&) = delete;
  ObstaclePlanner& operator=(const ObstaclePlanner&) = delete;

  /// The map with the surfaces of `obstacles` as obstacles. The reference is valid until the next
  /// query on this planner (which may name another set): for a batch of checks on one set.
  const SurfaceObstacles& checker(const ObstacleSet& obstacles);
  /// The outline each obstacle surface is kept clear of (in its own frame), e.g. the polygon extended
  /// to its frame that a safety rule keeps clear of too, so that what is planned is what the rule
  /// allows; unset (the default), the surface's own polygon.
  using Outline = std::function<const Polygon2&(const GlassSurface&)>;
  void setOutline(Outline outline) { outline_ = std::move(outline); }
  /// MotionPlanner::planTo against `obstacles`.
  ReplanResult planTo(const ObstacleSet& obstacles, const VehicleState& start, const Eigen::Vector3d& target,
                      const GoalOptions& options = {});
  /// MotionPlanner::solveScaled against `obstacles`.
  std::optional<TrajectoryResult> solveScaled(const ObstacleSet& obstacles,
                                              const std::vector<Eigen::Vector3d>& waypoints,
                                              std::vector<double> durations, double scale,
                                              const EndpointDerivatives& begin, const EndpointDerivatives& end);
  /// MotionPlanner::firstCollision against `obstacles`.
  std::optional<double> firstCollision(const ObstacleSet& obstacles, const MinSnapTrajectory& trajectory,
                                       double t_begin = 0.0);
  /// brakeToRest against `obstacles`; planner time is added to `planning_seconds` [s].
  StopPlan brakeToRest(const ObstacleSet& obstacles, const VehicleState& state, double rest_speed,
                       double& planning_seconds);
  /// planStop against `obstacles`, sampled every `check_step` [m].
  StopPlan planStop(const ObstacleSet& obstacles, const VehicleState& state, const PlanningConfig& planning,
                    double rest_speed, double check_step);
  /// stepOutTarget of the map against `obstacles`.
  std::optional<Eigen::Vector3d> stepOutTarget(const ObstacleSet& obstacles, const Eigen::Vector3d& position,
                                               double vehicle_radius, const StepOutConfig& config);

  /// MotionPlanner::plannable: the state clipped to what the planner accepts.
  VehicleState plannable(const VehicleState& state) const { return planner_.plannable(state); }
  /// Distance from a surface polygon below which the vehicle centre is not free [m].
  double clearance() const { return obstacles_.clearance(); }
  /// The map's bounds.
  AxisAlignedBox bounds() const { return obstacles_.bounds(); }
  const VolumetricMap& map() const { return map_; }

 private:
  const VolumetricMap& map_;
  const GlassSurfaceMap& surfaces_;
  SurfaceObstacles obstacles_;  // rebuilt from the set of each query
  Outline outline_;
  MotionPlanner planner_;
};

}  // namespace glassnav
