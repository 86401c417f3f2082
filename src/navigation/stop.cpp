#include "glassnav/navigation/stop.hpp"

#include "glassnav/error.hpp"
#include "glassnav/navigation/timing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace glassnav {

MinSnapTrajectory holdTrajectory(const Eigen::Vector3d& position, double yaw, double duration) {
  if (!position.allFinite() || !std::isfinite(yaw)) fail("holdTrajectory: position and yaw must be finite");
  if (!(std::isfinite(duration) && duration > 0))
    fail("holdTrajectory: duration must be finite and > 0 s (got ", duration, ")");
  MinSnapTrajectory hold = MinSnapTrajectory::constantVelocity(position, Eigen::Vector3d::Zero(), duration);
  hold.setYaw(YawProfile::constant(wrapAngle(yaw), duration));
  return hold;
}

namespace {

bool samplesFree(const MinSnapTrajectory& trajectory, const CollisionChecker& checker, double step,
                 double max_velocity) {
  const double dt = step / max_velocity;
  for (double t = 0.0;; t += dt) {
    const double ts = std::min(t, trajectory.duration());
    if (!checker.isFree(trajectory.position(ts))) return false;
    if (ts >= trajectory.duration()) return true;
  }
}

void checkState(const VehicleState& state, const char* who) {
  if (!state.position.allFinite() || !state.velocity.allFinite() || !state.acceleration.allFinite() ||
      !std::isfinite(state.yaw))
    fail(who, ": vehicle state must be finite");
}

// The braking candidates toward `direction` (unit): the first within the limits whose samples are free
// in `checker` (when given); else it updates `fallback` (the first within the limits, else the least
// excess) and returns nothing.
std::optional<StopPlan> brakeToward(const VehicleState& state, const Eigen::Vector3d& direction,
                                    const PlanningConfig& config, const CollisionChecker* checker,
                                    double check_step, std::optional<StopPlan>& fallback,
                                    double& fallback_excess) {
  const DynamicLimits& limits = config.limits;
  const double speed = state.velocity.norm();
  // One closed-form minimum-snap segment per candidate (no time scaling: its search is unbounded for
  // a fast start on a short leg). The start may exceed the limits slightly (tracking error).
  const EndpointDerivatives start{state.velocity, state.acceleration};
  const double braking = speed * speed / (2.0 * limits.max_acceleration);
  for (const double factor : config.braking.distance_factors) {
    const double distance = std::max(factor * braking, 1e-3);
    const Eigen::Vector3d stop = state.position + distance * direction;
    // A constant deceleration would take 2d/v; a smooth polynomial needs somewhat longer.
    for (const double stretch : config.braking.duration_stretches) {
      const double duration = std::max(config.braking.min_duration, stretch * 2.0 * distance / speed);
      StopPlan candidate;
      candidate.trajectory = MinSnapTrajectory::solve({state.position, stop}, {duration}, start, {});
      candidate.trajectory.setYaw(YawProfile::constant(wrapAngle(state.yaw), duration));
      candidate.stop_position = stop;
      const double v = candidate.trajectory.maxVelocity(), a = candidate.trajectory.maxAcceleration();
      const double excess = std::max(v / std::max(limits.max_velocity, speed), a / limits.max_acceleration);
      candidate.within_limits = excess <= 1.0 + 1e-9;
      candidate.message = detail::concat("braking over ", distance, " m in ", duration, " s");
      if (!candidate.within_limits) {
        if (excess < fallback_excess) fallback_excess = excess, fallback = candidate;
        continue;
      }
      candidate.verified_free =
          checker == nullptr || samplesFree(candidate.trajectory, *checker, check_step, limits.max_velocity);
      if (candidate.verified_free) return candidate;
      if (!fallback || !fallback->within_limits) fallback = candidate, fallback_excess = excess;
      break;  // a longer duration over the same distance is not freer
    }
  }
  return std::nullopt;
}

StopPlan holdHere(const VehicleState& state, const CollisionChecker* checker) {
  StopPlan plan;
  plan.trajectory = holdTrajectory(state.position, state.yaw);
  plan.stop_position = state.position;
  plan.verified_free = checker == nullptr || checker->isFree(state.position);
  plan.within_limits = true;
  plan.message = "at rest: holding";
  return plan;
}

}  // namespace

StopPlan planStop(const VehicleState& state, const PlanningConfig& config, const CollisionChecker* checker,
                  double rest_speed, double check_step) {
  checkState(state, "planStop");
  config.braking.validate();  // every candidate must be well-posed, or no fallback would be left
  const double speed = state.velocity.norm();
  if (speed < rest_speed) return holdHere(state, checker);
  std::optional<StopPlan> fallback;
  double fallback_excess = std::numeric_limits<double>::infinity();
  if (auto stop =
          brakeToward(state, state.velocity / speed, config, checker, check_step, fallback, fallback_excess))
    return std::move(*stop);
  fallback->message += fallback->within_limits ? " (its path is not verified free)"
                                               : " (exceeds the dynamics limits: the least excess found)";
  return *fallback;
}

std::optional<StopPlan> planVeeringStop(const VehicleState& state, const PlanningConfig& config,
                                        const CollisionChecker& checker, const std::vector<double>& angles,
                                        double rest_speed, double check_step) {
  checkState(state, "planVeeringStop");
  config.braking.validate();
  const double speed = state.velocity.norm();
  if (speed < rest_speed) return std::nullopt;  // at rest there is nothing to veer from
  const Eigen::Vector3d forward = state.velocity / speed;
  // Turned about z, a climb or descent stays what planStop already tried.
  if (forward.head<2>().norm() < 1e-3) return std::nullopt;
  // Only a verified candidate is flown, so the least-bad one brakeToward keeps is not used.
  std::optional<StopPlan> fallback;
  double fallback_excess = std::numeric_limits<double>::infinity();
  for (const double angle : angles)
    for (const double side : {1.0, -1.0}) {
      const Eigen::Vector3d direction = Eigen::AngleAxisd(side * angle, Eigen::Vector3d::UnitZ()) * forward;
      if (auto stop = brakeToward(state, direction, config, &checker, check_step, fallback, fallback_excess)) {
        stop->message +=
            detail::concat(", veering ", side * angle * 180.0 / M_PI, " deg off the direction of travel");
        return stop;
      }
    }
  return std::nullopt;
}

StopPlan brakeToRest(const VehicleState& state, const CollisionChecker& checker, MotionPlanner& planner,
                     double rest_speed, double& planning_seconds) {
  const PlanningConfig& pc = planner.config().planning;
  StopPlan stop = planStop(state, pc, &checker, rest_speed, pc.search.check_step);
  if (stop.verified_free) return stop;
  // Straight on is not free: a planned (collision-checked) stop at the braking point, or back here.
  for (const Eigen::Vector3d& target : {stop.stop_position, state.position}) {
    if (!checker.isFree(target)) continue;
    ReplanResult r;
    {
      const ScopedTimer timer(planning_seconds);
      r = planner.planStopAt(state, target);
    }
    if (!r.ok()) continue;
    stop.trajectory = std::move(r.trajectory);
    stop.message = "a planned stop";
    break;
  }
  return stop;
}

double voxelClearance(const VolumetricMap& map, const Eigen::Vector3d& p, double limit) {
  const double res = map.config().resolution;
  const int n = static_cast<int>(std::ceil(limit / res)) + 1;
  double best = limit;
  const Eigen::Vector3d base = ((p / res).array().floor() + 0.5).matrix() * res;  // p's voxel centre
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const Eigen::Vector3d c = base + res * Eigen::Vector3d(i, j, k);
        const double d = (c - p).norm();
        if (d < best && map.state(c) == VoxelState::Occupied) best = d;
      }
  return best;
}

void StepOutConfig::validate() const {
  require(std::isfinite(reach_voxels) && reach_voxels > 0, "StepOutConfig.reach_voxels", reach_voxels,
          "must be finite and > 0 voxels");
  require(std::isfinite(step_voxels) && step_voxels > 0 && step_voxels <= reach_voxels,
          "StepOutConfig.step_voxels", step_voxels, "must be finite, > 0 and <= reach_voxels");
}

std::optional<Eigen::Vector3d> stepOutTarget(const VolumetricMap& map, const CollisionChecker& free,
                                             const Eigen::Vector3d& position, double vehicle_radius,
                                             const StepOutConfig& config) {
  config.validate();
  const double res = map.config().resolution;
  const double body = vehicle_radius + 0.5 * res;
  const double reach = map.config().collision_radius + config.reach_voxels * res;
  if (voxelClearance(map, position, body + res) < body) return std::nullopt;  // really too close
  const double step = config.step_voxels * res;
  const int steps = static_cast<int>(std::floor(reach / step + 1e-9));
  std::optional<Eigen::Vector3d> best;
  int best_s = 0;
  double best_clearance = 0.0;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const Eigen::Vector3d u = Eigen::Vector3d(i, j, k).normalized();
        for (int s = 1; s <= steps && (!best || s <= best_s); ++s) {
          const Eigen::Vector3d p = position + (s * step) * u;
          if (voxelClearance(map, p, body + res) < body) break;
          if (!free.isFree(p)) continue;
          const double c = voxelClearance(map, p, reach + res);
          if (!best || s < best_s || c > best_clearance) best = p, best_s = s, best_clearance = c;
          break;
        }
      }
  return best;
}

}  // namespace glassnav
