// The touch action's outcomes (subsec:touch_action): contact events confirm the target (it joins the
// glass layer), the end of the touch segment without contact invalidates it, a sensor fault aborts it
// (unresolved); the TouchExecutor plans the touch segment and the return to the ready pose.
#include "glassnav/error.hpp"
#include "navigator_impl.hpp"

#include <cmath>

namespace glassnav {

void Navigator::Impl::record(TouchOutcome outcome, const Eigen::Vector3d& point, double t) {
  TouchRecord r;
  r.surface_id = touch.targetId();
  r.outcome = outcome;
  r.point = point;
  r.time = t;
  stats.touches.push_back(r);
}

namespace {

// Points `spacing` apart on the disc of `radius` about `point` across `axis` (the point alone for 0).
std::vector<Eigen::Vector3d> contactDisc(const Eigen::Vector3d& point, const Eigen::Vector3d& axis,
                                         double radius, double spacing) {
  std::vector<Eigen::Vector3d> disc{point};
  if (radius <= 0 || axis.norm() < 1e-9) return disc;
  const Eigen::Vector3d n = axis.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  const int k = static_cast<int>(std::ceil(radius / spacing));
  for (int i = -k; i <= k; ++i)
    for (int j = -k; j <= k; ++j)
      if ((i != 0 || j != 0) && std::hypot(i, j) * spacing <= radius)
        disc.push_back(point + spacing * (i * u + j * v));
  return disc;
}

// The disc's inscribed octagon (edges along the plane's horizontal and vertical axes) as a surface
// across `axis` through `point`, for the march to the pane's frame.
GlassSurface contactPatch(const Eigen::Vector3d& point, const Eigen::Vector3d& axis, double radius) {
  GlassSurface s;
  s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(point, axis.normalized()), point);
  s.normal = s.frame.normal;
  s.centroid = point;
  for (int k = 0; k < 8; ++k) {
    const double a = M_PI / 8 + k * M_PI / 4;
    s.polygon.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return s;
}

}  // namespace

void Navigator::Impl::processEvents(double t, const VehicleState& state) {
  std::vector<PendingEvent> events;
  events.swap(pending);
  for (const PendingEvent& e : events) {
    const bool touching = mode() == NavigatorMode::Touching && touch.action();
    switch (e.type) {
      case ContactEventType::Contact:
        if (touching) {
          // The first contact of the touch decides it (subsec:touch_action): the surface moves so that
          // the contact point lies on it and joins the glass layer.
          const int id = touch.targetId();
          smap.confirm(id, e.point);
          insertConfirmed(smap.surface(id));
          confirmed_observations.resize(smap.size(), 0);
          confirmed_observations[static_cast<size_t>(id)] = smap.surface(id).observations;
          refreshConfirmedGlass();  // duplicates of the pane confirmed with it (GlassSurfaceMap)
          ++surface_version;
          record(TouchOutcome::Confirmed, e.point, t);
          touch.contact();
          startReturn(t, state, detail::concat("surface ", id, " confirmed by contact"));
        } else if (mode() == NavigatorMode::Returning && touch.confirmed()) {
          ++stats.ignored_events;  // the other module on the same pane
        } else {
          // Something solid where nothing was expected: it is an obstacle from now on, and the
          // trajectory that met it is judged again at once.
          ++stats.unexpected_contacts;
          vmap.insertGlassPoints(contactDisc(e.point, e.forward, config.unexpected_contact_radius,
                                             vmap.config().resolution));
          // The pane goes on past the disc, up to its frame (a vertical pane's top rail and the floor
          // whatever the yaw it was met at): glass fills it as it fills a confirmed surface's.
          if (config.unexpected_contact_radius > 0 && e.forward.norm() > 1e-9)
            vmap.extendGlassToFrame(contactPatch(e.point, e.forward, config.unexpected_contact_radius),
                                    config.confirmed_glass_extension);
          flight.requestReplan("unexpected contact");
        }
        break;
      case ContactEventType::Release:
        ++stats.ignored_events;
        break;
      case ContactEventType::Fault:
        ++stats.faults;
        faulted_modules.insert(e.module);
        if (touching) {
          const int id = touch.targetId();
          smap.markUnresolved(id);
          ++surface_version;
          record(TouchOutcome::Aborted, touch.action()->target, t);
          startReturn(t, state,
                      detail::concat("contact sensor fault during the touch of surface ", id, ": aborted, unresolved"));
        } else if (mode() == NavigatorMode::Approaching) {
          flight.requestReplan("contact sensor fault during the approach");
        }
        break;
      case ContactEventType::Recovered:
        faulted_modules.erase(e.module);
        if (!faulted() && mode() == NavigatorMode::Hovering) flight.requestReplan("contact sensor recovered");
        break;
    }
  }
}

void Navigator::Impl::startTouch(double t, const VehicleState& state) {
  if (!touch.action()) {
    decide(t, state, "approach ended without a touch action");
    return;
  }
  if (faulted()) {
    decide(t, state, "contact sensor faulted: no touch");
    return;
  }
  const double miss = (state.position - touch.action()->ready_position).norm();
  if (miss > config.ready_tolerance) {
    decide(t, state, detail::concat("missed the ready pose by ", miss, " m"));
    return;
  }
  // Trajectory time 0 is the end of the approach, where the touch segment begins (same state).
  const double t0 = std::min(t, flight.startTime() + flight.trajectory()->duration());
  const int id = touch.targetId();
  setTrajectory(touch.touch(), t0, NavigatorMode::Touching, detail::concat("touch surface ", id, " at v_touch"));
  ++stats.touches_started;
}

void Navigator::Impl::finishTouchWithoutContact(double t, const VehicleState& state, const std::string& because) {
  const int id = touch.targetId();
  smap.invalidate(id);
  ++surface_version;
  // What depth showed through it is now known open (CommittedSafetyConfig::seen_through_depth).
  if (const auto seen = seen_through.find(id); seen != seen_through.end()) {
    safety.markObserved(seen->second);
    seen_through.erase(seen);
  }
  record(TouchOutcome::Invalidated, touch.action()->target, t);
  const std::string why =
      because.empty() ? detail::concat("surface ", id, " invalidated: no contact up to the end position") : because;
  if (!vmap.isFree(plannable(state).position)) {
    // Depth seen through the opening during the touch put something within the safety radius of the
    // end position: no plan can start here, but the touch segment just flown leads back.
    startReturn(t, state, why + "; the end position is not free");
    return;
  }
  decide(t, state, why);
}

void Navigator::Impl::stopTouch(double t, const VehicleState& state, const TouchStop& stop) {
  const TouchAction& a = *touch.action();
  const int id = touch.targetId();
  const std::string& why = stop.why;
  // The modules reach past the body, so a body centre beyond the plane has passed the aim point
  // without contact: nothing is there. So has a touch stopped by what lies past the plane once every
  // module's tip is past it too (the failure may lie farther ahead than the tips at a fast v_touch).
  // A stop for what the body may not follow the tips into (monitorTouch) comes with the tips past the
  // plane by the surface margin: open there too.
  const Plane plane = Plane::fromPointNormal(a.target, a.normal);
  if (stop.open || plane.signedDistance(state.position) < 0 ||
      (plane.signedDistance(stop.where) < 0 && tipsPast(a, state.position, 0.0))) {
    finishTouchWithoutContact(t, state,
                              detail::concat("touch of surface ", id, " stopped: ", why,
                                             "; past its plane without contact: invalidated"));
    return;
  }
  smap.markUnresolved(id);
  ++surface_version;
  record(TouchOutcome::Aborted, a.target, t);
  startReturn(t, state, detail::concat("touch of surface ", id, " stopped before its plane: ", why,
                                       "; aborted, unresolved"));
}

bool Navigator::Impl::tipsPast(const TouchAction& action, const Eigen::Vector3d& position,
                               double margin) const {
  const Plane plane = Plane::fromPointNormal(action.target, action.normal);
  const Eigen::Isometry3d T_world_body = TouchActionPlanner::bodyPose(position, action.yaw);
  for (int m = 0; m < contact.modules(); ++m)  // at least one (ContactGeometryConfig::validate)
    if (plane.signedDistance(contact.contactPoint(T_world_body, m)) >= -margin) return false;
  return true;
}

void Navigator::Impl::startReturn(double t, const VehicleState& state, const std::string& why) {
  TouchExecutor::Leg leg = touch.startReturn(plannable(state));
  setTrajectory(std::move(leg.trajectory), t, NavigatorMode::Returning, why + leg.note);
}

void Navigator::Impl::finishReturn(double t, const VehicleState& state) {
  const int id = touch.targetId();
  if (touch.stage() == TouchExecutor::Stage::Stopping) {
    startReturn(t, state, detail::concat("stopped after the touch of surface ", id));
    return;
  }
  decide(t, state, detail::concat("back at the ready pose of surface ", id));
}

}  // namespace glassnav
