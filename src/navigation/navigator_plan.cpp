// Trajectories of the navigator's decisions: setting one, the committed-safe rule at a decision
// (commit, slower plans), braking and verified stops, the approach, and the monitor that checks the
// trajectory being flown against new depth and new surfaces.
#include "glassnav/error.hpp"
#include "glassnav/planning/time_allocation.hpp"
#include "navigator_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

int Navigator::Impl::exemptId(NavigatorMode m) const {
  return m == NavigatorMode::Approaching || m == NavigatorMode::Touching ? touch.targetId() : -1;
}

Exemption Navigator::Impl::exemption(NavigatorMode m) const {
  const int id = exemptId(m);
  if (id < 0 || m != NavigatorMode::Approaching || !touch.action()) return Exemption(id);
  const TouchAction& a = *touch.action();
  return Exemption(id, TouchLine{a.ready_position, a.end_position}, smap.lyingOn(id));
}

void Navigator::Impl::setTrajectory(MinSnapTrajectory t_new, double t0, NavigatorMode new_mode,
                                    const std::string& why) {
  flight.set(std::move(t_new), t0, new_mode, why);
  // The new trajectory has not been checked against anything that arrived after it was planned.
  planned_map_version = mapVersion();
  planned_surface_version = surface_version;
  checked_surface_version = surface_version;
  last_check_time = t0;
}

ReplanResult Navigator::Impl::planTo(const ObstacleSet& obstacles, const VehicleState& start,
                                     const Eigen::Vector3d& target, const GoalOptions& options) {
  const ScopedTimer timer(stats.timing.planning);
  return planning.planTo(obstacles, start, target, options);
}

std::optional<SurfaceApproach> Navigator::Impl::firstGraze(const MinSnapTrajectory& trajectory,
                                                           const ObstacleSet& exclude, double t_begin) const {
  return firstSurfaceApproach(trajectory, safetyList(exclude),
                              config.planning.vehicle_radius + config.surface_clearance_margin,
                              config.planning.safety_sample_interval, t_begin, true);
}

void Navigator::Impl::brake(double t, const VehicleState& state, const ObstacleSet& ids, const std::string& why) {
  MinSnapTrajectory verified;
  std::string how;
  if (verifiedStop(t, state, verified, how)) {
    setTrajectory(std::move(verified), t, NavigatorMode::Following, why + " (" + how + ")");
    // A stop ends at rest: its own end is its backup.
    const MinSnapTrajectory& flown = *flight.trajectory();
    const double end = flown.duration();
    backup = {flight.version(), end, holdTrajectory(flown.position(end), flown.yaw(end))};
    return;
  }
  const StopPlan stop = planning.brakeToRest(ids, state, config.rest_speed, stats.timing.planning);
  how = stop.message;
  if (config.safety.enabled) {
    ++stats.last_resort_stops;
    how = "last resort, not verified in observed free space: " + how;
  }
  // Following a trajectory that ends short of the goal: its end triggers the next decision, from rest.
  setTrajectory(stop.trajectory, t, NavigatorMode::Following, why + " (" + how + ")");
}

bool Navigator::Impl::verifiedStop(double t, const VehicleState& state, MinSnapTrajectory& out,
                                   std::string& how) {
  if (!config.safety.enabled) return false;
  const std::vector<GlassSurface> surfaces = ruleSurfaces(state.position);
  const StopPlan now = safety.safeStop(plannable(state), surfaces);
  if (now.verified_free) {
    out = now.trajectory;
    how = now.message + ", verified in observed free space";
    return true;
  }
  // The backup verified for the trajectory being flown: follow it to its commit time, then brake.
  const double tau = t - flight.startTime();
  if (flight.trajectory() && backup.version == flight.version() && tau <= backup.commit_time) {
    MinSnapTrajectory spliced = spliceTrajectory(*flight.trajectory(), tau, backup.commit_time, backup.brake,
                                                 config.planning.yaw_sample_interval);
    const BackupVerdict v = safety.check(spliced, 0.0, spliced.duration(), surfaces, exemption(mode()));
    if (v.safe) {
      out = std::move(spliced);
      how = detail::concat("the committed backup: on for ", backup.commit_time - tau, " s, then braking");
      ++stats.backup_fallbacks;
      return true;
    }
    how = "the committed backup is no longer free: " + v.problem;
  } else {
    how = now.message;
  }
  // Straight on comes nearer to a surface or reaches unobserved space: braking turned away from it.
  if (std::optional<StopPlan> veer = safety.veeringStop(plannable(state), surfaces)) {
    out = std::move(veer->trajectory);
    how = veer->message + ", verified in observed free space";
    ++stats.veering_stops;
    return true;
  }
  return false;
}

std::optional<MinSnapTrajectory> Navigator::Impl::slowDown(const MinSnapTrajectory& candidate,
                                                           const ObstacleSet& avoided, const VehicleState& state,
                                                           double scale, std::optional<double> final_yaw) {
  std::vector<Eigen::Vector3d> waypoints;
  std::vector<double> durations;
  for (size_t i = 0; i < candidate.segments().size(); ++i) {
    waypoints.push_back(candidate.position(candidate.segmentStart(i)));
    durations.push_back(candidate.segments()[i].duration);
  }
  waypoints.push_back(candidate.position(candidate.duration()));
  const EndpointDerivatives begin{candidate.velocity(0.0), candidate.acceleration(0.0)};
  const EndpointDerivatives end{candidate.velocity(candidate.duration()), Eigen::Vector3d::Zero()};
  const std::optional<TrajectoryResult> tr = planning.solveScaled(avoided, waypoints, durations, scale, begin, end);
  if (!tr) return std::nullopt;
  MinSnapTrajectory out = tr->trajectory;
  out.setYaw(planYaw(out, state.yaw, state.yaw_rate, final_yaw, config.planning));
  return out;
}

bool Navigator::Impl::commit(double t, const VehicleState& state, MinSnapTrajectory candidate,
                             const ObstacleSet& avoided, NavigatorMode new_mode, const std::string& why,
                             std::optional<double> final_yaw, std::string& problem) {
  if (!config.safety.enabled) {
    setTrajectory(std::move(candidate), t, new_mode, why);
    return true;
  }
  const double horizon = config.collision_check_interval + config.safety.latency;
  const Exemption exempt = exemption(new_mode);
  const std::vector<GlassSurface> surfaces = ruleSurfaces(state.position, exempt);
  std::string note;
  // Look before moving: from rest, face the direction of travel before leaving.
  if (state.velocity.norm() < config.rest_speed && new_mode != NavigatorMode::Touching) {
    const auto heading =
        firstHeading(candidate, config.safety.heading_min_distance, config.safety.heading_sample_interval);
    if (heading && std::abs(wrapAngle(*heading - state.yaw)) > config.safety.max_heading_error) {
      candidate.setYaw(planYaw(candidate, *heading, 0.0, final_yaw, config.planning));
      candidate = turnFirst(candidate, state.yaw, config.planning.limits, config.planning.yaw_sample_interval);
      ++stats.turns_first;
      note = "; turning to face the direction of travel first";
    }
  }
  // Creeping up under a column the camera cannot see never observes it: look at it first.
  if (state.velocity.norm() < config.rest_speed && new_mode != NavigatorMode::Touching) {
    if (const auto blind = blindEntry(candidate)) {
      ++stats.blind_entries;
      problem = detail::concat("the plan climbs or descends into unobserved space at (", blind->transpose(),
                               ") outside the camera's view on the way");
      unsafe_where = *blind;
      return false;
    }
  }
  BackupVerdict v = safety.check(candidate, 0.0, horizon, surfaces, exempt);
  if (v.safe) {
    setTrajectory(std::move(candidate), t, new_mode, why + note);
    backup = {flight.version(), v.commit_time, std::move(v.backup)};
    return true;
  }
  problem = v.problem;
  unsafe_where = v.unobserved.value_or(v.where);
  // A slower plan deviates a little from the checked one: it must not cross a surface the planner does
  // not already avoid.
  std::vector<GlassSurface> crossing_list;
  for (const GlassSurface& s : surfaces)
    if (!exempt.names(s.id) && !avoided.count(s.id)) crossing_list.push_back(s);
  for (const double scale : config.safety.slowdown_scales) {
    std::optional<MinSnapTrajectory> slower = slowDown(candidate, avoided, state, scale, final_yaw);
    if (!slower || findFirstGlassCrossing(*slower, crossing_list, config.planning)) continue;
    BackupVerdict w = safety.check(*slower, 0.0, horizon, surfaces, exempt);
    if (!w.safe) continue;
    ++stats.slowed_plans;
    setTrajectory(std::move(*slower), t, new_mode,
                  detail::concat(why, note, "; flown ", scale, "x slower so that its backup stays in observed space"));
    backup = {flight.version(), w.commit_time, std::move(w.backup)};
    return true;
  }
  return false;
}

ReplanResult Navigator::Impl::planApproach(const TouchAction& action, const ObstacleSet& obstacles,
                                           const VehicleState& state) {
  // TouchActionPlanner::planApproach's goal options, through planTo for its handling of moving starts.
  const TouchActionConfig& tc = config.planning.touch;
  GoalOptions arrive;
  arrive.velocity = tc.arrive_at_rest ? Eigen::Vector3d::Zero() : action.touch_velocity;
  arrive.yaw = action.yaw;
  ReplanResult r = planTo(obstacles, state, action.ready_position, arrive);
  if (r.ok() || (state.position - action.ready_position).norm() >
                   config.re_approach_within_cells * config.planning.search.resolution ||
      state.velocity.norm() > config.rest_speed)
    return r;
  // Already at the ready pose (e.g. back from an aborted touch): back off along n and come again, so
  // that the touch still starts at v_touch.
  const Eigen::Vector3d back = action.ready_position + config.re_approach_distance * action.normal;
  EndpointDerivatives end;
  end.velocity = arrive.velocity;
  const TrajectoryResult tr =
      generateTrajectory({state.position, back, action.ready_position}, {state.velocity, state.acceleration},
                         end, config.planning.limits, config.planning.time_allocation);
  if (!tr.ok() || planning.firstCollision(obstacles, tr.trajectory)) return r;
  ReplanResult b;
  b.status = PlanStatus::Ok;
  b.trajectory = tr.trajectory;
  b.trajectory.setYaw(planYaw(b.trajectory, state.yaw, state.yaw_rate, action.yaw, config.planning));
  b.waypoints = tr.waypoints;
  b.max_velocity = tr.max_velocity;
  b.max_acceleration = tr.max_acceleration;
  return b;
}

std::string Navigator::Impl::monitor(double t, bool approaching) {
  if (!flight.trajectory() || t - last_check_time < config.collision_check_interval) return {};
  // The step out starts inside the map's clearance by definition; stepOut checked its way itself.
  if (flight.leg() == FlightState::Leg::StepOut) return {};
  if (config.safety.enabled) {
    // The committed-safe rule at every check: the horizon slides along the trajectory, so even with
    // nothing new the backup may now reach space that has not been observed.
    last_check_time = t;
    const MinSnapTrajectory& flown = *flight.trajectory();
    const double tau0 = std::max(0.0, t - flight.startTime());
    const Exemption exempt = exemption(mode());
    BackupVerdict v = safety.check(flown, tau0, config.collision_check_interval + config.safety.latency,
                                   ruleSurfaces(flown.position(tau0), exempt), exempt);
    if (!v.safe) {
      ++stats.backup_replans;
      return "no verified backup (" + v.problem + ")";
    }
    backup = {flight.version(), v.commit_time, std::move(v.backup)};
  }
  // Once anything changed after the trajectory was planned, the look-ahead window keeps sliding with
  // every check: a collision beyond the horizon now comes within it later.
  if (mapVersion() == planned_map_version && surface_version == planned_surface_version) return {};
  return monitorChanges(t, approaching);
}

Navigator::Impl::TouchStop Navigator::Impl::monitorTouch(double t) {
  // The segment was checked against the map when it was chosen, with unknown space free; what it enters
  // since must be seen before the vehicle is there, as on any other trajectory.
  if (!config.safety.enabled || !flight.trajectory() || !touch.action() ||
      t - last_check_time < config.collision_check_interval)
    return {};
  last_check_time = t;
  const MinSnapTrajectory& flown = *flight.trajectory();
  const double tau0 = std::max(0.0, t - flight.startTime());
  const Exemption exempt = exemption(mode());
  BackupVerdict v = safety.check(flown, tau0, config.collision_check_interval + config.safety.latency,
                                 ruleSurfaces(flown.position(tau0), exempt), exempt);
  if (v.safe) {
    backup = {flight.version(), v.commit_time, std::move(v.backup)};
    return {};
  }
  // While the tips are short of the target's plane (by the safety's surface margin: a detected plane is
  // a few centimetres off its pane), whatever stands on the plane (its frame, depth the glass returned,
  // another surface beside it) is what they meet first: the touch goes on. Once they are past it
  // without contact the surface is open there, and the body goes on only where the tips do: past a
  // mapped obstacle on the plane in front of them, not one beside them (the body would meet the post a
  // partial polygon's centroid lies near) nor another surface; it stops, and the surface is
  // invalidated. Unseen space is never exempt (past the plane with it inside its sphere, nothing
  // verifies a stop), nor is anything once the body is past the plane.
  const TouchAction& a = *touch.action();
  const Plane plane = Plane::fromPointNormal(a.target, a.normal);
  const VolumetricMapConfig& mc = vmap.config();
  const Eigen::Vector3d body = flown.position(tau0);
  const bool on_plane = !v.unobserved && plane.signedDistance(body) > 0 &&
                        std::abs(plane.signedDistance(v.where)) < mc.collision_radius + mc.resolution;
  const bool open = tipsPast(a, body, config.safety.surface_margin);
  if (on_plane &&
      (!open || (!vmap.isFree(v.where) && !blockedBesideTips(a, smap.surface(touch.targetId()), v.where))))
    return {};
  ++stats.touch_safety_stops;
  return {"no verified backup (" + v.problem + ")", v.where, on_plane && open};
}

std::string Navigator::Impl::monitorChanges(double t, bool approaching) {
  const bool surfaces_changed = surface_version != checked_surface_version;
  last_check_time = t;
  checked_surface_version = surface_version;
  const ObstacleSet blocked = obstacleIds();
  const MinSnapTrajectory& flown = *flight.trajectory();
  const SurfaceObstacles& free = planning.checker(approaching ? withAllActionable(blocked) : blocked);
  const double tau0 = std::max(0.0, t - flight.startTime());
  const double tau1 = std::min(flown.duration(), tau0 + config.collision_horizon);
  const double dt = config.planning.search.check_step / config.planning.limits.max_velocity;
  for (double tau = tau0;; tau += dt) {
    const double ts = std::min(tau, tau1);
    if (!free.isFree(flown.position(ts))) {
      ++stats.collision_replans;
      return detail::concat("the trajectory collides at t + ", ts - tau0, " s");
    }
    if (ts >= tau1) break;
  }
  if (approaching) {
    // The target may have moved with new detections: its ready pose is where the touch must start.
    const std::optional<TouchAction>& a = touch.action();
    if (!surfaces_changed || !a || !smap.contains(a->surface_id)) return {};
    const GlassSurface& s = smap.surface(a->surface_id);
    try {
      // Judged from the side the action was prepared for: an approach round the pane's edge passes its
      // plane, and from the far side the ready pose would flip across it on every check.
      TouchAction now = touch.planner().prepare(s, a->ready_position, touch.aim());
      if (!touch.aimShift().isZero()) now = touch.planner().aimedAt(now, now.target + touch.aimShift());
      const double shift = (now.ready_position - a->ready_position).norm();
      if (shift > config.ready_tolerance) {
        ++stats.safety_replans;
        return detail::concat("surface ", s.id, " moved: its ready pose shifted by ", shift, " m");
      }
    } catch (const Error&) {
      return detail::concat("surface ", s.id, " became degenerate");
    }
    return {};
  }
  if (!surfaces_changed) return {};
  if (const auto c = findFirstGlassCrossing(flown, safetyList(blocked), config.planning, tau0)) {
    ++stats.safety_replans;
    return detail::concat("surface ", c->surface_id, " crosses the trajectory");
  }
  if (const auto g = firstGraze(flown, blocked, tau0)) {
    ++stats.safety_replans;
    return detail::concat("the trajectory passes ", g->distance, " m from surface ", g->surface_id);
  }
  return {};
}

}  // namespace glassnav
