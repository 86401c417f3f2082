// The navigator's mode and goal bookkeeping alone.
#include "glassnav/navigation/flight_state.hpp"
#include "glassnav/navigation/stop.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;

TEST_CASE("goal events: a new goal and a cleared one are pending until handled") {
  FlightState f;
  CHECK(f.goalEvent() == FlightState::GoalEvent::None);
  f.setGoal({1, 2, 3});
  CHECK(f.goalChanged());
  CHECK(f.goal()->isApprox(Eigen::Vector3d(1, 2, 3)));
  f.goalHandled();
  CHECK(f.goalEvent() == FlightState::GoalEvent::None);
  f.setGoal({4, 5, 6});
  f.clearGoal();  // the later event wins
  CHECK(f.goalEvent() == FlightState::GoalEvent::Cleared);
  CHECK_FALSE(f.goal());
  f.setGoal({0, 0, 1});
  CHECK(f.goalEvent() == FlightState::GoalEvent::Changed);
}

TEST_CASE("trajectories: versions, legs, ends") {
  FlightState f;
  CHECK(f.ended(0.0));  // nothing to fly
  f.set(holdTrajectory({0, 0, 1}, 0.0, 2.0), 10.0, NavigatorMode::Following, "plan");
  CHECK(f.version() == 1);
  CHECK(f.mode() == NavigatorMode::Following);
  CHECK(f.leg() == FlightState::Leg::Plan);
  CHECK(f.reason() == "plan");
  CHECK_FALSE(f.ended(11.9));
  CHECK(f.ended(12.0));
  f.setLeg(FlightState::Leg::Detour);
  f.setMode(NavigatorMode::Reached);
  CHECK(f.version() == 1);  // a mode change keeps the trajectory
  f.set(holdTrajectory({0, 0, 1}, 0.0, 1.0), 12.0, NavigatorMode::Hovering, "hold");
  CHECK(f.version() == 2);
  CHECK(f.leg() == FlightState::Leg::Plan);  // a new trajectory is a plain plan again
  CHECK(f.startTime() == 12.0);
}

TEST_CASE("a replan request is taken once, the last reason winning") {
  FlightState f;
  CHECK_FALSE(f.takeRequest());
  f.requestReplan("fault");
  f.requestReplan("recovered");
  const auto r = f.takeRequest();
  REQUIRE(r);
  CHECK(*r == "recovered");
  CHECK_FALSE(f.takeRequest());
}
