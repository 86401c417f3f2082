// Touch policies (Paper, Smart with and without P(glass) weighting, NoContact), unreachable ready
// poses, and replanning on new depth and new surfaces.
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace glassnav;
using namespace glassnav::test;

namespace {

const Eigen::Vector3d kPolicyStart(0, 0, 1.2), kPolicyGoal(6, 0, 1.2);
const AxisAlignedBox kPolicyHall{Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(9, 3, 2.4)};
// A hall whose wall at x = 3 has a window (y, z ∈ [−1, 1] × [0.2, 2.2]) and, far away, a gap at y > 10.5.
const AxisAlignedBox kLongHall{Eigen::Vector3d(-1, -1.2, 0), Eigen::Vector3d(9, 12, 2.4)};
GlassSurface windowPane(double confidence = 0.9) {
  return paneAtX(3.0, -1.0, 1.0, 0.2, 2.2, confidence);
}

void buildWindowWall(Navigator& nav) {
  std::vector<Eigen::Vector3d> wall;
  auto add = [&wall](Eigen::Vector3d lo, Eigen::Vector3d hi) {
    const auto pts = boxSurfacePoints(lo, hi);
    wall.insert(wall.end(), pts.begin(), pts.end());
  };
  add({2.95, -1.3, 0}, {3.05, -1.0, 2.4});
  add({2.95, 1.0, 0}, {3.05, 10.5, 2.4});
  add({2.95, -1.0, 0}, {3.05, 1.0, 0.2});
  add({2.95, -1.0, 2.2}, {3.05, 1.0, 2.4});
  nav.volumetricMap().insertGlassPoints(wall);
}

// True when a step of the flight crossed x = x0 at a point inside the rectangle y, z ∈ [y0, y1] × [z0, z1].
bool crossedInside(const Flight& f, double x0, double y0, double y1, double z0, double z1) {
  for (size_t i = 1; i < f.positions.size(); ++i) {
    const Eigen::Vector3d& a = f.positions[i - 1];
    const Eigen::Vector3d& b = f.positions[i];
    if ((a.x() - x0) * (b.x() - x0) > 0 || a.x() == b.x()) continue;
    const Eigen::Vector3d p = a + (b - a) * ((x0 - a.x()) / (b.x() - a.x()));
    if (p.y() >= y0 && p.y() <= y1 && p.z() >= z0 && p.z() <= z1) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("Smart flies a short detour instead of touching; Paper touches") {
  const GlassSurface small = paneAtX(3.0, -0.4, 0.4, 0.8, 1.6);
  for (const TouchPolicy policy : {TouchPolicy::Smart, TouchPolicy::Paper}) {
    CAPTURE(toString(policy));
    Navigator nav(testIntrinsics(), testConfig(kPolicyHall, policy));
    nav.addDetections({small});
    Flight f(nav, kPolicyStart);
    f.glass = {small};
    nav.setGoal(kPolicyGoal);
    REQUIRE(f.runToEnd(90.0));
    CHECK(f.command.mode == NavigatorMode::Reached);
    if (policy == TouchPolicy::Smart) {
      CHECK(nav.stats().touches.empty());
      CHECK(nav.stats().detours_instead_of_touch == 1);
      REQUIRE(nav.stats().smart_decisions.size() == 1);
      const SmartDecision& d = nav.stats().smart_decisions[0];
      CHECK(d.chose_detour);
      CHECK(d.detour <= d.touch_if_open);
      // Touching costs at least the full touch segment (δ_s + δ_e) / v_touch.
      CHECK(d.touch_if_open >= 10.0);
      CHECK(nav.surfaces().surface(0).state == SurfaceState::Potential);
      CHECK_FALSE(crossedInside(f, 3.0, -0.4 - 0.25, 0.4 + 0.25, 0.8 - 0.25, 1.6 + 0.25));
    } else {
      REQUIRE(nav.stats().touches.size() == 1);
      CHECK(nav.stats().touches[0].outcome == TouchOutcome::Confirmed);
      CHECK(nav.stats().smart_decisions.empty());
    }
  }
}

TEST_CASE("Smart touches when the detour is long") {
  Navigator nav(testIntrinsics(), testConfig(kLongHall, TouchPolicy::Smart));
  buildWindowWall(nav);
  nav.addDetections({windowPane()});
  Flight f(nav, kPolicyStart);  // the window is open
  nav.setGoal(kPolicyGoal);
  REQUIRE(f.runToEnd(120.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
  REQUIRE(nav.stats().smart_decisions.size() == 1);
  const SmartDecision& d = nav.stats().smart_decisions[0];
  CHECK_FALSE(d.chose_detour);
  CHECK(d.detour > d.touch_if_open);
  CHECK(nav.stats().detours_instead_of_touch == 0);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Invalidated);
  CHECK(crossedInside(f, 3.0, -1.0, 1.0, 0.2, 2.2));
}

TEST_CASE("Smart weighted by P(glass): a likely pane is not worth touching when the detour is shorter") {
  for (const double confidence : {0.99, 0.1}) {
    CAPTURE(confidence);
    NavigatorConfig config = testConfig(kLongHall, TouchPolicy::Smart);
    config.weight_by_confidence = true;
    Navigator nav(testIntrinsics(), config);
    buildWindowWall(nav);
    nav.addDetections({windowPane(confidence)});
    Flight f(nav, kPolicyStart);
    nav.setGoal(kPolicyGoal);
    f.once();
    REQUIRE(nav.stats().smart_decisions.size() == 1);
    const SmartDecision& d = nav.stats().smart_decisions[0];
    CHECK(d.p_glass == Approx(confidence));
    CHECK(d.expected_touch == Approx(d.p_glass * d.touch_if_glass + (1 - d.p_glass) * d.touch_if_open));
    // Glass would cost the touch and the detour from the ready pose: more than the detour alone.
    CHECK(d.touch_if_glass > d.detour);
    CHECK(d.touch_if_open < d.detour);
    CHECK(d.chose_detour == (confidence > 0.5));
    CHECK(f.command.mode == (confidence > 0.5 ? NavigatorMode::Following : NavigatorMode::Approaching));
  }
}

TEST_CASE("NoContact never touches: around a pane, or hover when panes close the way") {
  SECTION("around") {
    Navigator nav(testIntrinsics(), testConfig(kPolicyHall, TouchPolicy::NoContact));
    nav.addDetections({windowPane()});
    Flight f(nav, kPolicyStart);
    nav.setGoal(kPolicyGoal);
    REQUIRE(f.runToEnd(60.0));
    CHECK(f.command.mode == NavigatorMode::Reached);
    CHECK_FALSE(f.visited(NavigatorMode::Approaching));
    CHECK(nav.stats().touches.empty());
    CHECK(nav.obstacleSurfaces() == std::vector<int>{0});
    CHECK_FALSE(crossedInside(f, 3.0, -1.25, 1.25, -0.05, 2.45));
  }
  SECTION("closed") {
    Navigator nav(testIntrinsics(), testConfig(kLongHall, TouchPolicy::NoContact));
    buildWindowWall(nav);
    nav.addDetections({windowPane(), paneAtX(3.0, 10.5, 12.2, -0.2, 2.6)});
    Flight f(nav, kPolicyStart);
    nav.setGoal(kPolicyGoal);
    f.once();
    CHECK(f.command.mode == NavigatorMode::Hovering);
    CHECK(f.command.reason.find("no feasible path") != std::string::npos);
    REQUIRE(f.runToEnd(10.0));
    CHECK((f.state.position - kPolicyStart).norm() < 1e-9);
    CHECK(nav.stats().touches_started == 0);
  }
}

TEST_CASE("at rest within the clearance of a surface's outline extended to its frame, the plan still starts") {
  // Enclosure soak seed 5104 (smart): the vehicle stopped 0.3 m from where a pane seen in part reaches
  // its frame post. The planner keeps clear of the outline extended to the frame, so the start was
  // blocked; the surfaces at the start were lifted by their polygon as seen, 0.5 m away, so none was,
  // and every retry ended start_blocked. Here the pane is seen over y < -0.4, its post stands at y = 0.5
  // (NoContact avoids every surface; Smart, which would touch it, is the control).
  for (const TouchPolicy policy : {TouchPolicy::NoContact, TouchPolicy::Smart}) {
    CAPTURE(toString(policy));
    Navigator nav(testIntrinsics(), testConfig(kPolicyHall, policy));
    nav.volumetricMap().insertPointCloud(boxSurfacePoints({3.95, 0.45, 0.0}, {4.05, 0.55, 2.4}),
                                         {2.0, 0.5, 1.2});
    nav.addDetections({paneAtX(4.0, -1.9, -0.4, 0.3, 2.2)});
    Flight f(nav, {3.7, 0.0, 1.2});
    nav.setGoal({0.0, 0.0, 1.2});
    const bool ended = f.runToEnd(60.0);
    INFO(f.command.reason);
    REQUIRE(ended);
    CHECK(f.command.mode == NavigatorMode::Reached);
  }
}

TEST_CASE("a ready pose outside the bounds makes the surface an obstacle") {
  const AxisAlignedBox bounds{Eigen::Vector3d(0, -3, 0), Eigen::Vector3d(9, 3, 2.4)};
  Navigator nav(testIntrinsics(), testConfig(bounds));
  nav.addDetections({paneAtX(0.7, -0.4, 0.4, 0.8, 1.6)});
  Flight f(nav, Eigen::Vector3d(0.2, 0, 1.2));
  nav.setGoal(kPolicyGoal);
  f.once();
  INFO(f.command.reason);
  CHECK(f.command.mode == NavigatorMode::Following);
  CHECK(nav.stats().unreachable_surfaces == 1);
  CHECK(f.command.reason.find("outside the bounds") != std::string::npos);
  CHECK(nav.obstacleSurfaces() == std::vector<int>{0});
  REQUIRE(f.runToEnd(60.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(nav.stats().touches.empty());
}

TEST_CASE("new depth in the way triggers a replan around it") {
  Navigator nav(testIntrinsics(), testConfig(kPolicyHall));
  Flight f(nav, kPolicyStart);
  nav.setGoal(kPolicyGoal);
  f.once();
  REQUIRE(f.command.mode == NavigatorMode::Following);
  const Eigen::Isometry3d T = cameraLookingAlongX(Eigen::Vector3d(0.1, 0, 1.2));
  const std::vector<float> depth =
      boxDepth(nav.detector().intrinsics(), T, {3.0, -1.0, -0.5}, {3.2, 1.0, 3.0});
  nav.addDepth(DepthImageView::fromFloat(depth.data(), 80, 60), T);
  REQUIRE_FALSE(nav.volumetricMap().isFree(Eigen::Vector3d(3.0, 0, 1.2)));
  REQUIRE(f.runUntil([](const Flight& g) { return g.command.new_trajectory; }, 1.0));
  CHECK(nav.stats().collision_replans == 1);
  CHECK(f.command.mode == NavigatorMode::Following);
  REQUIRE(f.runToEnd(60.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK_FALSE(crossedInside(f, 3.0, -1.2, 1.2, -1.0, 3.0));
}

TEST_CASE("no path while moving: brake within a_m, then hover at rest") {
  const AxisAlignedBox corridor{Eigen::Vector3d(-1, -1.2, 0), Eigen::Vector3d(9, 1.2, 2.4)};
  Navigator nav(testIntrinsics(), testConfig(corridor));
  Flight f(nav, kPolicyStart);
  nav.setGoal(Eigen::Vector3d(8, 0, 1.2));
  REQUIRE(f.runUntil([](const Flight& g) { return g.state.velocity.norm() > 0.8; }, 10.0));
  const double x = f.state.position.x();
  const Eigen::Isometry3d T = cameraLookingAlongX(f.state.position);
  const std::vector<float> depth =
      boxDepth(nav.detector().intrinsics(), T, {x + 2.5, -1.5, -0.5}, {x + 2.7, 1.5, 3.0});
  nav.addDepth(DepthImageView::fromFloat(depth.data(), 80, 60), T);
  REQUIRE(f.runUntil([](const Flight& g) { return g.command.mode == NavigatorMode::Hovering; }, 1.0));
  INFO(f.command.reason);
  CHECK(f.command.new_trajectory);
  const auto braking = f.command.trajectory;
  CHECK(braking->maxAcceleration() <= nav.config().planning.limits.max_acceleration * 1.001);
  REQUIRE(f.runToEnd(10.0));
  CHECK(f.state.velocity.norm() < 1e-6);
  CHECK(f.state.position.x() < x + 2.5 - nav.config().planning.vehicle_radius);
  CHECK(nav.volumetricMap().isFree(f.state.position));
}

TEST_CASE("a surface seen min_observations times crosses the trajectory: replan, approach") {
  NavigatorConfig config = testConfig(kPolicyHall);
  config.min_observations = 2;
  Navigator nav(testIntrinsics(), config);
  Flight f(nav, kPolicyStart);
  nav.addDetections({windowPane()});
  nav.setGoal(kPolicyGoal);
  f.once();
  CHECK(f.command.mode == NavigatorMode::Following);  // seen once: not acted on yet
  f.once();
  nav.addDetections({windowPane()});
  REQUIRE(nav.surfaces().surface(0).observations == 2);
  REQUIRE(f.runUntil([](const Flight& g) { return g.command.new_trajectory; }, 1.0));
  CHECK(f.command.mode == NavigatorMode::Approaching);
  CHECK(nav.stats().safety_replans == 1);
}

TEST_CASE("a surface seen late, close ahead at speed: no false unreachable, the touch still happens") {
  const AxisAlignedBox corridor{Eigen::Vector3d(-1, -1.2, 0), Eigen::Vector3d(12, 1.2, 2.4)};
  for (const double gap : {1.2, 1.6, 2.5, 4.0}) {
    CAPTURE(gap);
    Navigator nav(testIntrinsics(), testConfig(corridor));
    Flight f(nav, kPolicyStart);
    nav.setGoal({10, 0, 1.2});
    REQUIRE(f.runUntil([](const Flight& g) { return g.state.velocity.norm() > 0.95; }, 10.0));
    const double x = f.state.position.x() + gap;
    const GlassSurface pane = paneAtX(x, -1.4, 1.4, -0.2, 2.6);
    f.glass = {pane};
    nav.addDetections({pane});
    REQUIRE(f.runToEnd(60.0));
    INFO(f.command.reason);
    CHECK(nav.stats().unreachable_surfaces == 0);
    // The approach was planned from the moving state (or, where that fails, after braking).
    CHECK(nav.stats().touches_started == 1);
    REQUIRE(nav.stats().touches.size() == 1);
    CHECK(nav.stats().touches[0].outcome == TouchOutcome::Confirmed);
    CHECK(f.min_glass_distance > nav.config().planning.vehicle_radius);
    CHECK(f.command.mode == NavigatorMode::Hovering);
  }
}
