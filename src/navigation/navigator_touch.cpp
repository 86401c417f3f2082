// The touch action's life cycle (subsec:touch_action): contact events, the touch segment, confirm /
// invalidate / abort, and the return to the ready pose.
#include "glassnav/error.hpp"
#include "navigator_impl.hpp"

namespace glassnav {

void Navigator::Impl::record(TouchOutcome outcome, const Eigen::Vector3d& point, double t) {
  TouchRecord r;
  r.surface_id = touch ? touch->surface_id : -1;
  r.outcome = outcome;
  r.point = point;
  r.time = t;
  stats.touches.push_back(r);
}

void Navigator::Impl::processEvents(double t, const VehicleState& state) {
  std::vector<PendingEvent> events;
  events.swap(pending);
  for (const PendingEvent& e : events) {
    switch (e.type) {
      case ContactEventType::Contact:
        if (mode == NavigatorMode::Touching && touch) {
          // The first contact of the touch decides it (subsec:touch_action): the surface moves so that
          // the contact point lies on it and joins the glass layer.
          const int id = touch->surface_id;
          smap.confirm(id, e.point);
          if (insertConfirmed(smap.surface(id)) > 0) ++map_version;
          confirmed_observations.resize(smap.size(), 0);
          confirmed_observations[static_cast<size_t>(id)] = smap.surface(id).observations;
          refreshConfirmedGlass();  // duplicates of the pane confirmed with it (GlassSurfaceMap)
          ++surface_version;
          record(TouchOutcome::Confirmed, e.point, t);
          touch_confirmed = true;
          startReturn(t, state, detail::concat("surface ", id, " confirmed by contact"), true);
        } else if (mode == NavigatorMode::Returning && touch_confirmed) {
          ++stats.ignored_events;  // the other module on the same pane
        } else {
          // Something solid where nothing was expected: it is an obstacle from now on.
          ++stats.unexpected_contacts;
          if (vmap.insertGlassPoints({e.point}) > 0) ++map_version;
        }
        break;
      case ContactEventType::Release:
        ++stats.ignored_events;
        break;
      case ContactEventType::Fault:
        ++stats.faults;
        faulted_modules.insert(e.module);
        if (mode == NavigatorMode::Touching && touch) {
          const int id = touch->surface_id;
          smap.markUnresolved(id);
          ++surface_version;
          record(TouchOutcome::Aborted, touch->target, t);
          startReturn(t, state,
                      detail::concat("contact sensor fault during the touch of surface ", id,
                                     ": aborted, unresolved"));
        } else if (mode == NavigatorMode::Approaching) {
          request_replan = true;
          request_reason = "contact sensor fault during the approach";
        }
        break;
      case ContactEventType::Recovered:
        faulted_modules.erase(e.module);
        if (!faulted() && mode == NavigatorMode::Hovering) {
          request_replan = true;
          request_reason = "contact sensor recovered";
        }
        break;
    }
  }
}

void Navigator::Impl::startTouch(double t, const VehicleState& state) {
  if (!touch) {
    decide(t, state, "approach ended without a touch action");
    return;
  }
  if (faulted()) {
    decide(t, state, "contact sensor faulted: no touch");
    return;
  }
  const double miss = (state.position - touch->ready_position).norm();
  if (miss > config.ready_tolerance) {
    decide(t, state, detail::concat("missed the ready pose by ", miss, " m"));
    return;
  }
  // Trajectory time 0 is the end of the approach, where the touch segment begins (same state).
  const double t0 = std::min(t, start_time + trajectory->duration());
  const TouchAction action = *touch;
  setTrajectory(touch_planner.planTouch(action), t0, NavigatorMode::Touching,
                detail::concat("touch surface ", action.surface_id, " at v_touch"));
  ++stats.touches_started;
}

void Navigator::Impl::finishTouchWithoutContact(double t, const VehicleState& state) {
  const int id = touch->surface_id;
  smap.invalidate(id);
  ++surface_version;
  record(TouchOutcome::Invalidated, touch->target, t);
  const std::string why = detail::concat("surface ", id, " invalidated: no contact up to the end position");
  if (!vmap.isFree(plannable(state).position)) {
    // Depth seen through the opening during the touch put something within the safety radius of the
    // end position: no plan can start here, but the touch segment just flown leads back.
    startReturn(t, state, why + "; the end position is not free");
    return;
  }
  decide(t, state, why);
}

void Navigator::Impl::startReturn(double t, const VehicleState& state, const std::string& why,
                                   bool after_contact) {
  VehicleState s = plannable(state);
  if (after_contact) {
    // Braking from the reported speed would carry on into the pane the executor has stopped at.
    s.velocity.setZero();
    s.acceleration.setZero();
    s.yaw_rate = 0.0;
  }
  if (s.velocity.norm() > config.rest_speed) {
    // From a moving start the time allocation stretches the return and lets it drift on along the
    // touch direction (possibly through the pane); from rest it is a straight line back.
    const StopPlan stop = planStop(s, config.planning, nullptr, config.rest_speed);
    return_pending = true;
    setTrajectory(stop.trajectory, t, NavigatorMode::Returning, why + ": stopping before the return");
    return;
  }
  return_pending = false;
  const TrajectoryResult back = touch_planner.planReturn(*touch, s);
  if (back.ok()) {
    setTrajectory(back.trajectory, t, NavigatorMode::Returning, why + ": return to the ready pose");
  } else {
    setTrajectory(holdTrajectory(s.position, s.yaw), t, NavigatorMode::Returning,
                  why + "; no return trajectory (" + back.message + "): holding");
  }
}

void Navigator::Impl::finishReturn(double t, const VehicleState& state) {
  const int id = touch ? touch->surface_id : -1;
  if (return_pending && touch) {
    startReturn(t, state, detail::concat("stopped after the touch of surface ", id));
    return;
  }
  decide(t, state, detail::concat("back at the ready pose of surface ", id));
}

}  // namespace glassnav
