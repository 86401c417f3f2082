// The decision of fig:system: standard trajectory → safety check → follow, or touch the first
// surface in the way (Smart: or fly a detour), or hover when no feasible path remains.
#include "glassnav/error.hpp"
#include "navigator_impl.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double durationOf(const ReplanResult& r) {
  return r.ok() ? r.trajectory.duration() : kInf;
}

std::string describe(const ReplanResult& r) {
  return r.message.empty() ? std::string(toString(r.status))
                           : std::string(toString(r.status)) + " (" + r.message + ")";
}

}  // namespace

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

bool Navigator::Impl::stepOut(double t, const VehicleState& state, const std::set<int>& blocked,
                              const std::string& why) {
  // Really too close (stepOutTarget says so too): leave the obstacle set as it is.
  const double body = config.planning.vehicle_radius + 0.5 * vmap.config().resolution;
  if (voxelClearance(vmap, state.position, body + vmap.config().resolution) < body) return false;
  configureObstacles(blocked);
  const std::optional<Eigen::Vector3d> best =
      stepOutTarget(vmap, obstacles, state.position, config.planning.vehicle_radius);
  if (best) {
    const double d = (*best - state.position).norm();
    TrajectoryResult out = generateTrajectory({state.position, *best}, {}, {}, config.planning.limits,
                                              config.planning.time_allocation);
    if (!out.ok()) return false;
    out.trajectory.setYaw(YawProfile::constant(state.yaw, out.trajectory.duration()));
    ++stats.step_outs;
    setTrajectory(std::move(out.trajectory), t, NavigatorMode::Following,
                  detail::concat(why, "; at rest within the map's clearance: stepping out ", d, " m"));
    stepping_out = true;
    return true;
  }
  return false;
}

ReplanResult Navigator::Impl::planStandard(const VehicleState& state, std::set<int>& blocked) {
  configureObstacles(blocked);
  ReplanResult r = planTo(state, *goal);
  if (r.status == PlanStatus::StartBlocked && obstacles.blockedBySurface(state.position) &&
      vmap.isFree(state.position)) {
    // The vehicle itself is within the clearance of a surface obstacle (seen late, or grown by a new
    // detection): lift those surfaces for this plan; the safety check then sees them again.
    for (auto it = blocked.begin(); it != blocked.end();) {
      const GlassSurface& s = smap.surface(*it);
      if (distanceToSurfacePolygon(s.frame, s.polygon, state.position) < obstacles.clearance())
        it = blocked.erase(it);
      else
        ++it;
    }
    configureObstacles(blocked);
    r = planTo(state, *goal);
  }
  ++stats.replans;
  if (!r.ok()) ++stats.failed_replans;
  return r;
}

void Navigator::Impl::decide(double t, const VehicleState& measured, const std::string& why) {
  goal_changed = false;
  touch.reset();
  touch_crossing.reset();
  touch_confirmed = false;
  return_pending = false;
  if (!goal) {
    brake(t, plannable(measured), obstacleIds(), "no goal");
    mode = NavigatorMode::Idle;
    return;
  }
  const VehicleState state = plannable(measured);
  if ((state.position - *goal).norm() <= config.goal_tolerance && state.velocity.norm() < config.rest_speed) {
    setTrajectory(holdTrajectory(state.position, state.yaw), t, NavigatorMode::Reached, "goal reached");
    return;
  }
  std::string notes;
  std::set<int>
      grazed;  // surfaces the plan passed too close to without crossing: obstacles for this decision
  for (int iteration = 0; iteration < config.max_decision_iterations; ++iteration) {
    std::set<int> blocked = obstacleIds();
    blocked.insert(grazed.begin(), grazed.end());
    const ReplanResult standard = planStandard(state, blocked);
    if (!standard.ok() && !detoured.empty()) {
      // A detour was a choice made with the surfaces known then; a surface seen since may close it.
      // Lift the choices and decide again with touching allowed.
      notes += "; no path with the detour choices: lifted";
      detoured.clear();
      continue;
    }
    if (!standard.ok()) {
      const bool dynamics =
          standard.status == PlanStatus::Infeasible || standard.status == PlanStatus::InCollision;
      if (dynamics && state.velocity.norm() > config.rest_speed) {
        // Not a lack of paths but of a trajectory from this speed: stop, and decide again at rest.
        brake(t, state, blocked,
              why + notes + "; no trajectory from this speed (" + describe(standard) + "): braking first");
        return;
      }
      if (standard.status == PlanStatus::StartBlocked && !vmap.isFree(state.position) &&
          state.velocity.norm() <= config.rest_speed &&
          stepOut(t, state, blocked, why + notes + "; " + describe(standard)))
        return;
      enterHover(t, measured, why + notes + "; no feasible path: " + describe(standard));
      return;
    }
    const auto crossing = findFirstGlassCrossing(standard.trajectory, safetyList(blocked), config.planning);
    if (!crossing) {
      if (const auto graze = firstGraze(standard.trajectory, blocked, 0.0)) {
        grazed.insert(graze->surface_id);
        notes += detail::concat("; passes ", graze->distance, " m from the edge of surface ",
                                graze->surface_id, ": kept clear of it");
        continue;
      }
      std::string problem;
      if (commit(t, state, standard.trajectory, NavigatorMode::Following, why + notes, std::nullopt, problem))
        return;
      const std::string unsafe = why + notes + "; no plan with a verified backup (" + problem + ")";
      if (!lookBack(t, state, unsafe_where, goal, unsafe)) brake(t, state, blocked, unsafe + ": stopping");
      return;
    }
    const GlassSurface& surface = smap.surface(crossing->surface_id);
    if (config.policy == TouchPolicy::NoContact || faulted()) {
      // Only a surface the vehicle itself stands at can be left in the way; it cannot be touched.
      enterHover(t, measured,
                 detail::concat(why, notes, "; no feasible path: surface ", surface.id, " is in the way and ",
                                faulted() ? "the contact sensor is faulted" : "the policy never touches"));
      return;
    }
    std::string note;
    const Choice choice = considerTouch(t, state, surface, *crossing, blocked, note);
    if (choice != Choice::Unreachable) {
      reason = why + notes + "; " + note;
      return;
    }
    notes += "; " + note;
  }
  enterHover(t, measured, why + notes + "; no feasible path within max_decision_iterations");
}

void Navigator::Impl::enterHover(double t, const VehicleState& measured, const std::string& why) {
  touch.reset();
  touch_crossing.reset();
  next_retry_time = t + config.hover_retry_interval;
  if (mode == NavigatorMode::Hovering && trajectory) {
    reason = why;  // keep braking / holding as before: a failed retry changes nothing
    return;
  }
  MinSnapTrajectory verified;
  std::string how;
  if (verifiedStop(t, plannable(measured), verified, how)) {
    setTrajectory(std::move(verified), t, NavigatorMode::Hovering, why + "; " + how);
    return;
  }
  configureObstacles(obstacleIds());
  const StopPlan stop = planStop(plannable(measured), config.planning, &obstacles, config.rest_speed,
                                 config.planning.search.check_step);
  if (config.safety.enabled) {
    ++stats.last_resort_stops;
    how = "last resort, not verified in observed free space: " + stop.message;
  } else {
    how = stop.message;
  }
  setTrajectory(stop.trajectory, t, NavigatorMode::Hovering, why + "; " + how);
}

bool Navigator::Impl::touchSegmentClear(const TouchAction& action, const std::set<int>& blocked) {
  // Where the touch passes the surface itself (within the clearance of its plane) only the safety
  // check's polygon matters; before and behind it the vehicle must be free, or an opening would lead
  // it into whatever lies beyond.
  configureObstacles(blocked);
  const Plane plane = Plane::fromPointNormal(action.target, action.normal);
  const double length = (action.end_position - action.ready_position).norm();
  const double step = config.planning.search.check_step;
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p =
        action.ready_position + (action.end_position - action.ready_position) * (static_cast<double>(i) / n);
    if (std::abs(plane.signedDistance(p)) < obstacles.clearance()) continue;
    if (!obstacles.isFree(p)) return false;
  }
  return true;
}

Navigator::Impl::Choice Navigator::Impl::considerTouch(double t, const VehicleState& state,
                                                       const GlassSurface& surface,
                                                       const GlassCrossing& crossing,
                                                       const std::set<int>& blocked, std::string& why) {
  // Smart aims at the crossing point; where that touch cannot be flown (its segment meets the frame or
  // what lies behind), the centroid may still be touched, as the paper does.
  std::vector<std::optional<Eigen::Vector3d>> aims;
  if (config.policy == TouchPolicy::Smart) aims.push_back(crossing.point);
  aims.push_back(std::nullopt);
  TouchAction action;
  ReplanResult approach;
  std::string problem;
  std::optional<Eigen::Vector3d> used_aim;
  // Approach against every actionable surface (the target included): it must not pass another
  // potential pane on the way, and it ends δ_s in front of the target.
  std::set<int> approach_set = withAllActionable(blocked);
  // A vehicle already within the clearance of a surface (it braked late in front of it) must still be
  // able to leave it: that surface is not an obstacle for its approach.
  for (auto it = approach_set.begin(); it != approach_set.end();) {
    const GlassSurface& s = smap.surface(*it);
    if (distanceToSurfacePolygon(s.frame, s.polygon, state.position) < obstacles.clearance())
      it = approach_set.erase(it);
    else
      ++it;
  }
  for (const auto& aim : aims) {
    try {
      action = touch_planner.prepare(surface, state.position, aim);
    } catch (const Error& e) {
      markUnreachable(surface.id);
      why = detail::concat("surface ", surface.id, " cannot be touched (", e.what(), "): an obstacle");
      return Choice::Unreachable;
    }
    configureObstacles(approach_set);
    std::string found;
    if (!obstacles.bounds().contains(action.ready_position)) {
      found = "its ready pose is outside the bounds";
    } else if (!obstacles.isFree(action.ready_position)) {
      found = "its ready pose is in an obstacle";
    } else if (!touchSegmentClear(action, blocked)) {
      found = "its touch segment runs into an obstacle";
    }
    if (found.empty()) {
      configureObstacles(approach_set);
      approach = planApproach(action, state);
      const bool dynamics =
          approach.status == PlanStatus::Infeasible || approach.status == PlanStatus::InCollision;
      if (!approach.ok() && dynamics && state.velocity.norm() > config.rest_speed) {
        // Too fast to reach the ready pose from here (a surface seen late): that says nothing about the
        // surface. Brake, and decide again at rest.
        brake(t, state, approach_set,
              detail::concat("the approach to surface ", surface.id, " is not feasible at ",
                             state.velocity.norm(), " m/s (", describe(approach), "): braking first"));
        why = reason;
        return Choice::Brake;
      }
      if (!approach.ok()) found = "its approach failed: " + describe(approach);
    }
    if (found.empty()) {
      problem.clear();
      used_aim = aim;
      break;
    }
    problem = problem.empty() ? found : problem + "; at the centroid: " + found;
  }
  if (!problem.empty()) {
    markUnreachable(surface.id);
    why = detail::concat("surface ", surface.id, " unreachable (", problem, "): an obstacle");
    return Choice::Unreachable;
  }
  if (config.policy == TouchPolicy::Smart) {
    std::set<int> detour_set;
    if (auto detour = smartDetour(t, state, surface, action, approach, blocked, detour_set)) {
      detoured.insert(detour_set.begin(), detour_set.end());
      ++stats.detours_instead_of_touch;
      const SmartDecision& d = stats.smart_decisions.back();
      const std::string what = detail::concat("detour around surface ", surface.id, " (", d.detour, " s <= ",
                                              config.detour_advantage, " x touch ", d.expected_touch, " s)");
      std::string unsafe;
      if (!commit(t, state, detour->trajectory, NavigatorMode::Following, what, std::nullopt, unsafe)) {
        brake(t, state, detour_set, what + "; no verified backup (" + unsafe + "): stopping");
        why = reason;
        return Choice::Brake;
      }
      on_detour = true;
      why = reason;
      return Choice::Detour;
    }
  }
  touch = action;
  touch_crossing = used_aim;
  std::string unsafe;
  if (!commit(t, state, approach.trajectory, NavigatorMode::Approaching,
              detail::concat("approach surface ", surface.id, " to touch it"), action.yaw, unsafe)) {
    touch.reset();
    touch_crossing.reset();
    const std::string what =
        detail::concat("the approach to surface ", surface.id, " has no verified backup (", unsafe, ")");
    if (!lookBack(t, state, unsafe_where, action.ready_position, what)) brake(t, state, approach_set, what + ": stopping");
    why = reason;
    return Choice::Brake;
  }
  why = reason;
  return Choice::Touch;
}

std::optional<ReplanResult> Navigator::Impl::smartDetour(
    double t, const VehicleState& state, const GlassSurface& surface, const TouchAction& action,
    const ReplanResult& approach, const std::set<int>& blocked, std::set<int>& detour_set) {
  const TouchActionConfig& tc = config.planning.touch;
  SmartDecision d;
  d.surface_id = surface.id;
  d.time = t;
  const double t_approach = approach.trajectory.duration();
  const double t_touch = touch_planner.planTouch(action).duration();

  // Touching and flying on even if the surface turns out to be open: from the end position on.
  configureObstacles(blocked);
  VehicleState end;
  end.position = action.end_position;
  end.velocity = tc.arrive_at_rest ? Eigen::Vector3d::Zero() : action.touch_velocity;
  end.yaw = action.yaw;
  const double t_after = durationOf(planTo(end, *goal));
  d.touch_if_open = t_approach + t_touch + t_after;

  // The detour: this surface and every blocking one the detour would cross are obstacles.
  detour_set = blocked;
  detour_set.insert(surface.id);
  std::optional<ReplanResult> detour;
  for (int k = 0; k < config.max_decision_iterations; ++k) {
    configureObstacles(detour_set);
    ReplanResult r = planTo(state, *goal);
    if (!r.ok()) break;
    const auto c = findFirstGlassCrossing(r.trajectory, safetyList(detour_set), config.planning);
    const auto g = c ? std::nullopt : firstGraze(r.trajectory, detour_set, 0.0);
    if (!c && !g) {
      detour = std::move(r);
      break;
    }
    detour_set.insert(c ? c->surface_id : g->surface_id);
  }
  d.detour = detour ? detour->trajectory.duration() : kInf;

  // If it is glass: touch to contact, back to the ready pose, then the detour from there.
  const double to_contact = std::max(0.0, tc.start_distance - contact.reach()) / tc.touch_velocity;
  VehicleState stopped;
  stopped.position = action.target + std::min(contact.reach(), tc.start_distance) * action.normal;
  stopped.yaw = action.yaw;
  const TrajectoryResult back = touch_planner.planReturn(action, stopped);
  VehicleState ready;
  ready.position = action.ready_position;
  ready.yaw = action.yaw;
  configureObstacles(detour_set);
  const double from_ready = durationOf(planTo(ready, *goal));
  d.touch_if_glass = t_approach + to_contact + (back.ok() ? back.trajectory.duration() : 0.0) + from_ready;

  d.p_glass = config.weight_by_confidence ? std::clamp(surface.confidence, 0.0, 1.0) : 1.0;
  // Unweighted, the touch is judged by its best case: a detour no longer than touching an opening can
  // never lose. Weighted, by its expectation over P(glass).
  d.expected_touch = config.weight_by_confidence
                         ? d.p_glass * d.touch_if_glass + (1.0 - d.p_glass) * d.touch_if_open
                         : d.touch_if_open;
  d.chose_detour = detour && d.detour <= config.detour_advantage * d.expected_touch;
  stats.smart_decisions.push_back(d);
  if (!d.chose_detour) return std::nullopt;
  return detour;
}

}  // namespace glassnav
