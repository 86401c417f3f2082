// The planning path shared by every navigator: bounds-margin retries, moving starts and ends.
#include "glassnav/planning/motion_planner.hpp"

#include "glassnav/error.hpp"
#include "glassnav/planning/yaw.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

std::string describe(const ReplanResult& r) {
  return r.message.empty() ? std::string(toString(r.status))
                           : std::string(toString(r.status)) + " (" + r.message + ")";
}

PlanningConfig movingPlanning(PlanningConfig planning, int trials) {
  planning.time_allocation.max_scaling_iterations = std::min(planning.time_allocation.max_scaling_iterations, trials);
  return planning;
}

MotionPlannerConfig validated(MotionPlannerConfig config) {
  config.validate();
  return config;
}

// Sets the margin for one scope and turns it off again, also when the planner throws.
class MarginScope {
 public:
  explicit MarginScope(BoundsMarginChecker& checker) : checker_(checker) {}
  ~MarginScope() { checker_.setMargin(0.0); }
  MarginScope(const MarginScope&) = delete;
  MarginScope& operator=(const MarginScope&) = delete;

 private:
  BoundsMarginChecker& checker_;
};

}  // namespace

PlanningConfig motionPlanningDefaults() {
  PlanningConfig c;
  c.time_allocation.max_scaling_iterations = 4;
  return c;
}

void MotionPlannerTuning::validate() const {
  require(!moving_end_scales.empty(), "MotionPlannerConfig.moving_end_scales", moving_end_scales.size(),
          "must not be empty");
  for (size_t i = 0; i < moving_end_scales.size(); ++i) {
    const double s = moving_end_scales[i];
    require(std::isfinite(s) && s > 0, "MotionPlannerConfig.moving_end_scales", s, "must be finite and > 0");
    require(i == 0 || s > moving_end_scales[i - 1], "MotionPlannerConfig.moving_end_scales", s,
            "must be increasing");
  }
  require(std::isfinite(lead_braking_distances) && lead_braking_distances > 0,
          "MotionPlannerConfig.lead_braking_distances", lead_braking_distances, "must be finite and > 0");
  require(std::isfinite(lead_min_cells) && lead_min_cells > 0, "MotionPlannerConfig.lead_min_cells",
          lead_min_cells, "must be finite and > 0");
  require(std::isfinite(lead_target_factor) && lead_target_factor >= 1,
          "MotionPlannerConfig.lead_target_factor", lead_target_factor, "must be finite and >= 1");
  require(moving_scaling_trials >= 1, "MotionPlannerConfig.moving_scaling_trials", moving_scaling_trials,
          "must be >= 1");
  require(std::isfinite(state_limit_fraction) && state_limit_fraction > 0 && state_limit_fraction <= 1,
          "MotionPlannerConfig.state_limit_fraction", state_limit_fraction, "must be in (0, 1]");
  require(std::isfinite(collision_margin_factor) && collision_margin_factor >= 1,
          "MotionPlannerConfig.collision_margin_factor", collision_margin_factor, "must be finite and >= 1");
}

void MotionPlannerConfig::validate() const {
  planning.validate();
  require(std::isfinite(bounds_margin) && bounds_margin >= 0, "MotionPlannerConfig.bounds_margin",
          bounds_margin, "must be finite and >= 0 m");
  require(std::isfinite(rest_speed) && rest_speed > 0, "MotionPlannerConfig.rest_speed", rest_speed,
          "must be finite and > 0 m/s");
  MotionPlannerTuning::validate();
}

MotionPlannerConfig motionPlannerConfig(const PlanningConfig& planning, double bounds_margin,
                                        double rest_speed, const MotionPlannerTuning& tuning) {
  MotionPlannerConfig c;
  static_cast<MotionPlannerTuning&>(c) = tuning;
  c.planning = planning;
  c.bounds_margin = bounds_margin;
  c.rest_speed = rest_speed;
  return c;
}

void BoundsMarginChecker::setMargin(double margin) {
  require(std::isfinite(margin) && margin >= 0, "BoundsMarginChecker margin", margin, "must be finite and >= 0 m");
  margin_ = margin;
}

MotionPlanner::MotionPlanner(const CollisionChecker& checker, MotionPlannerConfig config)
    : config_(validated(std::move(config))),
      margin_(checker),
      replanner_(margin_, config_.planning),
      moving_replanner_(margin_, movingPlanning(config_.planning, config_.moving_scaling_trials)) {}

ReplanResult MotionPlanner::withBoundsRetries(const std::function<ReplanResult()>& plan) {
  const MarginScope scope(margin_);
  const double m = config_.bounds_margin;
  margin_.setMargin(m);
  ReplanResult r = plan();
  if (m > 0 && r.status == PlanStatus::OutOfBounds) {
    margin_.setMargin(0.0);
    r = plan();
  } else if (m > 0 && r.status == PlanStatus::InCollision) {
    margin_.setMargin(config_.collision_margin_factor * m);
    ReplanResult wider = plan();
    if (wider.ok() || wider.status == PlanStatus::InCollision) r = std::move(wider);
  }
  return r;
}

std::optional<TrajectoryResult> MotionPlanner::solveScaled(const std::vector<Eigen::Vector3d>& waypoints,
                                                           std::vector<double> durations, double scale,
                                                           const EndpointDerivatives& begin,
                                                           const EndpointDerivatives& end) const {
  for (double& d : durations) d *= scale;
  TrajectoryResult tr = solveWithDurations(waypoints, durations, begin, end, config_.planning.limits,
                                           config_.planning.time_allocation.check_interval);
  if (!tr.within_limits || firstCollision(tr.trajectory)) return std::nullopt;
  return tr;
}

std::optional<double> MotionPlanner::firstCollision(const MinSnapTrajectory& trajectory, double t_begin) const {
  return replanner_.firstCollision(trajectory, t_begin);
}

VehicleState MotionPlanner::plannable(const VehicleState& state) const {
  VehicleState s = state;
  const DynamicLimits& l = config_.planning.limits;
  const double v = s.velocity.norm(), a = s.acceleration.norm();
  const double f = config_.state_limit_fraction;
  if (v > f * l.max_velocity) s.velocity *= f * l.max_velocity / v;
  if (a > f * l.max_acceleration) s.acceleration *= f * l.max_acceleration / a;
  if (std::abs(s.yaw_rate) > l.max_yaw_rate) s.yaw_rate = std::copysign(l.max_yaw_rate, s.yaw_rate);
  s.yaw = wrapAngle(s.yaw);
  return s;
}

ReplanResult MotionPlanner::withMovingEnds(const ReplanResult& rest, const VehicleState& start,
                                           const GoalOptions& options) const {
  // The rest-to-rest plan's time scaling is exact; with the real end derivatives the same path is
  // solved again in closed form at a few uniform scales of its durations.
  std::vector<double> durations;
  for (const auto& segment : rest.trajectory.segments()) durations.push_back(segment.duration);
  ReplanResult r = rest;
  r.status = PlanStatus::Infeasible;
  if (durations.size() + 1 != rest.waypoints.size()) return r;
  const EndpointDerivatives begin{start.velocity, start.acceleration};
  const EndpointDerivatives end{options.velocity, Eigen::Vector3d::Zero()};
  for (const double scale : config_.moving_end_scales) {
    const std::optional<TrajectoryResult> tr = solveScaled(rest.waypoints, durations, scale, begin, end);
    if (!tr) continue;
    r.status = PlanStatus::Ok;
    r.message.clear();
    r.trajectory = tr->trajectory;
    r.trajectory.setYaw(planYaw(tr->trajectory, start.yaw, start.yaw_rate, options.yaw, config_.planning));
    r.max_velocity = tr->max_velocity;
    r.max_acceleration = tr->max_acceleration;
    return r;
  }
  r.message = detail::concat("no duration scale up to ", config_.moving_end_scales.back(),
                             " of the rest-to-rest plan meets the limits with the moving ends");
  return r;
}

ReplanResult MotionPlanner::planTo(const VehicleState& start, const Eigen::Vector3d& target,
                                   const GoalOptions& options) {
  const double v = start.velocity.norm();
  const bool moving_start = v > config_.rest_speed, moving_end = options.velocity.norm() > 0.0;
  if (!moving_start && !moving_end) return withBoundsRetries([&] { return replanner_.plan(start, target, options); });
  const PlanningConfig& p = config_.planning;
  std::vector<Eigen::Vector3d> goals{target};
  if (moving_start) {
    const double lead_length =
        std::max(config_.lead_braking_distances * v * v / (2.0 * p.limits.max_acceleration),
                 config_.lead_min_cells * p.search.resolution);
    const Eigen::Vector3d lead = start.position + start.velocity / v * lead_length;
    if ((target - start.position).norm() > config_.lead_target_factor * lead_length &&
        checker().isSegmentFree(start.position, lead, p.search.check_step))
      goals.insert(goals.begin(), lead);
  }
  VehicleState rest = start;
  rest.velocity.setZero();
  rest.acceleration.setZero();
  GoalOptions rest_options = options;
  rest_options.velocity.setZero();
  const ReplanResult base = withBoundsRetries([&] { return replanner_.planThrough(rest, goals, rest_options); });
  if (base.ok()) {
    ReplanResult r = withMovingEnds(base, start, options);
    if (r.ok()) return r;
  } else if (base.status != PlanStatus::InCollision && base.status != PlanStatus::Infeasible) {
    return base;  // no path (or a blocked start or goal): the moving ends change nothing about that
  }
  ReplanResult r = withBoundsRetries([&] { return moving_replanner_.planThrough(start, goals, options); });
  if (!r.ok() && goals.size() > 1)
    r = withBoundsRetries([&] { return moving_replanner_.plan(start, target, options); });
  if (!r.ok() && r.message.empty()) r.message = describe(base);
  return r;
}

ReplanResult MotionPlanner::planStopAt(const VehicleState& start, const Eigen::Vector3d& target) {
  return withBoundsRetries([&] { return moving_replanner_.plan(start, target); });
}

}  // namespace glassnav
