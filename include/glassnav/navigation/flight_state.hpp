#pragma once
/// @file
/// The navigator's mode and goal bookkeeping as one part: the goal with its pending change, the mode, the
/// trajectory being flown (with its start time, version and kind of leg), why it was set, and a replan
/// requested by an event. Header-only; tested alone in tests/navigation/test_flight_state.cpp.

#include "glassnav/planning/min_snap.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace glassnav {

/// What the navigator is doing.
enum class NavigatorMode {
  Idle,         ///< no goal
  Following,    ///< flying a standard trajectory that passed the safety check
  Approaching,  ///< flying to the ready pose of a touch action
  Touching,     ///< touch segment at v_touch toward the surface, until contact or its end
  Returning,    ///< back to the ready pose after a contact or an aborted touch
  Hovering,     ///< no feasible path: holding a safe position (subsec:exp_two_glass)
  Reached       ///< at the goal
};
const char* toString(NavigatorMode mode);

class FlightState {
 public:
  /// A goal change not yet acted on by the state machine.
  enum class GoalEvent {
    None,     ///< nothing pending
    Changed,  ///< setGoal(): plan toward the new goal
    Cleared   ///< clearGoal(): stop and hold
  };
  /// What the trajectory being flown is, where that changes how it is monitored.
  enum class Leg {
    Plan,     ///< any plan (standard, approach, touch, return, stop, look-back)
    StepOut,  ///< the short step out of the map's clearance: starts inside it by definition
    Detour    ///< a Smart detour chosen instead of a touch: a block lifts the detour choices
  };

  void setGoal(const Eigen::Vector3d& goal) {
    goal_ = goal;
    event_ = GoalEvent::Changed;
  }
  void clearGoal() {
    goal_.reset();
    event_ = GoalEvent::Cleared;
  }
  const std::optional<Eigen::Vector3d>& goal() const { return goal_; }
  GoalEvent goalEvent() const { return event_; }
  bool goalChanged() const { return event_ == GoalEvent::Changed; }
  /// The pending goal event has been acted on.
  void goalHandled() { event_ = GoalEvent::None; }

  /// Flies `trajectory` from `t0` [s] in `mode` (a Plan leg; setLeg() after it for another kind).
  void set(MinSnapTrajectory trajectory, double t0, NavigatorMode mode, std::string why) {
    trajectory_ = std::make_shared<const MinSnapTrajectory>(std::move(trajectory));
    start_time_ = t0;
    ++version_;
    mode_ = mode;
    leg_ = Leg::Plan;
    reason_ = std::move(why);
  }
  void setLeg(Leg leg) { leg_ = leg; }
  /// A mode change that keeps the trajectory (goal reached at the end of a plan, idle after a stop).
  void setMode(NavigatorMode mode) { mode_ = mode; }
  void setReason(std::string why) { reason_ = std::move(why); }
  /// True without a trajectory or once time `t` [s] reached its end.
  bool ended(double t) const { return !trajectory_ || t >= start_time_ + trajectory_->duration() - 1e-9; }

  NavigatorMode mode() const { return mode_; }
  const std::shared_ptr<const MinSnapTrajectory>& trajectory() const { return trajectory_; }
  double startTime() const { return start_time_; }
  /// Grows by one with every set() [-].
  long version() const { return version_; }
  Leg leg() const { return leg_; }
  const std::string& reason() const { return reason_; }

  /// An event asks the next step to decide again (a sensor fault during an approach, a recovery).
  void requestReplan(std::string why) { request_ = std::move(why); }
  /// The pending request, cleared.
  std::optional<std::string> takeRequest() { return std::exchange(request_, std::nullopt); }

 private:
  std::optional<Eigen::Vector3d> goal_;
  GoalEvent event_ = GoalEvent::None;
  NavigatorMode mode_ = NavigatorMode::Idle;
  std::shared_ptr<const MinSnapTrajectory> trajectory_;
  double start_time_ = 0.0;
  long version_ = 0;
  Leg leg_ = Leg::Plan;
  std::string reason_;
  std::optional<std::string> request_;
};

}  // namespace glassnav
