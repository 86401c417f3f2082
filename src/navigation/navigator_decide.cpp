// The decision of fig:system: standard trajectory → safety check → follow, or the first surface in the
// way goes to the touch-or-detour choice (navigator_choice.cpp), or hover when no feasible path remains.
#include "glassnav/error.hpp"
#include "navigator_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

void Navigator::Impl::markUnreachable(int id) {
  unreachable[id] = smap.surface(id).centroid;
  if (unreachable_ever.insert(id).second) ++stats.unreachable_surfaces;
}

bool Navigator::Impl::reconsiderUnreachable() {
  // A verdict taken on a partial view (the ready pose or touch segment met the frame of a pane seen in
  // part) must not close the way for the rest of the goal: once the outline has moved as far as an
  // approach would be replanned for, the surface is judged again.
  bool any = false;
  for (auto it = unreachable.begin(); it != unreachable.end();) {
    if ((smap.surface(it->first).centroid - it->second).norm() > config.ready_tolerance) {
      it = unreachable.erase(it);
      ++stats.reconsidered_surfaces;
      any = true;
    } else {
      ++it;
    }
  }
  return any;
}

bool Navigator::Impl::actOnSightings(const ObstacleSet& blocked, std::string& notes) {
  // min_observations guards against acting on one spurious detection; with every other way closed, a
  // pane seen once is touched (or found unreachable) rather than the goal given up in front of it.
  if (sightings_acted_on || !policy->touches() || faulted()) return false;
  for (const GlassSurface& s : smap.surfaces())
    if (blocked.count(s.id) && sighting(s)) {
      sightings_acted_on = true;
      ++stats.sightings_acted_on;
      notes += "; no path with surfaces seen fewer than min_observations times as obstacles: acted on";
      return true;
    }
  return false;
}

bool Navigator::Impl::stepOut(double t, const VehicleState& state, const ObstacleSet& blocked,
                              const std::string& why) {
  // Really too close (stepOutTarget says so too): stay.
  const double body = config.planning.vehicle_radius + 0.5 * vmap.config().resolution;
  if (voxelClearance(vmap, state.position, body + vmap.config().resolution) < body) return false;
  const std::optional<Eigen::Vector3d> best =
      planning.stepOutTarget(blocked, state.position, config.planning.vehicle_radius, config.step_out);
  if (!best) return false;
  const double d = (*best - state.position).norm();
  TrajectoryResult out = generateTrajectory({state.position, *best}, {}, {}, config.planning.limits,
                                            config.planning.time_allocation);
  if (!out.ok()) return false;
  out.trajectory.setYaw(YawProfile::constant(state.yaw, out.trajectory.duration()));
  ++stats.step_outs;
  setTrajectory(std::move(out.trajectory), t, NavigatorMode::Following,
                detail::concat(why, "; at rest within the map's clearance: stepping out ", d, " m"));
  flight.setLeg(FlightState::Leg::StepOut);
  return true;
}

namespace {

// Distance from `p` to the polyline through `pts` [m] (+inf for none).
double polylineDistance(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d& a = pts[i];
    const Eigen::Vector3d& b = i + 1 < pts.size() ? pts[i + 1] : pts[i];
    const Eigen::Vector3d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + s * ab - p).norm());
  }
  return best;
}

}  // namespace

bool Navigator::Impl::backOut(double t, const VehicleState& state, const ObstacleSet& blocked,
                              const std::string& why) {
  if (came_from.size() < 2) return false;
  const double res = vmap.config().resolution;
  const double body = config.planning.vehicle_radius + 0.5 * res;
  const double start = voxelClearance(vmap, state.position, body + res);
  const CollisionChecker& free = planning.checker(blocked);
  const std::vector<GlassSurface> surfaces = ruleSurfaces(state.position);
  // The body swept the trail, so a straight line that keeps within a fifth of its radius of the trail
  // stays in observed space; the start's clearance may only grow along it.
  const double tube = 0.2 * config.planning.vehicle_radius;
  const double sample = 0.25 * res;
  std::vector<Eigen::Vector3d> trail{state.position};
  for (auto it = came_from.rbegin(); it != came_from.rend(); ++it) {
    trail.push_back(*it);
    const Eigen::Vector3d& p = *it;
    const double d = (p - state.position).norm();
    if (d > config.safety.look_back_max) break;
    if (d < config.safety.trail_min_move) continue;
    bool ok = true;
    const int n = static_cast<int>(std::ceil(d / sample));
    for (int i = 1; i <= n && ok; ++i) {
      const Eigen::Vector3d q = state.position + (static_cast<double>(i) / n) * (p - state.position);
      ok = polylineDistance(trail, q) <= tube && voxelClearance(vmap, q, body + res) >= std::min(start, body) - 1e-9;
    }
    if (!ok) return false;  // farther back along the trail is off the straight line or nearer to something
    if (voxelClearance(vmap, p, body + res) < body || !free.isFree(p) || !safety.isSafe(p, surfaces)) continue;
    TrajectoryResult out = generateTrajectory({state.position, p}, {}, {}, config.planning.limits,
                                              config.planning.time_allocation);
    if (!out.ok()) return false;
    out.trajectory.setYaw(YawProfile::constant(state.yaw, out.trajectory.duration()));
    ++stats.step_outs;
    setTrajectory(std::move(out.trajectory), t, NavigatorMode::Following,
                  detail::concat(why, "; at rest too close to a mapped obstacle to step out: backing out ", d,
                                 " m the way it came"));
    flight.setLeg(FlightState::Leg::StepOut);
    return true;
  }
  return false;
}

ReplanResult Navigator::Impl::planStandard(const VehicleState& state, ObstacleSet& blocked) {
  ReplanResult r = planTo(blocked, state, *flight.goal());
  if (r.status == PlanStatus::StartBlocked && planning.checker(blocked).blockedBySurface(state.position) &&
      vmap.isFree(state.position)) {
    // The vehicle itself is within the clearance of a surface obstacle (seen late, or grown by a new
    // detection): lift those surfaces for this plan; the safety check then sees them again.
    blocked = withoutSurfacesAt(std::move(blocked), state.position);
    r = planTo(blocked, state, *flight.goal());
  }
  ++stats.replans;
  if (!r.ok()) ++stats.failed_replans;
  return r;
}

void Navigator::Impl::decide(double t, const VehicleState& measured, const std::string& why) {
  flight.goalHandled();
  touch.reset();
  if (!flight.goal()) {
    brake(t, plannable(measured), obstacleIds(), "no goal");
    flight.setMode(NavigatorMode::Idle);
    return;
  }
  const VehicleState state = plannable(measured);
  if ((state.position - *flight.goal()).norm() <= config.goal_tolerance &&
      state.velocity.norm() < config.rest_speed) {
    setTrajectory(holdTrajectory(state.position, state.yaw), t, NavigatorMode::Reached, "goal reached");
    return;
  }
  std::string notes;
  ObstacleSet grazed;  // surfaces the plan passed too close to without crossing: obstacles for this decision
  for (int iteration = 0; iteration < config.max_decision_iterations; ++iteration)
    if (decidePass(t, measured, state, why, grazed, notes) == Pass::Done) return;
  enterHover(t, measured, why + notes + "; no feasible path within max_decision_iterations");
}

Navigator::Impl::Pass Navigator::Impl::decidePass(double t, const VehicleState& measured,
                                                  const VehicleState& state, const std::string& why,
                                                  ObstacleSet& grazed, std::string& notes) {
  ObstacleSet blocked = obstacleIds();
  blocked.insert(grazed.begin(), grazed.end());
  // The plan to the goal keeps the rule's clearance from confirmed glass too; touch choices plan with
  // `blocked` as before (an approach ends near the panes it touches).
  ObstacleSet planned = withConfirmed(blocked);
  const ReplanResult standard = planStandard(state, planned);
  // planStandard lifts the surfaces the vehicle itself stands within the clearance of: from `blocked` too.
  for (auto it = blocked.begin(); it != blocked.end();)
    it = planned.count(*it) ? std::next(it) : blocked.erase(it);
  if (!standard.ok()) return noStandardPlan(t, measured, state, why, standard, blocked, notes);
  const auto crossing = findFirstGlassCrossing(standard.trajectory, safetyList(blocked), config.planning);
  if (!crossing) {
    if (const auto graze = firstGraze(standard.trajectory, blocked, 0.0)) {
      grazed.insert(graze->surface_id);
      notes += detail::concat("; passes ", graze->distance, " m from the edge of surface ", graze->surface_id,
                              ": kept clear of it");
      return Pass::Again;
    }
    std::string problem;
    if (commit(t, state, standard.trajectory, planned, NavigatorMode::Following, why + notes, std::nullopt,
               problem))
      return Pass::Done;
    const std::string unsafe = why + notes + "; no plan with a verified backup (" + problem + ")";
    if (!lookBack(t, state, unsafe_where, flight.goal(), unsafe)) brake(t, state, blocked, unsafe + ": stopping");
    return Pass::Done;
  }
  const GlassSurface& surface = smap.surface(crossing->surface_id);
  if (!policy->touches() || faulted()) {
    // Only a surface the vehicle itself stands at can be left in the way; it cannot be touched.
    enterHover(t, measured,
               detail::concat(why, notes, "; no feasible path: surface ", surface.id, " is in the way and ",
                              faulted() ? "the contact sensor is faulted" : "the policy never touches"));
    return Pass::Done;
  }
  std::string note;
  const Choice choice = considerTouch(t, state, surface, *crossing, blocked, note);
  if (choice != Choice::Unreachable) {
    flight.setReason(why + notes + "; " + note);
    return Pass::Done;
  }
  notes += "; " + note;
  return Pass::Again;
}

Navigator::Impl::Pass Navigator::Impl::noStandardPlan(double t, const VehicleState& measured,
                                                      const VehicleState& state, const std::string& why,
                                                      const ReplanResult& standard, const ObstacleSet& blocked,
                                                      std::string& notes) {
  if (!detoured.empty()) {
    // A detour was a choice made with the surfaces known then; a surface seen since may close it.
    // Lift the choices and decide again with touching allowed.
    notes += "; no path with the detour choices: lifted";
    detoured.clear();
    return Pass::Again;
  }
  const bool dynamics = standard.status == PlanStatus::Infeasible || standard.status == PlanStatus::InCollision;
  if (dynamics && state.velocity.norm() > config.rest_speed) {
    // Not a lack of paths but of a trajectory from this speed: stop, and decide again at rest.
    brake(t, state, blocked,
          why + notes + "; no trajectory from this speed (" + describe(standard) + "): braking first");
    return Pass::Done;
  }
  if (standard.status != PlanStatus::StartBlocked && state.velocity.norm() <= config.rest_speed &&
      actOnSightings(blocked, notes))
    return Pass::Again;
  if (standard.status == PlanStatus::StartBlocked && !vmap.isFree(state.position) &&
      state.velocity.norm() <= config.rest_speed &&
      (stepOut(t, state, blocked, why + notes + "; " + describe(standard)) ||
       backOut(t, state, blocked, why + notes + "; " + describe(standard))))
    return Pass::Done;
  enterHover(t, measured, why + notes + "; no feasible path: " + describe(standard));
  return Pass::Done;
}

void Navigator::Impl::enterHover(double t, const VehicleState& measured, const std::string& why) {
  touch.reset();
  next_retry_time = t + config.hover_retry_interval;
  if (mode() == NavigatorMode::Hovering && flight.trajectory()) {
    flight.setReason(why);  // keep braking / holding as before: a failed retry changes nothing
    return;
  }
  MinSnapTrajectory verified;
  std::string how;
  if (verifiedStop(t, plannable(measured), verified, how)) {
    setTrajectory(std::move(verified), t, NavigatorMode::Hovering, why + "; " + how);
    return;
  }
  const StopPlan stop = planning.planStop(obstacleIds(), plannable(measured), config.planning, config.rest_speed,
                                          config.planning.search.check_step);
  if (config.safety.enabled) {
    ++stats.last_resort_stops;
    how = "last resort, not verified in observed free space: " + stop.message;
  } else {
    how = stop.message;
  }
  setTrajectory(stop.trajectory, t, NavigatorMode::Hovering, why + "; " + how);
}

}  // namespace glassnav
