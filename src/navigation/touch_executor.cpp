#include "glassnav/navigation/touch_executor.hpp"

#include "glassnav/error.hpp"
#include "glassnav/navigation/stop.hpp"

namespace glassnav {

TouchExecutor::TouchExecutor(const PlanningConfig& planning, double rest_speed)
    : planner_(planning), rest_speed_(rest_speed) {
  glassnav::require(std::isfinite(rest_speed) && rest_speed > 0, "TouchExecutor rest_speed", rest_speed,
                    "must be finite and > 0 m/s");
}

void TouchExecutor::approach(TouchAction action, std::optional<Eigen::Vector3d> aim, const Eigen::Vector3d& shift) {
  action_ = std::move(action);
  aim_ = std::move(aim);
  shift_ = shift;
  stage_ = Stage::Approaching;
  confirmed_ = false;
}

void TouchExecutor::reset() {
  action_.reset();
  aim_.reset();
  shift_.setZero();
  stage_ = Stage::None;
  confirmed_ = false;
}

const TouchAction& TouchExecutor::require(const char* who) const {
  if (!action_) fail("TouchExecutor::", who, ": no touch action");
  return *action_;
}

MinSnapTrajectory TouchExecutor::touch() {
  const TouchAction& a = require("touch");
  stage_ = Stage::Touching;
  return planner_.planTouch(a);
}

void TouchExecutor::contact() {
  require("contact");
  confirmed_ = true;
}

TouchExecutor::Leg TouchExecutor::startReturn(const VehicleState& state) {
  const TouchAction& a = require("startReturn");
  VehicleState s = state;
  if (confirmed_) {
    // Braking from the reported speed would carry on into the pane the executor has stopped at.
    s.velocity.setZero();
    s.acceleration.setZero();
    s.yaw_rate = 0.0;
  }
  if (s.velocity.norm() > rest_speed_) {
    // From a moving start the time allocation stretches the return and lets it drift on along the
    // touch direction (possibly through the pane); from rest it is a straight line back.
    stage_ = Stage::Stopping;
    return {planStop(s, planner_.config(), nullptr, rest_speed_).trajectory, ": stopping before the return"};
  }
  stage_ = Stage::Returning;
  TrajectoryResult back = planner_.planReturn(a, s);
  if (back.ok()) return {std::move(back.trajectory), ": return to the ready pose"};
  return {holdTrajectory(s.position, s.yaw), "; no return trajectory (" + back.message + "): holding"};
}

const char* toString(TouchExecutor::Stage stage) {
  switch (stage) {
    case TouchExecutor::Stage::None:
      return "none";
    case TouchExecutor::Stage::Approaching:
      return "approaching";
    case TouchExecutor::Stage::Touching:
      return "touching";
    case TouchExecutor::Stage::Stopping:
      return "stopping";
    case TouchExecutor::Stage::Returning:
      return "returning";
  }
  return "?";
}

}  // namespace glassnav
