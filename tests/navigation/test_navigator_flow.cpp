// The state machine of fig:p2p with synthetic inputs: clear path, touch → confirm → around,
// touch → invalidate → through.
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using namespace glassnav::test;

namespace {

// A 10 × 6 × 3 m hall, start and goal on either side of x = 3.
const AxisAlignedBox kHall{Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(9, 3, 3)};
const Eigen::Vector3d kStart(0, 0, 1.2), kGoal(6, 0, 1.2);

}  // namespace

TEST_CASE("a clear path is followed to the goal") {
  Navigator nav(testIntrinsics(), testConfig(kHall));
  CHECK(nav.mode() == NavigatorMode::Idle);
  Flight f(nav, kStart);
  f.once();
  CHECK(f.command.mode == NavigatorMode::Idle);
  CHECK_FALSE(f.command.trajectory);
  nav.setGoal(kGoal);
  f.once();
  CHECK(f.command.mode == NavigatorMode::Following);
  CHECK(f.command.new_trajectory);
  REQUIRE(f.command.trajectory);
  f.once();
  CHECK_FALSE(f.command.new_trajectory);
  REQUIRE(f.runToEnd(30.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK((f.state.position - kGoal).norm() <= nav.config().goal_tolerance);
  CHECK(nav.stats().replans == 1);
  CHECK(nav.stats().touches.empty());
}

TEST_CASE("potential glass in the way: approach, touch, contact, confirm, return, around") {
  Navigator nav(testIntrinsics(), testConfig(kHall));
  const GlassSurface pane = paneAtX(3.0, -1.0, 1.0, 0.4, 2.0);
  nav.addDetections({pane});
  Flight f(nav, kStart);
  f.glass = {pane};
  nav.setGoal(kGoal);
  f.once();
  CHECK(f.command.mode == NavigatorMode::Approaching);
  REQUIRE(nav.currentTouch());
  const TouchAction action = *nav.currentTouch();
  CHECK(action.surface_id == 0);
  REQUIRE(f.runToEnd(90.0));
  INFO(f.command.reason);
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(f.visited(NavigatorMode::Touching));
  CHECK(f.visited(NavigatorMode::Returning));
  CHECK(f.contacts >= 1);
  REQUIRE(nav.stats().touches.size() == 1);
  const TouchRecord& r = nav.stats().touches[0];
  CHECK(r.outcome == TouchOutcome::Confirmed);
  CHECK(r.point.x() == Approx(3.0).margin(0.02));
  CHECK(nav.surfaces().surface(0).state == SurfaceState::Confirmed);
  CHECK(nav.volumetricMap().glassVoxelCount() > 0);
  // The safety sphere never touched the glass.
  CHECK(f.min_glass_distance > nav.config().planning.vehicle_radius);
  // It flew round the pane: somewhere it passed x = 3 outside the pane's y/z extent.
  bool around = false;
  for (size_t i = 1; i < f.positions.size(); ++i)
    if ((f.positions[i - 1].x() - 3.0) * (f.positions[i].x() - 3.0) <= 0) {
      const auto& p = f.positions[i];
      around = around || std::abs(p.y()) > 1.0 || p.z() < 0.4 || p.z() > 2.0;
    }
  CHECK(around);
}

TEST_CASE("no contact up to the end position: invalidated, flies through") {
  Navigator nav(testIntrinsics(), testConfig(kHall));
  nav.addDetections({paneAtX(3.0, -1.0, 1.0, 0.4, 2.0)});
  Flight f(nav, kStart);  // no real glass: the pane is an opening
  nav.setGoal(kGoal);
  REQUIRE(f.runToEnd(90.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Invalidated);
  CHECK(nav.surfaces().surface(0).state == SurfaceState::Invalidated);
  CHECK_FALSE(f.visited(NavigatorMode::Returning));
  // Through the opening: it crossed x = 3 inside the pane.
  bool through = false;
  for (size_t i = 1; i < f.positions.size(); ++i)
    if ((f.positions[i - 1].x() - 3.0) * (f.positions[i].x() - 3.0) <= 0) {
      const auto& p = f.positions[i];
      through = through || (std::abs(p.y()) < 1.0 && p.z() > 0.4 && p.z() < 2.0);
    }
  CHECK(through);
}
