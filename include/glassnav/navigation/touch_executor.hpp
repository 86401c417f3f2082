#pragma once
/// @file
/// The touch action's life cycle (subsec:touch_action) as one part: approach → touch → confirm /
/// invalidate / abort → return to the ready pose. It holds the action and where it stands, and plans the
/// touch segment and the return; the navigator decides when each begins and applies the outcome to its
/// maps. Tested alone in tests/navigation/test_touch_executor.cpp.

#include "glassnav/planning/touch_action.hpp"

#include <optional>
#include <string>

namespace glassnav {

class TouchExecutor {
 public:
  /// Where the touch action stands.
  enum class Stage {
    None,         ///< no touch action
    Approaching,  ///< flying to the ready pose
    Touching,     ///< the touch segment at v_touch, until the first contact or its end
    Stopping,     ///< braking to rest before the return (a return from a moving start would drift on)
    Returning     ///< back to the ready pose
  };

  /// `planning` (touch action, limits) and `rest_speed` [m/s] (below it a state is at rest).
  TouchExecutor(const PlanningConfig& planning, double rest_speed);

  /// Begins the approach of `action`, prepared with `aim` (the crossing point; nothing: the centroid)
  /// and moved by `shift` [m] in its plane from there (a touch re-aimed clear of the frame).
  void approach(TouchAction action, std::optional<Eigen::Vector3d> aim,
                const Eigen::Vector3d& shift = Eigen::Vector3d::Zero());
  /// Drops the action (a new decision, a new goal).
  void reset();
  /// The touch segment from the end of the approach (Touching). Throws glassnav::Error without an action.
  MinSnapTrajectory touch();
  /// The first contact of the touch confirmed its target: the return that follows is after contact.
  void contact();

  /// The return leg planned by startReturn(), with what it is for the log.
  struct Leg {
    MinSnapTrajectory trajectory;
    std::string note;  ///< for the log, appended to the reason: ": stopping before the return", ...
  };
  /// The return from `state` (within the planner's limits). After contact() the executor has stopped
  /// the vehicle at the contact pose (NavigatorCommand::contact_stop_distance): the return starts there
  /// at rest, straight back along n, never toward the pane, whatever speed `state` reports. Otherwise,
  /// moving: a stop first (Stopping; call again at its end); at rest: straight back (Returning), or a
  /// hold where no return can be planned. Throws glassnav::Error without an action.
  Leg startReturn(const VehicleState& state);

  Stage stage() const { return stage_; }
  /// The action being approached, executed or returned from.
  const std::optional<TouchAction>& action() const { return action_; }
  /// The aim it was prepared with (nothing: the centroid).
  const std::optional<Eigen::Vector3d>& aim() const { return aim_; }
  /// How far the target was moved from that aim's [m].
  const Eigen::Vector3d& aimShift() const { return shift_; }
  /// GlassSurface::id of the target; -1 without an action.
  int targetId() const { return action_ ? action_->surface_id : -1; }
  /// True after contact() until reset(): a Contact event now is the other module on the same pane.
  bool confirmed() const { return confirmed_; }
  const TouchActionPlanner& planner() const { return planner_; }

 private:
  const TouchAction& require(const char* who) const;

  TouchActionPlanner planner_;
  double rest_speed_;
  std::optional<TouchAction> action_;
  std::optional<Eigen::Vector3d> aim_;
  Eigen::Vector3d shift_ = Eigen::Vector3d::Zero();
  Stage stage_ = Stage::None;
  bool confirmed_ = false;
};

/// "none", "approaching", "touching", "stopping", "returning".
const char* toString(TouchExecutor::Stage stage);

}  // namespace glassnav
