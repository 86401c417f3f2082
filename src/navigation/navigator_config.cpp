#include "glassnav/error.hpp"
#include "glassnav/navigation/navigator.hpp"

#include <cmath>

namespace glassnav {

const char* toString(NavigatorMode mode) {
  switch (mode) {
    case NavigatorMode::Idle:
      return "idle";
    case NavigatorMode::Following:
      return "following";
    case NavigatorMode::Approaching:
      return "approaching";
    case NavigatorMode::Touching:
      return "touching";
    case NavigatorMode::Returning:
      return "returning";
    case NavigatorMode::Hovering:
      return "hovering";
    case NavigatorMode::Reached:
      return "reached";
  }
  return "?";
}

const char* toString(TouchOutcome outcome) {
  switch (outcome) {
    case TouchOutcome::Confirmed:
      return "confirmed";
    case TouchOutcome::Invalidated:
      return "invalidated";
    case TouchOutcome::Aborted:
      return "aborted";
  }
  return "?";
}

PlanningConfig navigatorPlanningDefaults() {
  return motionPlanningDefaults();
}

void FlightConfig::setGeometry(const VehicleGeometry& geometry) {
  geometry.validate();
  planning.vehicle_radius = geometry.body_radius;
  planning.search.resolution = geometry.resolution;
  volumetric.collision_radius = geometry.collisionRadius();
  volumetric.resolution = geometry.resolution;
}

MotionPlannerConfig FlightConfig::motionPlanner() const {
  return motionPlannerConfig(planning, bounds_margin, rest_speed, motion_tuning);
}

void FlightConfig::validate(const std::string& owner) const {
  const auto name = [&owner](const char* field) { return owner + "." + field; };
  require(std::isfinite(goal_tolerance) && goal_tolerance > 0, name("goal_tolerance").c_str(), goal_tolerance,
          "must be finite and > 0 m");
  require(std::isfinite(rest_speed) && rest_speed > 0, name("rest_speed").c_str(), rest_speed,
          "must be finite and > 0 m/s");
  require(std::isfinite(bounds_margin) && bounds_margin >= 0, name("bounds_margin").c_str(), bounds_margin,
          "must be finite and >= 0 m");
  require(std::isfinite(collision_check_interval) && collision_check_interval >= 0,
          name("collision_check_interval").c_str(), collision_check_interval, "must be finite and >= 0 s");
  require(std::isfinite(collision_horizon) && collision_horizon > 0, name("collision_horizon").c_str(),
          collision_horizon, "must be finite and > 0 s");
  planning.validate();
  motion_tuning.validate();
  volumetric.validate();
  step_out.validate();
  // Stepping out of the map's clearance (stepOutTarget), the committed-safe rule's observed sphere and the
  // tracking margin all take the map's sphere to be at least the body's.
  requireRelation(volumetric.collision_radius >= planning.vehicle_radius, name("volumetric.collision_radius"),
                  volumetric.collision_radius, ">=", name("planning.vehicle_radius"), planning.vehicle_radius,
                  "a smaller map sphere lets the body touch what the map holds");
}

NavigatorConfig NavigatorConfig::withGeometry(const VehicleGeometry& geometry) const {
  NavigatorConfig n = *this;
  n.setGeometry(geometry);
  n.surfaces.resolution = geometry.resolution;
  n.detector.cloud_resolution = geometry.resolution;
  return n;
}

void NavigatorConfig::validate() const {
  require(policy == TouchPolicy::Paper || policy == TouchPolicy::Smart || policy == TouchPolicy::NoContact,
          "NavigatorConfig.policy", static_cast<int>(policy), "must be Paper, Smart or NoContact");
  require(std::isfinite(detour_advantage) && detour_advantage > 0 && detour_advantage <= 1,
          "NavigatorConfig.detour_advantage", detour_advantage, "must be in (0, 1]");
  require(min_observations >= 1, "NavigatorConfig.min_observations", min_observations, "must be >= 1");
  require(std::isfinite(hover_retry_interval) && hover_retry_interval > 0,
          "NavigatorConfig.hover_retry_interval", hover_retry_interval, "must be finite and > 0 s");
  require(std::isfinite(surface_clearance_margin) && surface_clearance_margin >= 0,
          "NavigatorConfig.surface_clearance_margin", surface_clearance_margin, "must be finite and >= 0 m");
  require(max_decision_iterations >= 1 && max_decision_iterations <= 100,
          "NavigatorConfig.max_decision_iterations", max_decision_iterations, "must be in [1, 100]");
  require(std::isfinite(confirmed_glass_extension) && confirmed_glass_extension >= 0,
          "NavigatorConfig.confirmed_glass_extension", confirmed_glass_extension,
          "must be finite and >= 0 m");
  require(std::isfinite(re_approach_distance) && re_approach_distance > 0 && re_approach_distance <= 2.0,
          "NavigatorConfig.re_approach_distance", re_approach_distance, "must be in (0, 2] m");
  require(std::isfinite(re_approach_within_cells) && re_approach_within_cells > 0,
          "NavigatorConfig.re_approach_within_cells", re_approach_within_cells,
          "must be finite and > 0 cells");
  require(std::isfinite(unexpected_contact_radius) && unexpected_contact_radius >= 0 &&
              unexpected_contact_radius <= 5.0,
          "NavigatorConfig.unexpected_contact_radius", unexpected_contact_radius, "must be in [0, 5] m");
  require(std::isfinite(touch_aim_shift) && touch_aim_shift >= 0 && touch_aim_shift <= 5.0,
          "NavigatorConfig.touch_aim_shift", touch_aim_shift, "must be in [0, 5] m");
  require(std::isfinite(ready_tolerance) && ready_tolerance > 0, "NavigatorConfig.ready_tolerance",
          ready_tolerance, "must be finite and > 0 m");
  FlightConfig::validate("NavigatorConfig");
  require(std::isfinite(contact_stop_distance) && contact_stop_distance > 0 &&
              contact_stop_distance < planning.touch.start_distance,
          "NavigatorConfig.contact_stop_distance", contact_stop_distance,
          "must be finite, > 0 m and below planning.touch.start_distance");
  safety.validate();
  surfaces.validate();
  detector.validate();
  contact.validate();
  // A touch stops at the first contact of a module: the modules must meet the pane before the body sphere
  // does, and by more than the executor may travel after the contact.
  const double beyond_body = ContactGeometry(contact).reach() - planning.vehicle_radius;
  requireRelation(contact_stop_distance < beyond_body, "NavigatorConfig.contact_stop_distance",
                  contact_stop_distance, "<", "the contact modules' reach beyond planning.vehicle_radius",
                  beyond_body, "stopping after a contact would carry the body onto the pane");
}

}  // namespace glassnav
