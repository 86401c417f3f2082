// The contact-based (Tiercel-style) baseline: fly, bump, mark, back off, replan.
#include "glassnav/sim/contact_based.hpp"

#include "glassnav/error.hpp"
#include "glassnav/navigation/stop.hpp"
#include "glassnav/planning/time_allocation.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace glassnav {

void ContactBasedConfig::validate() const {
  require(std::isfinite(bumper_radius) && bumper_radius > 0, "ContactBasedConfig.bumper_radius",
          bumper_radius, "must be finite and > 0 m");
  require(std::isfinite(mark_radius) && mark_radius > 0, "ContactBasedConfig.mark_radius", mark_radius,
          "must be finite and > 0 m");
  require(std::isfinite(back_off_distance) && back_off_distance > 0, "ContactBasedConfig.back_off_distance",
          back_off_distance, "must be finite and > 0 m");
  require(std::isfinite(back_off_shrink) && back_off_shrink > 0 && back_off_shrink < 1,
          "ContactBasedConfig.back_off_shrink", back_off_shrink, "must be in (0, 1)");
  require(back_off_retries >= 0, "ContactBasedConfig.back_off_retries", back_off_retries, "must be >= 0");
  require(std::isfinite(retry_interval) && retry_interval > 0, "ContactBasedConfig.retry_interval",
          retry_interval, "must be finite and > 0 s");
  FlightConfig::validate("ContactBasedConfig");
  requireRelation(bumper_radius > planning.vehicle_radius, "ContactBasedConfig.bumper_radius", bumper_radius,
                  ">", "ContactBasedConfig.planning.vehicle_radius", planning.vehicle_radius,
                  "the bumper must meet an obstacle before the body does");
}

struct ContactBasedNavigator::Impl {
  PinholeIntrinsics intrinsics;
  ContactBasedConfig config;
  VolumetricMap map;
  MotionPlanner planner;  // over `map`: the navigator's planning path
  NavigatorMode mode = NavigatorMode::Idle;
  std::optional<Eigen::Vector3d> goal;
  std::optional<Eigen::Vector3d> pending_contact;
  std::shared_ptr<const MinSnapTrajectory> trajectory;
  double start_time = 0.0;
  double last_check = -1e300;
  double last_attempt = -1e300;
  ContactBasedStats stats;

  Impl(PinholeIntrinsics k, ContactBasedConfig c)
      : intrinsics(k), config(std::move(c)), map(config.volumetric), planner(map, config.motionPlanner()) {}

  NavigatorCommand command(bool fresh, std::string reason) const {
    NavigatorCommand cmd;
    cmd.mode = mode;
    cmd.trajectory = trajectory;
    cmd.start_time = start_time;
    cmd.new_trajectory = fresh;
    cmd.reason = std::move(reason);
    return cmd;
  }

  // Holds `p` at `yaw`: a constant trajectory long enough for any run.
  void hover(double t, const Eigen::Vector3d& p, double yaw) {
    MinSnapTrajectory hold = MinSnapTrajectory::constantVelocity(p, Eigen::Vector3d::Zero(), 3600.0);
    hold.setYaw(YawProfile::constant(yaw, 1.0));
    trajectory = std::make_shared<MinSnapTrajectory>(std::move(hold));
    start_time = t;
  }

  // Standard trajectory to the goal from the current state; when there is none, braking first from
  // speed, else Hovering.
  NavigatorCommand replan(double t, const VehicleState& measured, const std::string& why) {
    last_attempt = t;
    last_check = t;
    ++stats.replans;
    const VehicleState state = planner.plannable(measured);
    ReplanResult r;
    {
      const ScopedTimer timer(stats.timing.planning);
      r = planner.planTo(state, *goal);
    }
    if (r.ok()) {
      mode = NavigatorMode::Following;
      trajectory = std::make_shared<MinSnapTrajectory>(std::move(r.trajectory));
      start_time = t;
      return command(true, why);
    }
    ++stats.failed_replans;
    const std::string failed = why + ": " + toString(r.status) + (r.message.empty() ? "" : " (" + r.message + ")");
    const bool dynamics = r.status == PlanStatus::Infeasible || r.status == PlanStatus::InCollision;
    if (dynamics && state.velocity.norm() > config.rest_speed) return brake(t, state, failed);
    // Backed off (or braked) to rest inside the map's clearance of a mark: step out as the navigator
    // does, else no plan could ever start here again.
    if (r.status == PlanStatus::StartBlocked && state.velocity.norm() <= config.rest_speed) {
      if (const auto out = stepOutTarget(map, map, state.position, config.planning.vehicle_radius, config.step_out)) {
        TrajectoryResult step = generateTrajectory({state.position, *out}, {}, {}, config.planning.limits,
                                                   config.planning.time_allocation);
        if (step.ok()) {
          ++stats.step_outs;
          step.trajectory.setYaw(YawProfile::constant(state.yaw, step.trajectory.duration()));
          // Flown like a back-off (Returning: not checked against depth, it starts inside the
          // clearance by definition); its end plans again.
          mode = NavigatorMode::Returning;
          trajectory = std::make_shared<MinSnapTrajectory>(std::move(step.trajectory));
          start_time = t;
          return command(true, failed + "; within the map's clearance: stepping out");
        }
      }
    }
    const bool was_hovering = mode == NavigatorMode::Hovering;
    mode = NavigatorMode::Hovering;
    if (!was_hovering) hover(t, state.position, state.yaw);
    return command(!was_hovering, failed);
  }

  // No trajectory from this speed, which is not a lack of paths: brake as the navigator does (along the
  // direction of travel, else a stop planned to the braking point or back here) and plan again from rest
  // at its end. Hovering on the spot instead would be flown, under perfect tracking, as an instant stop.
  NavigatorCommand brake(double t, const VehicleState& state, const std::string& why) {
    StopPlan stop = brakeToRest(state, map, planner, config.rest_speed, stats.timing.planning);
    const std::string how = stop.message;
    mode = NavigatorMode::Following;
    trajectory = std::make_shared<MinSnapTrajectory>(std::move(stop.trajectory));
    start_time = t;
    return command(true, why + "; braking first (" + how + ")");
  }

  // Marks the contact region, then flies straight back from it, away from the contact point.
  NavigatorCommand backOff(double t, const VehicleState& state) {
    const Eigen::Vector3d c = *pending_contact;
    pending_contact.reset();
    ++stats.bumper_contacts;
    std::vector<Eigen::Vector3d> points;
    const double r = config.mark_radius, step = config.volumetric.resolution / 2;
    const int n = static_cast<int>(std::ceil(r / step));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        for (int k = -n; k <= n; ++k) {
          const Eigen::Vector3d d(i * step, j * step, k * step);
          if (d.norm() <= r) points.push_back(c + d);
        }
    stats.marked_voxels += map.insertGlassPoints(points);
    Eigen::Vector3d away = state.position - c;
    if (!(away.norm() > 1e-6)) away = -state.velocity;
    if (!(away.norm() > 1e-6)) away = Eigen::Vector3d::UnitX();
    away.normalize();
    // Back off along `away`; shorten it if the full distance would end in something already mapped.
    Eigen::Vector3d target = state.position + config.back_off_distance * away;
    for (int i = 0; i < config.back_off_retries && !map.isFree(target); ++i)
      target = state.position + config.back_off_distance * std::pow(config.back_off_shrink, i + 1) * away;
    TrajectoryResult back = generateTrajectory({state.position, target}, {}, {}, config.planning.limits,
                                               config.planning.time_allocation);
    if (!back.ok()) return replan(t, state, "bumper contact (back-off infeasible)");
    back.trajectory.setYaw(YawProfile::constant(state.yaw, back.trajectory.duration()));
    mode = NavigatorMode::Returning;
    trajectory = std::make_shared<MinSnapTrajectory>(std::move(back.trajectory));
    start_time = t;
    return command(true, "bumper contact: backing off");
  }
};

ContactBasedNavigator::ContactBasedNavigator(PinholeIntrinsics intrinsics, ContactBasedConfig config) {
  intrinsics.validate();
  config.validate();
  impl_ = std::make_unique<Impl>(intrinsics, std::move(config));
}
ContactBasedNavigator::~ContactBasedNavigator() = default;
ContactBasedNavigator::ContactBasedNavigator(ContactBasedNavigator&&) noexcept = default;
ContactBasedNavigator& ContactBasedNavigator::operator=(ContactBasedNavigator&&) noexcept = default;

void ContactBasedNavigator::setGoal(const Eigen::Vector3d& goal) {
  if (!goal.allFinite()) fail("ContactBasedNavigator::setGoal: goal must be finite");
  impl_->goal = goal;
  impl_->mode = NavigatorMode::Following;
  impl_->trajectory.reset();
}

void ContactBasedNavigator::clearGoal() {
  impl_->goal.reset();
  impl_->mode = NavigatorMode::Idle;
}

void ContactBasedNavigator::addDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera) {
  const ScopedTimer total(impl_->stats.timing.total), insertion(impl_->stats.timing.depth_insertion);
  impl_->map.insertDepth(depth, impl_->intrinsics, T_world_camera);
}

void ContactBasedNavigator::addBumperContact(double t, const Eigen::Vector3d& contact_point) {
  if (!std::isfinite(t) || !contact_point.allFinite())
    fail("ContactBasedNavigator::addBumperContact: non-finite time or contact point");
  impl_->pending_contact = contact_point;
}

NavigatorCommand ContactBasedNavigator::step(double t, const VehicleState& state) {
  Impl& m = *impl_;
  const ScopedTimer total(m.stats.timing.total);
  if (!m.goal) {
    if (m.mode != NavigatorMode::Idle || !m.trajectory) {
      m.mode = NavigatorMode::Idle;
      m.hover(t, state.position, state.yaw);
      return m.command(true, "no goal");
    }
    return m.command(false, "");
  }
  if (m.pending_contact) return m.backOff(t, state);
  const double local = t - m.start_time;
  switch (m.mode) {
    case NavigatorMode::Reached:
      return m.command(false, "");
    case NavigatorMode::Returning:
      if (local >= m.trajectory->duration()) return m.replan(t, state, "backed off");
      return m.command(false, "");
    case NavigatorMode::Hovering:
      if (t - m.last_attempt >= m.config.retry_interval) return m.replan(t, state, "retry");
      return m.command(false, "");
    default:
      break;
  }
  if (!m.trajectory) return m.replan(t, state, "new goal");
  if ((state.position - *m.goal).norm() <= m.config.goal_tolerance &&
      state.velocity.norm() < m.config.rest_speed) {
    m.mode = NavigatorMode::Reached;
    m.hover(t, state.position, state.yaw);
    return m.command(true, "goal reached");
  }
  if (local >= m.trajectory->duration()) return m.replan(t, state, "trajectory ended short of the goal");
  if (t - m.last_check >= m.config.collision_check_interval) {
    m.last_check = t;
    const auto hit = m.planner.firstCollision(*m.trajectory, local);
    if (hit && *hit - local <= m.config.collision_horizon) {
      ++m.stats.collision_replans;
      return m.replan(t, state, "new depth hits the trajectory");
    }
  }
  return m.command(false, "");
}

NavigatorMode ContactBasedNavigator::mode() const {
  return impl_->mode;
}
std::optional<Eigen::Vector3d> ContactBasedNavigator::goal() const {
  return impl_->goal;
}
const VolumetricMap& ContactBasedNavigator::volumetricMap() const {
  return impl_->map;
}
VolumetricMap& ContactBasedNavigator::volumetricMap() {
  return impl_->map;
}
const ContactBasedStats& ContactBasedNavigator::stats() const {
  return impl_->stats;
}
const ContactBasedConfig& ContactBasedNavigator::config() const {
  return impl_->config;
}

}  // namespace glassnav
