// Touch actions of subsec:touch_action inside the navigator: poses and speeds, sensor faults,
// recovery, and the stop-and-hover of subsec:exp_two_glass.
#include "glassnav/navigation/stop.hpp"
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

using namespace glassnav;
using namespace glassnav::test;

namespace {

// A corridor 2.4 m wide and 2.4 m high along x; a pane at x = 3 closes it completely.
const AxisAlignedBox kCorridor{Eigen::Vector3d(-1, -1.2, 0), Eigen::Vector3d(9, 1.2, 2.4)};
const Eigen::Vector3d kTouchStart(0, 0, 1.2), kTouchGoal(6, 0, 1.2);
GlassSurface closingPane() {
  return paneAtX(3.0, -1.4, 1.4, -0.2, 2.6);
}

// The pane at x = 3 over y in [y0, y1], seen in part (cut by the image border).
void detectPartial(Navigator& nav, double y0, double y1) {
  GlassSurface partial = paneAtX(3.0, y0, y1, 0.3, 2.1);
  partial.truncated = true;
  nav.addDetections({partial});
}

// The corridor's test config as `adjust` leaves it.
NavigatorConfig corridorConfig(const std::function<void(NavigatorConfig&)>& adjust) {
  NavigatorConfig c = testConfig(kCorridor);
  adjust(c);
  return c;
}
// A navigator with corridorConfig(adjust), one step into the flight toward kTouchGoal.
struct CorridorStart {
  explicit CorridorStart(const std::function<void(NavigatorConfig&)>& adjust)
      : nav(testIntrinsics(), corridorConfig(adjust)), f(nav, kTouchStart) {
    nav.setGoal(kTouchGoal);
    f.once();
  }
  Navigator nav;
  Flight f;
};

ContactEvent event(ContactEventType type, double t, int module = 0) {
  ContactEvent e;
  e.type = type;
  e.t = t;
  e.module = module;
  return e;
}

}  // namespace

TEST_CASE("touch poses and speeds follow subsec:touch_action") {
  for (const TouchPolicy policy : {TouchPolicy::Paper, TouchPolicy::Smart}) {
    CAPTURE(toString(policy));
    Navigator nav(testIntrinsics(), testConfig(kCorridor, policy));
    const GlassSurface pane = closingPane();
    nav.addDetections({pane});
    Flight f(nav, kTouchStart);
    nav.setGoal(kTouchGoal);
    const auto& tc = nav.config().planning.touch;
    REQUIRE(f.runUntil([](const Flight& g) { return g.command.mode == NavigatorMode::Touching; }, 30.0));
    REQUIRE(nav.currentTouch());
    const TouchAction a = *nav.currentTouch();
    // n toward the vehicle (−x), ready pose c + δ_s n, end c − δ_e n, body +x along −n.
    CHECK(a.normal.x() == Approx(-1.0).margin(1e-9));
    CHECK((a.ready_position - (a.target + tc.start_distance * a.normal)).norm() < 1e-9);
    CHECK((a.end_position - (a.target - tc.end_distance * a.normal)).norm() < 1e-9);
    CHECK(std::cos(a.yaw) == Approx(1.0).margin(1e-9));
    if (policy == TouchPolicy::Paper) CHECK((a.target - pane.centroid).norm() < 1e-9);
    // Smart aims at the crossing of the straight corridor path: the centre line.
    if (policy == TouchPolicy::Smart) CHECK(std::abs(a.target.z() - 1.2) < 0.1);
    // The approach ended at the ready pose moving toward the surface at v_touch.
    CHECK((f.state.position - a.ready_position).norm() < 0.02);
    CHECK((f.state.velocity - a.touch_velocity).norm() < 0.02);
    CHECK(f.command.touching);
    CHECK(f.command.new_trajectory);
    // During the touch: constant speed v_touch along −n, constant yaw.
    for (int i = 0; i < 20; ++i) {
      f.once();
      REQUIRE(f.command.mode == NavigatorMode::Touching);
      CHECK(f.state.velocity.norm() == Approx(tc.touch_velocity).margin(1e-6));
      CHECK(f.state.velocity.normalized().dot(-a.normal) == Approx(1.0).margin(1e-6));
      CHECK(f.state.yaw == Approx(a.yaw).margin(1e-9));
    }
    CHECK(nav.stats().touches_started == 1);
  }
}

TEST_CASE("glass closing the way: confirmed, no path, the vehicle stops and hovers") {
  Navigator nav(testIntrinsics(), testConfig(kCorridor));
  const GlassSurface pane = closingPane();
  nav.addDetections({pane});
  Flight f(nav, kTouchStart);
  f.glass = {pane};
  nav.setGoal(kTouchGoal);
  REQUIRE(f.runToEnd(60.0));
  INFO(f.command.reason);
  CHECK(f.command.mode == NavigatorMode::Hovering);
  CHECK(f.command.reason.find("no feasible path") != std::string::npos);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Confirmed);
  CHECK(nav.stats().failed_replans >= 1);
  // At rest, at the ready pose, on the start side.
  CHECK(f.state.velocity.norm() < 1e-6);
  CHECK(f.state.position.x() == Approx(2.0).margin(0.05));
  // It stays there and retries now and then.
  const int retries = nav.stats().hover_retries;
  const Eigen::Vector3d hold = f.state.position;
  f.runUntil([](const Flight&) { return false; }, 5.0);
  CHECK(nav.stats().hover_retries >= retries + 2);
  CHECK((f.state.position - hold).norm() < 1e-9);
  CHECK(f.command.mode == NavigatorMode::Hovering);
}

TEST_CASE("a sensor fault during the touch aborts it; after recovery the surface is touched again") {
  Navigator nav(testIntrinsics(), testConfig(kCorridor));
  nav.addDetections({closingPane()});
  Flight f(nav, kTouchStart);  // an opening: only a touch can tell
  nav.setGoal(kTouchGoal);
  REQUIRE(f.runUntil([](const Flight& g) { return g.command.mode == NavigatorMode::Touching; }, 30.0));
  const TouchAction a = *nav.currentTouch();
  f.runUntil([](const Flight&) { return false; }, 1.0);  // a little into the touch
  nav.addContactEvent(event(ContactEventType::Fault, f.t, 1), f.bodyPose());
  f.once();
  CHECK(f.command.mode == NavigatorMode::Returning);
  CHECK(f.command.new_trajectory);
  CHECK(nav.sensorFaulted());
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Aborted);
  CHECK(nav.surfaces().surface(0).state == SurfaceState::Unresolved);
  // Back at the ready pose, then hovering: the unresolved pane is an obstacle while the sensor is down.
  REQUIRE(f.runToEnd(30.0));
  CHECK(f.command.mode == NavigatorMode::Hovering);
  CHECK((f.state.position - a.ready_position).norm() < 0.02);
  CHECK(nav.obstacleSurfaces() == std::vector<int>{0});
  // Recovery: the next step retries at once and touches it again; no contact → invalidated → through.
  nav.addContactEvent(event(ContactEventType::Recovered, f.t, 1), f.bodyPose());
  f.once();
  CHECK_FALSE(nav.sensorFaulted());
  CHECK(f.command.mode == NavigatorMode::Approaching);
  REQUIRE(f.runToEnd(60.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
  REQUIRE(nav.stats().touches.size() == 2);
  CHECK(nav.stats().touches[1].outcome == TouchOutcome::Invalidated);
  CHECK(nav.stats().touches_started == 2);
}

TEST_CASE("a fault during the approach: no touch, hover until recovery") {
  Navigator nav(testIntrinsics(), testConfig(kCorridor));
  nav.addDetections({closingPane()});
  Flight f(nav, kTouchStart);
  nav.setGoal(kTouchGoal);
  f.once();
  REQUIRE(f.command.mode == NavigatorMode::Approaching);
  nav.addContactEvent(event(ContactEventType::Fault, f.t, 0), f.bodyPose());
  f.once();
  CHECK(f.command.mode == NavigatorMode::Hovering);
  REQUIRE(f.runToEnd(10.0));
  CHECK(f.state.velocity.norm() < 1e-6);
  CHECK(nav.stats().touches_started == 0);
  CHECK(nav.surfaces().surface(0).state == SurfaceState::Potential);
}

TEST_CASE("a contact outside a touch marks the disc across the body's axis; release events are counted") {
  const double radius = GENERATE(0.0, 0.5);
  CorridorStart start([&](NavigatorConfig& c) { c.unexpected_contact_radius = radius; });
  Navigator& nav = start.nav;
  Flight& f = start.f;
  REQUIRE(f.command.mode == NavigatorMode::Following);
  const long before = static_cast<long>(nav.volumetricMap().glassVoxelCount());
  const Eigen::Isometry3d T_world_body = f.bodyPose();
  nav.addContactEvent(event(ContactEventType::Contact, f.t), T_world_body);
  nav.addContactEvent(event(ContactEventType::Release, f.t), T_world_body);
  f.once();
  CHECK(nav.stats().unexpected_contacts == 1);
  CHECK(nav.stats().ignored_events == 1);
  const long added = static_cast<long>(nav.volumetricMap().glassVoxelCount()) - before;
  const Eigen::Vector3d tip = T_world_body * nav.config().contact.tips[0];
  const Eigen::Vector3d forward = T_world_body.rotation().col(0), side = T_world_body.rotation().col(1),
                        up = T_world_body.rotation().col(2);
  const VolumetricMap& map = nav.volumetricMap();
  CHECK(map.state(tip) == VoxelState::Occupied);
  if (radius == 0.0) {
    CHECK(added == 1);
  } else {
    // Across the axis the disc reaches `radius`, not farther; along the axis it is one voxel thick.
    CHECK(added > 40);
    CHECK(map.state(tip + 0.4 * side) == VoxelState::Occupied);
    CHECK(map.state(tip - 0.4 * up) == VoxelState::Occupied);
    CHECK(map.state(tip + 0.7 * side) != VoxelState::Occupied);
    CHECK(map.state(tip + 0.25 * forward) != VoxelState::Occupied);
    CHECK(map.state(tip - 0.25 * forward) != VoxelState::Occupied);
  }
  ContactEvent bad = event(ContactEventType::Contact, f.t, 7);
  CHECK_THROWS_WITH(nav.addContactEvent(bad, f.bodyPose()), Catch::Contains("module"));
  NavigatorConfig invalid = testConfig(kCorridor);
  invalid.unexpected_contact_radius = -0.1;
  CHECK_THROWS_WITH(invalid.validate(), Catch::Contains("NavigatorConfig.unexpected_contact_radius"));
}

TEST_CASE("a contact outside a touch: the pane is glass up to its frame beyond the disc") {
  // A rail mapped 0.8 m above the contact point (a pane's top frame): the glass layer reaches it. With
  // confirmed_glass_extension 0, or below the point where no frame is mapped, the disc alone.
  const double reach = GENERATE(0.0, 1.0);
  CorridorStart start([&](NavigatorConfig& c) { c.confirmed_glass_extension = reach; });
  Navigator& nav = start.nav;
  const Eigen::Isometry3d T_world_body = start.f.bodyPose();
  const Eigen::Vector3d tip = T_world_body * nav.config().contact.tips[0];
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), side = T_world_body.rotation().col(1);
  VolumetricMap& map = nav.volumetricMap();
  map.insertPointCloud(
      boxSurfacePoints(tip + Eigen::Vector3d(-0.05, -1.0, 0.8), tip + Eigen::Vector3d(0.05, 1.0, 0.9)),
      tip + Eigen::Vector3d(-0.6, 0.0, 0.85));
  REQUIRE(map.state(tip + 0.72 * up) != VoxelState::Occupied);
  nav.addContactEvent(event(ContactEventType::Contact, start.f.t), T_world_body);
  start.f.once();
  REQUIRE(nav.stats().unexpected_contacts == 1);
  CHECK(map.state(tip + 0.4 * up) == VoxelState::Occupied);  // the disc
  CHECK((map.state(tip + 0.72 * up) == VoxelState::Occupied) == (reach > 0));  // up to the rail
  CHECK((map.state(tip + 0.72 * up + 0.1 * side) == VoxelState::Occupied) == (reach > 0));
  CHECK(map.state(tip - 0.7 * up) != VoxelState::Occupied);  // nothing mapped below: nothing added
  CHECK(map.state(tip + 0.7 * side) != VoxelState::Occupied);
}

TEST_CASE("after a contact the command holds the contact pose and returns, never toward the pane") {
  Navigator nav(testIntrinsics(), testConfig(kCorridor));
  nav.addDetections({closingPane()});
  Flight f(nav, kTouchStart);
  nav.setGoal(kTouchGoal);
  REQUIRE(f.runUntil([](const Flight& g) { return g.command.mode == NavigatorMode::Touching; }, 30.0));
  // While touching the command states the executor's duty at the first contact.
  CHECK(f.command.touching);
  CHECK(f.command.contact_stop_distance == nav.config().contact_stop_distance);
  const TouchAction a = *nav.currentTouch();
  f.runUntil([](const Flight&) { return false; }, 1.0);
  // The contact is reported while the state the step sees still moves toward the pane at v_touch (an
  // executor a step late): the next command must not carry on into the pane to brake.
  REQUIRE(f.state.velocity.dot(-a.normal) > 0.1);
  nav.addContactEvent(event(ContactEventType::Contact, f.t), f.bodyPose());
  const NavigatorCommand cmd = nav.step(f.t, f.state);
  REQUIRE(cmd.mode == NavigatorMode::Returning);
  REQUIRE(cmd.new_trajectory);
  CHECK(cmd.contact_stop_distance == 0.0);
  const MinSnapTrajectory& tr = *cmd.trajectory;
  CHECK((tr.position(0.0) - f.state.position).norm() < 1e-9);
  CHECK(tr.velocity(0.0).norm() < 1e-9);
  for (double tau = 0.0; tau <= tr.duration(); tau += 0.01) {
    CAPTURE(tau);
    CHECK(tr.velocity(tau).dot(-a.normal) <= 1e-9);
    CHECK((tr.position(tau) - a.target).dot(a.normal) >= (f.state.position - a.target).dot(a.normal) - 1e-9);
  }
  CHECK((tr.position(tr.duration()) - a.ready_position).norm() < 0.02);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Confirmed);
  NavigatorConfig bad = testConfig(kCorridor);
  bad.contact_stop_distance = 0.0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("contact_stop_distance"));
}

TEST_CASE("addContactEvent with a pose history: the pose at the event's time, or counted without one") {
  NavigatorConfig config = testConfig(kCorridor);
  config.unexpected_contact_radius = 0.0;  // the contact point alone
  Navigator nav(testIntrinsics(), config);
  PoseBuffer poses;
  const auto body = [](double x) { return TouchActionPlanner::bodyPose(Eigen::Vector3d(x, 0, 1.2), 0.0); };
  poses.add(1.0, body(1.0));
  poses.add(1.05, body(1.1));
  // At t = 1.025 the body was at x = 1.05: module 0's tip is 0.35 m ahead of it.
  CHECK(nav.addContactEvent(event(ContactEventType::Contact, 1.025), poses));
  CHECK_FALSE(nav.addContactEvent(event(ContactEventType::Contact, 1.2), poses));  // after the newest pose
  CHECK_FALSE(nav.addContactEvent(event(ContactEventType::Contact, 0.5), poses));  // before the oldest
  CHECK(nav.stats().events_without_pose == 2);
  Flight f(nav, kTouchStart);
  nav.setGoal(kTouchGoal);
  const long before = static_cast<long>(nav.volumetricMap().glassVoxelCount());
  f.once();
  CHECK(nav.stats().unexpected_contacts == 1);
  CHECK(static_cast<long>(nav.volumetricMap().glassVoxelCount()) == before + 1);
  CHECK(nav.volumetricMap().state(Eigen::Vector3d(1.05 + 0.35, 0.10, 1.2)) == VoxelState::Occupied);
}

TEST_CASE("an opening judged unreachable from a partial view is judged again once it is seen whole") {
  // Seen in part (y in [-1.2, 0], cut by the image border), the opening's touch segment at its centroid
  // (y = -0.6) meets a post behind it: unreachable, an obstacle. Seen whole it closes the corridor and its
  // centroid moves to y = 0, clear of the post: the verdict is dropped, the touch invalidates it and the
  // vehicle flies through. Kept unreachable, the corridor would stay closed (no path, hover).
  Navigator nav(testIntrinsics(), testConfig(kCorridor));
  nav.volumetricMap().insertPointCloud(boxSurfacePoints({3.4, -0.75, 1.0}, {3.6, -0.45, 1.4}),
                                       Eigen::Vector3d(3.5, -0.6, 2.3));
  detectPartial(nav, -1.2, 0.0);
  Flight f(nav, kTouchStart);
  bool seen_whole = false;
  f.after_step = [&](Flight& g) {
    if (seen_whole || g.nav.stats().unreachable_surfaces == 0) return;
    seen_whole = true;
    g.nav.addDetections({closingPane()});
  };
  nav.setGoal(kTouchGoal);
  REQUIRE(f.runToEnd(90.0));
  INFO(f.command.reason);
  CHECK(seen_whole);
  CHECK(nav.surfaces().size() == 1);  // the whole view updated the partial surface
  CHECK(nav.stats().reconsidered_surfaces >= 1);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Invalidated);
  CHECK(f.command.mode == NavigatorMode::Reached);
}

TEST_CASE("at rest within the map's clearance of a post seen late: the vehicle steps out") {
  VehicleGeometry geometry;
  geometry.map_clearance = 0.05;  // the simulator's: the map keeps 5 cm more than the body sphere
  NavigatorConfig config = testConfig(kCorridor).withGeometry(geometry);
  Navigator nav(testIntrinsics(), config);
  Flight f(nav, kTouchStart);
  nav.setGoal(Eigen::Vector3d(2.0, 0, 1.2));
  REQUIRE(f.runToEnd(30.0));
  REQUIRE(f.command.mode == NavigatorMode::Reached);
  const Eigen::Vector3d rest = f.state.position;
  VolumetricMap& map = nav.volumetricMap();
  const double res = map.config().resolution;
  const double body = nav.config().planning.vehicle_radius + 0.5 * res;
  const double clearance = map.config().collision_radius + 0.5 * res;  // the sphere check's
  REQUIRE(clearance > body + 0.02);
  // One voxel beside the body, nearer than the planner's clearance, farther than the body sphere: no
  // plan can start there, and a step out can.
  std::optional<Eigen::Vector3d> post;  // to the side (+y), as level with the body as the grid allows
  const Eigen::Vector3d centre = ((rest / res).array().floor() + 0.5).matrix() * res;
  const auto offAxis = [&](const Eigen::Vector3d& q) {
    return std::abs(q.x() - rest.x()) + std::abs(q.z() - rest.z());
  };
  for (int i = -4; i <= 4; ++i)
    for (int j = 1; j <= 4; ++j)
      for (int k = -4; k <= 4; ++k) {
        const Eigen::Vector3d c = centre + res * Eigen::Vector3d(i, j, k);
        const double d = (c - rest).norm();
        if (d > body + 0.005 && d < clearance - 0.005 && (!post || offAxis(c) < offAxis(*post))) post = c;
      }
  REQUIRE(post);
  map.insertPointCloud(std::vector<Eigen::Vector3d>(5, *post), rest);
  REQUIRE(map.state(*post) == VoxelState::Occupied);
  nav.setGoal(kTouchGoal);
  f.once();
  INFO(f.command.reason);
  REQUIRE(nav.stats().step_outs == 1);
  CHECK_THAT(f.reasons.back(), Catch::Contains("stepping out"));
  REQUIRE(f.command.trajectory);
  const MinSnapTrajectory out = *f.command.trajectory;
  CHECK((out.position(out.duration()) - *post).norm() > (rest - *post).norm());
  CHECK(voxelClearance(map, out.position(out.duration()), 1.0) >= clearance - 1e-9);
  // From there a plan starts to the goal.
  CHECK(f.runToEnd(60.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
}

TEST_CASE("at rest too close to an unexpected contact to step out: the vehicle backs out the way it came") {
  Navigator nav(testIntrinsics(), testConfig(kCorridor));
  Flight f(nav, kTouchStart);
  nav.setGoal(Eigen::Vector3d(2.0, 0, 1.2));
  REQUIRE(f.runToEnd(30.0));
  REQUIRE(f.command.mode == NavigatorMode::Reached);
  // A contact reported as if the body were 0.12 m behind where it rests: the disc stands 0.23 m ahead of
  // its centre, nearer than the body sphere plus half a voxel, so stepOutTarget finds no way out.
  Eigen::Isometry3d T = f.bodyPose();
  T.translation() -= 0.12 * T.rotation().col(0);
  nav.addContactEvent(event(ContactEventType::Contact, f.t), T);
  const Eigen::Vector3d rest = f.state.position;
  nav.setGoal(kTouchGoal);
  f.once();
  CHECK(nav.stats().unexpected_contacts == 1);
  const VolumetricMap& map = nav.volumetricMap();
  const double start = voxelClearance(map, rest, 1.0);
  REQUIRE(start < nav.config().planning.vehicle_radius + 0.5 * map.config().resolution);
  REQUIRE(f.command.mode == NavigatorMode::Following);
  REQUIRE(nav.stats().step_outs == 1);
  CHECK_THAT(f.reasons.back(), Catch::Contains("backing out"));
  REQUIRE(f.command.trajectory);
  const MinSnapTrajectory back = *f.command.trajectory;
  for (double tau = 0.0; tau <= back.duration(); tau += 0.02) {
    CAPTURE(tau);
    const Eigen::Vector3d p = back.position(tau);
    CHECK(voxelClearance(map, p, 1.0) >= start - 1e-9);  // never nearer the disc
    CHECK(std::abs(p.y()) < 0.01);                        // on the line it came along
    CHECK(p.x() <= rest.x() + 1e-9);
  }
  CHECK(rest.x() - back.position(back.duration()).x() >= nav.config().safety.trail_min_move);
  // From there a plan starts, round the disc, to the goal.
  CHECK(f.runToEnd(60.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
}

TEST_CASE("a touch whose centroid segment meets the frame is aimed inside the polygon clear of it") {
  // A wall across the corridor with a 0.95 m gap (y in [-0.9, 0.05]); the pane in it seen in part from
  // beside the wall's upper piece: its polygon is 0.45 m wide and its centroid (y = -0.175) lies 0.225 m
  // from that piece's voxels, so the body passing the plane there would meet them before the tips are
  // past it. Aimed 0.1 m or more farther from the wall the touch can be flown; without that the surface
  // is unreachable, an obstacle, and the gap beside it is too narrow: no path.
  NavigatorConfig config = testConfig(kCorridor);
  const double shift = GENERATE(0.0, 0.6);
  config.touch_aim_shift = shift;
  Navigator nav(testIntrinsics(), config);
  nav.volumetricMap().insertPointCloud(boxSurfacePoints({2.95, 0.05, 0.0}, {3.05, 1.2, 2.4}),
                                       Eigen::Vector3d(3.3, 0.6, 1.2));
  nav.volumetricMap().insertPointCloud(boxSurfacePoints({2.95, -1.2, 0.0}, {3.05, -0.9, 2.4}),
                                       Eigen::Vector3d(3.3, -1.05, 1.2));
  detectPartial(nav, -0.4, 0.05);
  Flight f(nav, kTouchStart);
  nav.setGoal(kTouchGoal);
  REQUIRE(f.runToEnd(90.0));
  INFO(f.command.reason);
  if (shift == 0.0) {
    CHECK(f.command.mode == NavigatorMode::Hovering);
    CHECK(nav.stats().unreachable_surfaces == 1);
    CHECK(nav.stats().touches.empty());
    return;
  }
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(nav.stats().unreachable_surfaces == 0);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Invalidated);
  CHECK(std::any_of(f.reasons.begin(), f.reasons.end(),
                    [](const std::string& r) { return r.find("m off its centroid") != std::string::npos; }));
  // The aim: inside the polygon, farther from the wall than the centroid by at least a voxel.
  const Eigen::Vector3d aim = nav.stats().touches[0].point;
  CHECK(aim.y() <= -0.27);
  CHECK(aim.y() >= -0.4);
  CHECK(std::abs(aim.x() - 3.0) < 1e-9);
}

TEST_CASE("a touch from a pane's other side: the approach round its edge keeps its ready pose") {
  // The goal lies in a pocket (walls at x = 1.35 and y = ±0.75) closed by an opening reported as glass
  // at x = 3. The ready pose on the vehicle's side is inside the pocket, with no path to it; the touch is
  // flown from the far side, whose approach passes the pane's plane beside it. Judged from where the
  // vehicle is, the ready pose would flip across the plane there, and the approach start over for ever.
  const AxisAlignedBox bounds{Eigen::Vector3d(-1, -2.4, 0), Eigen::Vector3d(9, 2.4, 2.4)};
  Navigator nav(testIntrinsics(), testConfig(bounds));
  VolumetricMap& map = nav.volumetricMap();
  map.insertPointCloud(boxSurfacePoints({1.3, -0.8, 0.0}, {1.4, 0.8, 2.4}), Eigen::Vector3d(0.5, 0, 1.2));
  map.insertPointCloud(boxSurfacePoints({1.3, 0.7, 0.0}, {3.0, 0.8, 2.4}), Eigen::Vector3d(2.2, 1.5, 1.2));
  map.insertPointCloud(boxSurfacePoints({1.3, -0.8, 0.0}, {3.0, -0.7, 2.4}), Eigen::Vector3d(2.2, -1.5, 1.2));
  const GlassSurface pane = paneAtX(3.0, -0.75, 0.75, 0.0, 2.4);
  Flight f(nav, Eigen::Vector3d(0, 0, 1.2));
  f.before_step = [&](Flight& g) { g.nav.addDetections({pane}); };  // seen in every frame, as in flight
  nav.setGoal(Eigen::Vector3d(2.2, 0, 1.2));
  REQUIRE(f.runToEnd(120.0));
  INFO(f.command.reason);
  CHECK(f.command.mode == NavigatorMode::Reached);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Invalidated);
  CHECK(std::none_of(f.reasons.begin(), f.reasons.end(),
                     [](const std::string& r) { return r.find("ready pose shifted") != std::string::npos; }));
  // Touched from the far side: the vehicle was beyond the plane before it was in the pocket.
  const auto far = std::find_if(f.positions.begin(), f.positions.end(),
                                [](const Eigen::Vector3d& p) { return p.x() > 3.5; });
  const auto inside = std::find_if(f.positions.begin(), f.positions.end(), [](const Eigen::Vector3d& p) {
    return p.x() > 1.4 && p.x() < 2.9 && std::abs(p.y()) < 0.5;
  });
  CHECK(far < inside);
}
