#include "glassnav/navigation/obstacle_planner.hpp"

namespace glassnav {

ObstaclePlanner::ObstaclePlanner(const VolumetricMap& map, const GlassSurfaceMap& surfaces, double clearance,
                                 MotionPlannerConfig config)
    : map_(map), surfaces_(surfaces), obstacles_(map, clearance), planner_(obstacles_, std::move(config)) {}

const SurfaceObstacles& ObstaclePlanner::checker(const ObstacleSet& obstacles) {
  // Rebuilt for every query: the surfaces of the same ids may have grown since the last one.
  obstacles_.clear();
  for (int id : obstacles) {
    const GlassSurface& s = surfaces_.surface(id);
    if (!outline_) {
      obstacles_.add(s);
      continue;
    }
    GlassSurface outlined = s.withoutCloud();
    outlined.polygon = outline_(s);
    obstacles_.add(outlined);
  }
  return obstacles_;
}

ReplanResult ObstaclePlanner::planTo(const ObstacleSet& obstacles, const VehicleState& start,
                                     const Eigen::Vector3d& target, const GoalOptions& options) {
  checker(obstacles);
  return planner_.planTo(start, target, options);
}

std::optional<TrajectoryResult> ObstaclePlanner::solveScaled(const ObstacleSet& obstacles,
                                                             const std::vector<Eigen::Vector3d>& waypoints,
                                                             std::vector<double> durations, double scale,
                                                             const EndpointDerivatives& begin,
                                                             const EndpointDerivatives& end) {
  checker(obstacles);
  return planner_.solveScaled(waypoints, std::move(durations), scale, begin, end);
}

std::optional<double> ObstaclePlanner::firstCollision(const ObstacleSet& obstacles,
                                                      const MinSnapTrajectory& trajectory, double t_begin) {
  checker(obstacles);
  return planner_.firstCollision(trajectory, t_begin);
}

StopPlan ObstaclePlanner::brakeToRest(const ObstacleSet& obstacles, const VehicleState& state, double rest_speed,
                                      double& planning_seconds) {
  return glassnav::brakeToRest(state, checker(obstacles), planner_, rest_speed, planning_seconds);
}

StopPlan ObstaclePlanner::planStop(const ObstacleSet& obstacles, const VehicleState& state,
                                   const PlanningConfig& planning, double rest_speed, double check_step) {
  return glassnav::planStop(state, planning, &checker(obstacles), rest_speed, check_step);
}

std::optional<Eigen::Vector3d> ObstaclePlanner::stepOutTarget(const ObstacleSet& obstacles,
                                                              const Eigen::Vector3d& position,
                                                              double vehicle_radius,
                                                              const StepOutConfig& config) {
  return glassnav::stepOutTarget(map_, checker(obstacles), position, vehicle_radius, config);
}

}  // namespace glassnav
