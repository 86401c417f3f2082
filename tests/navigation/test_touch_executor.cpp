// The touch executor alone: the touch segment, and the return after a contact, a fault or an opening.
#include "glassnav/error.hpp"
#include "glassnav/navigation/touch_executor.hpp"
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using glassnav::test::paneAtX;

namespace {

struct Setup {
  PlanningConfig planning = motionPlanningDefaults();
  TouchExecutor executor{planning, 0.05};
  TouchAction action;
  Setup() {
    GlassSurface pane = paneAtX(3.0, -1.0, 1.0, 0.5, 2.0);
    pane.id = 4;
    action = executor.planner().prepare(pane, Eigen::Vector3d(0.0, 0.0, 1.2));
  }
};

}  // namespace

TEST_CASE("the touch runs from the ready pose through the pane at v_touch") {
  Setup s;
  CHECK(s.executor.stage() == TouchExecutor::Stage::None);
  CHECK_THROWS_AS(s.executor.touch(), Error);
  s.executor.approach(s.action, std::nullopt);
  CHECK(s.executor.stage() == TouchExecutor::Stage::Approaching);
  CHECK(s.executor.targetId() == 4);
  const MinSnapTrajectory t = s.executor.touch();
  CHECK(s.executor.stage() == TouchExecutor::Stage::Touching);
  CHECK((t.position(0.0) - s.action.ready_position).norm() < 1e-6);
  CHECK((t.position(t.duration()) - s.action.end_position).norm() < 1e-6);
  CHECK(s.action.ready_position.x() < 3.0);
  CHECK(s.action.end_position.x() > 3.0);
}

TEST_CASE("after a contact the return starts at rest and never moves toward the pane") {
  Setup s;
  s.executor.approach(s.action, std::nullopt);
  s.executor.touch();
  s.executor.contact();
  CHECK(s.executor.confirmed());
  // The step that reports the contact still sees the vehicle moving into the pane at v_touch.
  VehicleState at;
  at.position = Eigen::Vector3d(3.0 - 0.33, 0.0, 1.2);
  at.velocity = Eigen::Vector3d(0.3, 0.0, 0.0);
  const TouchExecutor::Leg leg = s.executor.startReturn(at);
  CHECK(s.executor.stage() == TouchExecutor::Stage::Returning);
  CHECK(leg.note == ": return to the ready pose");
  CHECK(leg.trajectory.velocity(0.0).norm() < 1e-9);
  double x = at.position.x();
  for (double tau = 0.0; tau <= leg.trajectory.duration(); tau += 0.02) {
    const double now = leg.trajectory.position(tau).x();
    CHECK(now <= x + 1e-9);  // the pane is at +x
    x = now;
  }
  CHECK((leg.trajectory.position(leg.trajectory.duration()) - s.action.ready_position).norm() < 1e-6);
}

TEST_CASE("without a contact a moving vehicle stops before it returns") {
  Setup s;
  s.executor.approach(s.action, std::nullopt);
  s.executor.touch();
  VehicleState moving;
  moving.position = s.action.ready_position + Eigen::Vector3d(0.1, 0, 0);
  moving.velocity = Eigen::Vector3d(0.3, 0, 0);
  const TouchExecutor::Leg stop = s.executor.startReturn(moving);
  CHECK(s.executor.stage() == TouchExecutor::Stage::Stopping);
  CHECK(stop.note == ": stopping before the return");
  CHECK(stop.trajectory.velocity(stop.trajectory.duration()).norm() < 1e-6);
  VehicleState rest;
  rest.position = stop.trajectory.position(stop.trajectory.duration());
  const TouchExecutor::Leg back = s.executor.startReturn(rest);
  CHECK(s.executor.stage() == TouchExecutor::Stage::Returning);
  CHECK((back.trajectory.position(back.trajectory.duration()) - s.action.ready_position).norm() < 1e-6);
  s.executor.reset();
  CHECK(s.executor.stage() == TouchExecutor::Stage::None);
  CHECK_FALSE(s.executor.action());
  CHECK(s.executor.targetId() == -1);
}
