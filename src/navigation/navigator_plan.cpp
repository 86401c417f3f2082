// Trajectory planning for the navigator's decisions (through its MotionPlanner: bounds-margin retries,
// moving starts and ends), the approach, braking, slower plans for the committed-safe rule, and the
// monitor that checks the trajectory being flown against new depth and new surfaces.
#include "glassnav/error.hpp"
#include "glassnav/planning/time_allocation.hpp"
#include "navigator_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

ReplanResult Navigator::Impl::planTo(const VehicleState& start, const Eigen::Vector3d& target,
                                     const GoalOptions& options) {
  const ScopedTimer timer(stats.timing.planning);
  return planner.planTo(start, target, options);
}

std::optional<SurfaceApproach> Navigator::Impl::firstGraze(const MinSnapTrajectory& trajectory,
                                                           const std::set<int>& exclude,
                                                           double t_begin) const {
  return firstSurfaceApproach(trajectory, safetyList(exclude), config.planning.vehicle_radius,
                              config.planning.safety_sample_interval, t_begin, true);
}

void Navigator::Impl::brake(double t, const VehicleState& state, const std::set<int>& ids,
                            const std::string& why) {
  MinSnapTrajectory verified;
  std::string how;
  if (verifiedStop(t, state, verified, how)) {
    setTrajectory(std::move(verified), t, NavigatorMode::Following, why + " (" + how + ")");
    // A stop ends at rest: its own end is its backup.
    const double end = trajectory->duration();
    backup = {trajectory_version, end, holdTrajectory(trajectory->position(end), trajectory->yaw(end))};
    return;
  }
  configureObstacles(ids);
  const StopPlan stop = brakeToRest(state, obstacles, planner, config.rest_speed, stats.timing.planning);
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
  const double tau = t - start_time;
  if (trajectory && backup.version == trajectory_version && tau <= backup.commit_time) {
    MinSnapTrajectory spliced = spliceTrajectory(*trajectory, tau, backup.commit_time, backup.brake,
                                                 config.planning.yaw_sample_interval);
    const BackupVerdict v = safety.check(spliced, 0.0, spliced.duration(), surfaces, exemptId(mode));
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
  return false;
}

std::optional<MinSnapTrajectory> Navigator::Impl::slowDown(const MinSnapTrajectory& candidate,
                                                           const VehicleState& state, double scale,
                                                           std::optional<double> final_yaw) {
  std::vector<Eigen::Vector3d> waypoints;
  std::vector<double> durations;
  for (size_t i = 0; i < candidate.segments().size(); ++i) {
    waypoints.push_back(candidate.position(candidate.segmentStart(i)));
    durations.push_back(candidate.segments()[i].duration);
  }
  waypoints.push_back(candidate.position(candidate.duration()));
  const EndpointDerivatives begin{candidate.velocity(0.0), candidate.acceleration(0.0)};
  const EndpointDerivatives end{candidate.velocity(candidate.duration()), Eigen::Vector3d::Zero()};
  const std::optional<TrajectoryResult> tr = planner.solveScaled(waypoints, durations, scale, begin, end);
  if (!tr) return std::nullopt;
  MinSnapTrajectory out = tr->trajectory;
  out.setYaw(planYaw(out, state.yaw, state.yaw_rate, final_yaw, config.planning));
  return out;
}

bool Navigator::Impl::lookBack(double t, const VehicleState& state, const Eigen::Vector3d& where,
                               const std::optional<Eigen::Vector3d>& target, const std::string& why) {
  if (!config.safety.enabled || state.velocity.norm() >= config.rest_speed) return false;
  // In view once the elevation angle is inside the camera's half field of view (with a margin).
  const double half_vfov = std::atan(0.5 * intrinsics.height / intrinsics.fy);
  // How much farther away horizontally than `from` the camera must be to see `p` [m] (≤ 0: in view).
  const auto backNeeded = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& from) {
    const Eigen::Vector3d d = p - from;
    return (std::abs(d.z()) + 0.5 * vmap.config().resolution) / std::tan(0.8 * half_vfov) - std::hypot(d.x(), d.y());
  };
  // A straight move from here to `to` facing `face` (turning on the spot first), unchecked.
  const auto straightMove = [&](const Eigen::Vector3d& to, double face) -> std::optional<MinSnapTrajectory> {
    TrajectoryResult tr = generateTrajectory({state.position, to}, {}, {}, config.planning.limits,
                                             config.planning.time_allocation);
    if (!tr.ok()) return std::nullopt;
    tr.trajectory.setYaw(YawProfile::constant(face, tr.trajectory.duration()));
    if (std::abs(wrapAngle(face - state.yaw)) <= 1e-3) return std::move(tr.trajectory);
    return turnFirst(tr.trajectory, state.yaw, config.planning.limits, config.planning.yaw_sample_interval);
  };
  // A climb or descent to a target out of view is seen whole from far enough back: otherwise each
  // look-back shows only the next voxels of the column, and the vehicle creeps up it.
  Eigen::Vector3d look = where;
  if (target && backNeeded(*target, state.position) > backNeeded(where, state.position)) look = *target;
  const double back = std::clamp(backNeeded(look, state.position), 0.3, 3.0);
  const double away_heading = [&] {
    const Eigen::Vector3d d = state.position - look;
    return std::hypot(d.x(), d.y()) > 1e-3 ? std::atan2(d.y(), d.x()) : state.yaw + M_PI;
  }();
  const std::vector<GlassSurface> surfaces = ruleSurfaces(state.position);
  // Straight away from it first (usually the way it came, swept), then turning off that line: the
  // nearest verified vantage point from which it is in view, else the verified one that sees most.
  std::optional<MinSnapTrajectory> move;
  double moved = 0.0, best_gap = std::numeric_limits<double>::infinity();
  Eigen::Vector3d back_to = state.position;
  double heading = state.yaw;
  for (const double turn : {0.0, M_PI / 4, -M_PI / 4, M_PI / 2, -M_PI / 2, 3 * M_PI / 4, -3 * M_PI / 4}) {
    const Eigen::Vector3d away(std::cos(away_heading + turn), std::sin(away_heading + turn), 0.0);
    for (double s = 0.15; s <= back + 1e-9; s += 0.15) {
      const Eigen::Vector3d to = state.position + s * away;
      const double gap = backNeeded(look, to);
      if (gap >= best_gap) continue;
      if (!safety.isSafe(to, surfaces)) break;  // farther along this line crosses it
      const Eigen::Vector3d d = look - to;
      const double face = std::hypot(d.x(), d.y()) > 1e-3 ? std::atan2(d.y(), d.x()) : state.yaw;
      std::optional<MinSnapTrajectory> m = straightMove(to, face);
      if (!m) continue;
      if (!safety.check(*m, 0.0, m->duration(), surfaces).safe) break;
      move = std::move(m);
      moved = s;
      best_gap = gap;
      back_to = to;
      heading = face;
      if (gap <= 0) break;  // in view from here: the nearest such point on this line
    }
    if (best_gap <= 0) break;
  }
  // Not as far back as the camera needs, because nothing round the body has been seen (at take-off, or
  // after a climb): look round first, once per place. A turn on the spot sweeps no new space.
  const bool scanned = std::any_of(scanned_at.begin(), scanned_at.end(), [&](const Eigen::Vector3d& p) {
    return (p - state.position).norm() < config.safety.look_around_spacing;
  });
  if (best_gap > 0 && !scanned) {
    scanned_at.push_back(state.position);
    ++stats.look_arounds;
    setTrajectory(turnOnSpot(state.position, state.yaw, 2.0 * M_PI, config.planning.limits,
                             config.planning.yaw_sample_interval),
                  t, NavigatorMode::Following,
                  why + "; turning a full circle on the spot to observe the space round the body");
    backup = {trajectory_version, trajectory->duration(), holdTrajectory(state.position, state.yaw)};
    return true;
  }
  if (!move) {
    // Nowhere to move beside it (e.g. sunk a little below the take-off space, with the unseen floor
    // under the body): back along the way it came, which the body swept, toward where it could move.
    for (auto it = came_from.rbegin(); it != came_from.rend() && !move; ++it) {
      if ((*it - state.position).norm() < 0.1) continue;
      std::optional<MinSnapTrajectory> m = straightMove(*it, state.yaw);
      if (!m || !safety.check(*m, 0.0, m->duration(), surfaces).safe) continue;
      move = std::move(m);
      moved = (*it - state.position).norm();
      back_to = *it;
      heading = state.yaw;
    }
  }
  if (!move) return false;
  ++stats.look_backs;
  setTrajectory(std::move(*move), t, NavigatorMode::Following,
                detail::concat(why, "; backing off ", moved, " m to look at the unobserved space at (",
                               look.transpose(), ")"));
  backup = {trajectory_version, trajectory->duration(), holdTrajectory(back_to, heading)};
  return true;
}

bool Navigator::Impl::commit(double t, const VehicleState& state, MinSnapTrajectory candidate,
                             NavigatorMode new_mode, const std::string& why, std::optional<double> final_yaw,
                             std::string& problem) {
  if (!config.safety.enabled) {
    setTrajectory(std::move(candidate), t, new_mode, why);
    return true;
  }
  const double horizon = config.collision_check_interval + config.safety.latency;
  const std::vector<GlassSurface> surfaces = ruleSurfaces(state.position);
  const int exempt = exemptId(new_mode);
  std::string note;
  // Look before moving: from rest, face the direction of travel before leaving.
  if (state.velocity.norm() < config.rest_speed && new_mode != NavigatorMode::Touching) {
    if (const auto heading = firstHeading(candidate)) {
      if (std::abs(wrapAngle(*heading - state.yaw)) > config.safety.max_heading_error) {
        candidate.setYaw(planYaw(candidate, *heading, 0.0, final_yaw, config.planning));
        candidate = turnFirst(candidate, state.yaw, config.planning.limits, config.planning.yaw_sample_interval);
        ++stats.turns_first;
        note = "; turning to face the direction of travel first";
      }
    }
  }
  BackupVerdict v = safety.check(candidate, 0.0, horizon, surfaces, exempt);
  if (v.safe) {
    setTrajectory(std::move(candidate), t, new_mode, why + note);
    backup = {trajectory_version, v.commit_time, std::move(v.backup)};
    return true;
  }
  problem = v.problem;
  unsafe_where = v.unobserved.value_or(v.where);
  // A slower plan deviates a little from the checked one: it must not cross a surface the planner does
  // not already avoid.
  std::vector<GlassSurface> crossing_list;
  for (const GlassSurface& s : surfaces)
    if (s.id != exempt && !obstacles.containsId(s.id)) crossing_list.push_back(s);
  for (const double scale : config.safety.slowdown_scales) {
    std::optional<MinSnapTrajectory> slower = slowDown(candidate, state, scale, final_yaw);
    if (!slower) continue;
    if (findFirstGlassCrossing(*slower, crossing_list, config.planning)) continue;
    BackupVerdict w = safety.check(*slower, 0.0, horizon, surfaces, exempt);
    if (!w.safe) continue;
    ++stats.slowed_plans;
    setTrajectory(std::move(*slower), t, new_mode,
                  detail::concat(why, note, "; flown ", scale, "x slower so that its backup stays in observed space"));
    backup = {trajectory_version, w.commit_time, std::move(w.backup)};
    return true;
  }
  return false;
}

ReplanResult Navigator::Impl::planApproach(const TouchAction& action, const VehicleState& state) {
  // TouchActionPlanner::planApproach's goal options, through planTo for its handling of moving starts.
  GoalOptions arrive;
  arrive.velocity = config.planning.touch.arrive_at_rest ? Eigen::Vector3d::Zero() : action.touch_velocity;
  arrive.yaw = action.yaw;
  ReplanResult r = planTo(state, action.ready_position, arrive);
  if (r.ok() || (state.position - action.ready_position).norm() > 2.0 * config.planning.search.resolution ||
      state.velocity.norm() > config.rest_speed)
    return r;
  // Already at the ready pose (e.g. back from an aborted touch): back off along n and come again, so
  // that the touch still starts at v_touch.
  const Eigen::Vector3d back = action.ready_position + 0.3 * action.normal;
  EndpointDerivatives end;
  end.velocity = config.planning.touch.arrive_at_rest ? Eigen::Vector3d::Zero() : action.touch_velocity;
  const TrajectoryResult tr =
      generateTrajectory({state.position, back, action.ready_position}, {state.velocity, state.acceleration},
                         end, config.planning.limits, config.planning.time_allocation);
  if (!tr.ok() || planner.firstCollision(tr.trajectory)) return r;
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
  if (!trajectory || t - last_check_time < config.collision_check_interval) return {};
  // The step out starts inside the map's clearance by definition; stepOut checked its way itself.
  if (stepping_out) return {};
  if (config.safety.enabled) {
    // The committed-safe rule at every check: the horizon slides along the trajectory, so even with
    // nothing new the backup may now reach space that has not been observed.
    last_check_time = t;
    const double tau0 = std::max(0.0, t - start_time);
    BackupVerdict v = safety.check(*trajectory, tau0, config.collision_check_interval + config.safety.latency,
                                   ruleSurfaces(trajectory->position(tau0)), exemptId(mode));
    if (!v.safe) {
      ++stats.backup_replans;
      return "no verified backup (" + v.problem + ")";
    }
    backup = {trajectory_version, v.commit_time, std::move(v.backup)};
  }
  // Once anything changed after the trajectory was planned, the look-ahead window keeps sliding with
  // every check: a collision beyond the horizon now comes within it later.
  if (map_version == planned_map_version && surface_version == planned_surface_version) return {};
  const bool surfaces_changed = surface_version != checked_surface_version;
  last_check_time = t;
  checked_surface_version = surface_version;

  const std::set<int> blocked = obstacleIds();
  configureObstacles(approaching ? withAllActionable(blocked) : blocked);
  const double tau0 = std::max(0.0, t - start_time);
  const double tau1 = std::min(trajectory->duration(), tau0 + config.collision_horizon);
  const double dt = config.planning.search.check_step / config.planning.limits.max_velocity;
  for (double tau = tau0;; tau += dt) {
    const double ts = std::min(tau, tau1);
    if (!obstacles.isFree(trajectory->position(ts))) {
      ++stats.collision_replans;
      return detail::concat("the trajectory collides at t + ", ts - tau0, " s");
    }
    if (ts >= tau1) break;
  }
  if (approaching) {
    // The target may have moved with new detections: its ready pose is where the touch must start.
    if (surfaces_changed && touch && smap.contains(touch->surface_id)) {
      const GlassSurface& s = smap.surface(touch->surface_id);
      try {
        const TouchAction now = touch_planner.prepare(s, trajectory->position(tau0), touch_crossing);
        if ((now.ready_position - touch->ready_position).norm() > config.ready_tolerance) {
          ++stats.safety_replans;
          return detail::concat("surface ", s.id, " moved: its ready pose shifted by ",
                                (now.ready_position - touch->ready_position).norm(), " m");
        }
      } catch (const Error&) {
        return detail::concat("surface ", s.id, " became degenerate");
      }
    }
    return {};
  }
  if (surfaces_changed) {
    if (const auto c = findFirstGlassCrossing(*trajectory, safetyList(blocked), config.planning, tau0)) {
      ++stats.safety_replans;
      return detail::concat("surface ", c->surface_id, " crosses the trajectory");
    }
    if (const auto g = firstGraze(*trajectory, blocked, tau0)) {
      ++stats.safety_replans;
      return detail::concat("the trajectory passes ", g->distance, " m from surface ", g->surface_id);
    }
  }
  return {};
}

}  // namespace glassnav
