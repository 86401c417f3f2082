// The choice for the first potential surface in the way (subsec:navigation): touch it (aimed as
// planning.touch.target says), or, when the policy weighs detours (Smart), fly round it instead; a
// surface whose touch cannot be flown is unreachable, an obstacle for the rest of the goal.
#include "glassnav/error.hpp"
#include "navigator_impl.hpp"
#include "voxel_keys.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double durationOf(const ReplanResult& r) {
  return r.ok() ? r.trajectory.duration() : kInf;
}


}  // namespace

bool Navigator::Impl::blockedBesideTips(const TouchAction& action, const GlassSurface& target,
                                        const Eigen::Vector3d& p, bool plane_only) const {
  const VolumetricMapConfig& mc = vmap.config();
  if (!mc.bounds.contains(p)) return true;
  const Plane plane = Plane::fromPointNormal(action.target, action.normal);
  // A voxel's centre stands for anything inside it: half its diagonal is added to the reach and kept
  // from the target's outline.
  const double half_diagonal = 0.5 * std::sqrt(3.0) * mc.resolution;
  const double reach = mc.collision_radius + half_diagonal;
  const double band = mc.collision_radius + mc.resolution;
  bool blocked = false;
  navigation_detail::forVoxelSphere(p, reach, mc.resolution, [&](long x, long y, long z) {
    const Eigen::Vector3d c((x + 0.5) * mc.resolution, (y + 0.5) * mc.resolution, (z + 0.5) * mc.resolution);
    if (vmap.state(c) != VoxelState::Occupied) return true;
    const bool on_plane = std::abs(plane.signedDistance(c)) < band;
    if (plane_only && !on_plane) return true;
    // On the plane well inside the target's outline: the pane itself (depth the glass returned),
    // which the tips meet first.
    const Eigen::Vector2d q = target.frame.to2d(c);
    if (on_plane && contains(target.polygon, q) && distanceToBoundary(target.polygon, q) >= half_diagonal)
      return true;
    blocked = true;
    return false;
  });
  return blocked;
}

bool Navigator::Impl::fitTouchEnd(TouchAction& action, const GlassSurface& target,
                                  const std::vector<GlassSurface>& others) const {
  // Past the plane the body follows the tips only where they found it open, and only where it meets
  // nothing beside them: the frame round a partial polygon's centroid, or another surface in the plane.
  // The segment ends before the first place where it would, with room to brake from v_touch; when that
  // leaves the tips short of deciding (past the plane by the surface margin), it cannot be flown.
  const VolumetricMapConfig& mc = vmap.config();
  const Plane plane = Plane::fromPointNormal(action.target, action.normal);
  const double band = mc.collision_radius + mc.resolution;
  const double step = config.planning.search.check_step;
  const TouchActionConfig& tc = config.planning.touch;
  const double braking =
      tc.touch_velocity * config.safety.latency +
      0.5 * tc.touch_velocity * tc.touch_velocity / config.planning.limits.max_acceleration;
  const Eigen::Vector3d from = action.ready_position, to = action.end_position;
  const int n = std::max(1, static_cast<int>(std::ceil((to - from).norm() / step)));
  const auto sample = [&](int i) { return from + (to - from) * (static_cast<double>(i) / n); };
  const double clearance = safety.surfaceClearance();
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p = sample(i);
    const double d = plane.signedDistance(p);
    if (d >= band) continue;  // not yet near the plane
    if (d <= -band) break;    // beyond it: touchSegmentClear's
    bool met = blockedBesideTips(action, target, p, true);
    for (const GlassSurface& s : others)
      met = met || (s.id != target.id && distanceToSurfacePolygon(s.frame, s.polygon, p) < clearance);
    if (!met) continue;
    const int last = i - 1 - static_cast<int>(std::ceil(braking / std::max((to - from).norm() / n, 1e-6)));
    if (last < 0 || !tipsPast(action, sample(last), config.safety.surface_margin)) return false;
    action.end_position = sample(last);
    return true;
  }
  return true;
}

bool Navigator::Impl::touchSegmentClear(const TouchAction& action, const ObstacleSet& blocked) {
  // Where the touch passes the surface itself (within the clearance of its plane) only the safety
  // check's polygon matters: what stands beside the tips there, the segment ends short of
  // (fitTouchEnd). Before and behind the plane the vehicle must be free, or an opening would lead it
  // into whatever lies beyond.
  const SurfaceObstacles& free = planning.checker(blocked);
  const Plane plane = Plane::fromPointNormal(action.target, action.normal);
  const double length = (action.end_position - action.ready_position).norm();
  const double step = config.planning.search.check_step;
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p =
        action.ready_position + (action.end_position - action.ready_position) * (static_cast<double>(i) / n);
    if (std::abs(plane.signedDistance(p)) < free.clearance()) continue;
    if (!free.isFree(p)) return false;
  }
  return true;
}

Navigator::Impl::AimTry Navigator::Impl::tryAim(double t, const VehicleState& state, const GlassSurface& surface,
                                                const TouchAction& action, const ObstacleSet& blocked,
                                                const ObstacleSet& approach_set, ReplanResult& approach) {
  using Outcome = AimTry::Outcome;
  if (!planning.bounds().contains(action.ready_position))
    return {Outcome::ReadyOutside, "its ready pose is outside the bounds"};
  if (!planning.checker(approach_set).isFree(action.ready_position))
    return {Outcome::ReadyBlocked, "its ready pose is in an obstacle"};
  if (!touchSegmentClear(action, blocked)) return {Outcome::SegmentBlocked, "its touch segment runs into an obstacle"};
  approach = planApproach(action, approach_set, state);
  const bool dynamics = approach.status == PlanStatus::Infeasible || approach.status == PlanStatus::InCollision;
  if (!approach.ok() && dynamics && state.velocity.norm() > config.rest_speed) {
    // Too fast to reach the ready pose from here (a surface seen late): that says nothing about the
    // surface. Brake, and decide again at rest.
    brake(t, state, approach_set,
          detail::concat("the approach to surface ", surface.id, " is not feasible at ", state.velocity.norm(),
                         " m/s (", describe(approach), "): braking first"));
    return {Outcome::Braked, {}};
  }
  if (!approach.ok())
    return {approach.status == PlanStatus::NoPath ? Outcome::NoPath : Outcome::ApproachFailed,
            "its approach failed: " + describe(approach)};
  return {};
}

Navigator::Impl::Choice Navigator::Impl::chooseAim(double t, const VehicleState& state, const GlassSurface& surface,
                                                   const GlassCrossing& crossing, const ObstacleSet& blocked,
                                                   const ObstacleSet& approach_set, TouchAction& action,
                                                   ReplanResult& approach, std::optional<Eigen::Vector3d>& used_aim,
                                                   Eigen::Vector3d& used_shift, std::string& why) {
  used_shift.setZero();
  // Aimed at the crossing point, a touch that cannot be flown (its segment meets the frame or what lies
  // behind) may still be flown at the centroid, as the paper does.
  std::vector<std::optional<Eigen::Vector3d>> aims;
  if (config.planning.touch.target == TouchTarget::Crossing) aims.push_back(crossing.point);
  aims.push_back(std::nullopt);
  using Outcome = AimTry::Outcome;
  const std::vector<GlassSurface> others = ruleSurfaces(state.position, surface.id);
  bool fitted = true;  // the last attempt's segment fitted past the plane
  // One try: the touch seen from `from` (which sets the side of its ready pose), flown at `aim`.
  auto attempt = [&](const Eigen::Vector3d& from, const std::optional<Eigen::Vector3d>& aim) {
    action = touch.planner().prepare(surface, from, aim);
    fitted = fitTouchEnd(action, surface, others);
    if (!fitted)
      return AimTry{AimTry::Outcome::SegmentBlocked,
                    "past its plane the body would meet its frame or another surface before the tips decide"};
    return tryAim(t, state, surface, action, blocked, approach_set, approach);
  };
  // Every aim from one side: the crossing point and the centroid, then, when no segment fitted past the
  // plane, aims elsewhere inside the polygon, nearest first (the body may pass the plane clear of what
  // the centroid's segment met; one approach is planned, for the first aim that fits). A choice, or
  // nothing with `problem` and `no_approach` (a ready pose on this side that could be touched from but
  // has no path to it) set.
  auto fromSide = [&](const Eigen::Vector3d& from, std::string& problem,
                      bool& no_approach) -> std::optional<Choice> {
    bool unfit = true;  // every aim failed fitTouchEnd
    const auto decided = [&](const AimTry& found) -> std::optional<Choice> {
      if (found.outcome == Outcome::Braked) {
        why = flight.reason();
        return Choice::Brake;
      }
      if (found.outcome == Outcome::Flyable) return Choice::Touch;
      no_approach = no_approach || found.outcome == Outcome::NoPath;
      return std::nullopt;
    };
    for (const auto& aim : aims) {
      const AimTry found = attempt(from, aim);
      if (const std::optional<Choice> c = decided(found)) {
        if (*c == Choice::Touch) used_aim = aim;
        return c;
      }
      problem = problem.empty() ? found.problem : problem + "; at the centroid: " + found.problem;
      unfit = unfit && found.outcome == Outcome::SegmentBlocked && !fitted;
    }
    if (!unfit || config.touch_aim_shift <= 0) return std::nullopt;
    const TouchAction base = touch.planner().prepare(surface, from, std::nullopt);
    const double res = vmap.config().resolution;
    const Eigen::Vector2d c = surface.frame.to2d(base.target);
    const int n = static_cast<int>(std::floor(config.touch_aim_shift / res));
    std::vector<std::pair<double, Eigen::Vector2d>> candidates;
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) {
        const Eigen::Vector2d q = c + res * Eigen::Vector2d(i, j);
        const double d = (q - c).norm();
        if ((i != 0 || j != 0) && d <= config.touch_aim_shift + 1e-9 && contains(surface.polygon, q))
          candidates.emplace_back(d, q);
      }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [d, q] : candidates) {
      action = touch.planner().aimedAt(base, surface.frame.to3d(q));
      if (!fitTouchEnd(action, surface, others)) continue;
      const AimTry found = tryAim(t, state, surface, action, blocked, approach_set, approach);
      if (const std::optional<Choice> choice = decided(found)) {
        if (*choice == Choice::Touch) used_aim = std::nullopt, used_shift = action.target - base.target;
        return choice;
      }
      problem += detail::concat("; aimed ", d, " m off: ", found.problem);
      break;
    }
    return std::nullopt;
  };
  std::string problem;
  bool no_approach = false;
  try {
    if (const std::optional<Choice> c = fromSide(state.position, problem, no_approach)) return *c;
  } catch (const Error& e) {
    markUnreachable(surface.id);
    why = detail::concat("surface ", surface.id, " cannot be touched (", e.what(), "): an obstacle");
    return Choice::Unreachable;
  }
  // The ready pose lies on the vehicle's side of the surface. A far pane seen through a near one (an
  // enclosure's far side) has that side inside, behind glass, and no path to it; its other side may be
  // reachable round it, with the same aims. (Where this side's ready pose or segment is blocked, or the
  // approach only fails the limits, the surface is left to be flown round as an obstacle: once round
  // it, no touch is needed.)
  if (no_approach) {
    const Plane plane = Plane::fromPointNormal(surface.centroid, surface.normal);
    std::string other;
    bool unused = false;
    const Eigen::Vector3d mirrored =
        state.position - 2.0 * plane.signedDistance(state.position) * plane.normal;
    try {
      if (const std::optional<Choice> c = fromSide(mirrored, other, unused)) return *c;
    } catch (const Error& e) {
      other = e.what();
    }
    problem += "; from its other side: " + other;
  }
  markUnreachable(surface.id);
  why = detail::concat("surface ", surface.id, " unreachable (", problem, "): an obstacle");
  return Choice::Unreachable;
}

Navigator::Impl::Choice Navigator::Impl::considerTouch(double t, const VehicleState& state,
                                                       const GlassSurface& surface,
                                                       const GlassCrossing& crossing, const ObstacleSet& blocked,
                                                       std::string& why) {
  // Approach against every actionable surface (the target included): it must not pass another
  // potential pane on the way, and it ends δ_s in front of the target. A vehicle already within the
  // clearance of a surface (it braked late in front of it) must still be able to leave it.
  const ObstacleSet approach_set = withoutSurfacesAt(withAllActionable(blocked), state.position);
  TouchAction action;
  ReplanResult approach;
  std::optional<Eigen::Vector3d> used_aim;
  Eigen::Vector3d used_shift = Eigen::Vector3d::Zero();
  const Choice aimed =
      chooseAim(t, state, surface, crossing, blocked, approach_set, action, approach, used_aim, used_shift, why);
  if (aimed != Choice::Touch) return aimed;
  // The slower versions of the approach (commit) are checked against the set it was weighed with: for a
  // policy that weighs detours, the detour set of that comparison.
  ObstacleSet checked = approach_set;
  if (policy->weighsDetours()) {
    ObstacleSet detour_set;
    if (auto detour = smartDetour(t, state, surface, action, approach, blocked, detour_set)) {
      detoured.insert(detour_set.begin(), detour_set.end());
      ++stats.detours_instead_of_touch;
      const SmartDecision& d = stats.smart_decisions.back();
      const std::string what = detail::concat("detour around surface ", surface.id, " (", d.detour, " s <= ",
                                              config.detour_advantage, " x touch ", d.expected_touch, " s)");
      std::string unsafe;
      if (!commit(t, state, detour->trajectory, detour_set, NavigatorMode::Following, what, std::nullopt, unsafe)) {
        // As for any plan without a verified backup: look at what it lacks, else stop. Stopping alone
        // decides the same detour again from the same place (held-out enclosure seed 5077, smart).
        const std::string unverified = what + "; no verified backup (" + unsafe + ")";
        if (!lookBack(t, state, unsafe_where, flight.goal(), unverified))
          brake(t, state, detour_set, unverified + ": stopping");
        why = flight.reason();
        return Choice::Brake;
      }
      flight.setLeg(FlightState::Leg::Detour);
      why = flight.reason();
      return Choice::Detour;
    }
    checked = detour_set;
  }
  const Choice c = commitApproach(t, state, surface, action, used_aim, used_shift, approach, approach_set, checked);
  why = flight.reason();
  return c;
}

Navigator::Impl::Choice Navigator::Impl::commitApproach(double t, const VehicleState& state,
                                                        const GlassSurface& surface, const TouchAction& action,
                                                        const std::optional<Eigen::Vector3d>& aim,
                                                        const Eigen::Vector3d& shift, const ReplanResult& approach,
                                                        const ObstacleSet& approach_set,
                                                        const ObstacleSet& checked) {
  touch.approach(action, aim, shift);
  std::string unsafe;
  const std::string what =
      shift.isZero() ? detail::concat("approach surface ", surface.id, " to touch it")
                     : detail::concat("approach surface ", surface.id, " to touch it, aimed ", shift.norm(),
                                      " m off its centroid so that the body passes its plane clear of its frame");
  if (commit(t, state, approach.trajectory, checked, NavigatorMode::Approaching, what, action.yaw, unsafe))
    return Choice::Touch;
  touch.reset();
  const std::string unverified =
      detail::concat("the approach to surface ", surface.id, " has no verified backup (", unsafe, ")");
  if (!lookBack(t, state, unsafe_where, action.ready_position, unverified))
    brake(t, state, approach_set, unverified + ": stopping");
  return Choice::Brake;
}

std::optional<ReplanResult> Navigator::Impl::planDetour(const VehicleState& state, ObstacleSet& detour_set) {
  for (int k = 0; k < config.max_decision_iterations; ++k) {
    ReplanResult r = planTo(detour_set, state, *flight.goal());
    if (!r.ok()) return std::nullopt;
    const auto c = findFirstGlassCrossing(r.trajectory, safetyList(detour_set), config.planning);
    const auto g = c ? std::nullopt : firstGraze(r.trajectory, detour_set, 0.0);
    if (!c && !g) return r;
    detour_set.insert(c ? c->surface_id : g->surface_id);
  }
  return std::nullopt;
}

std::optional<ReplanResult> Navigator::Impl::smartDetour(double t, const VehicleState& state,
                                                         const GlassSurface& surface, const TouchAction& action,
                                                         const ReplanResult& approach, const ObstacleSet& blocked,
                                                         ObstacleSet& detour_set) {
  const TouchActionConfig& tc = config.planning.touch;
  SmartDecision d;
  d.surface_id = surface.id;
  d.time = t;
  const double t_approach = approach.trajectory.duration();
  const double t_touch = touch.planner().planTouch(action).duration();

  // Touching and flying on even if the surface turns out to be open: from the end position on.
  VehicleState end;
  end.position = action.end_position;
  end.velocity = tc.arrive_at_rest ? Eigen::Vector3d::Zero() : action.touch_velocity;
  end.yaw = action.yaw;
  d.touch_if_open = t_approach + t_touch + durationOf(planTo(blocked, end, *flight.goal()));

  // The detour: this surface and every blocking one the detour would cross are obstacles.
  detour_set = blocked;
  detour_set.insert(surface.id);
  std::optional<ReplanResult> detour = planDetour(state, detour_set);
  d.detour = detour ? detour->trajectory.duration() : kInf;

  // If it is glass: touch to contact, back to the ready pose, then the detour from there.
  const double to_contact = std::max(0.0, tc.start_distance - contact.reach()) / tc.touch_velocity;
  VehicleState stopped;
  stopped.position = action.target + std::min(contact.reach(), tc.start_distance) * action.normal;
  stopped.yaw = action.yaw;
  const TrajectoryResult back = touch.planner().planReturn(action, stopped);
  VehicleState ready;
  ready.position = action.ready_position;
  ready.yaw = action.yaw;
  const double from_ready = durationOf(planTo(detour_set, ready, *flight.goal()));
  d.touch_if_glass = t_approach + to_contact + (back.ok() ? back.trajectory.duration() : 0.0) + from_ready;

  policy->choose(d, surface.confidence);
  stats.smart_decisions.push_back(d);
  if (!d.chose_detour) return std::nullopt;
  return detour;
}

}  // namespace glassnav
