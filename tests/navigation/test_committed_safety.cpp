// The committed-safe rule (CommittedSafety): a committed trajectory's backup must stop in observed free
// space, clear of glass surfaces; the swept volume counts as observed; splicing and turning first.
#include "glassnav/error.hpp"
#include "glassnav/navigation/committed_safety.hpp"
#include "glassnav/navigation/navigator.hpp"
#include "glassnav/perception/glass_segmenter.hpp"
#include "glassnav/planning/touch_action.hpp"
#include "glassnav/planning/yaw.hpp"
#include "nav_fixtures.hpp"

#include <algorithm>
#include <catch2/catch.hpp>

#include <cmath>
#include <optional>

using namespace glassnav;
using namespace glassnav::test;

namespace {

const Eigen::Vector3d kOrigin(-1.0, 0.0, 1.5);

VolumetricMapConfig mapConfig(double max_range) {
  VolumetricMapConfig c;
  c.bounds = {Eigen::Vector3d(-4, -6, 0), Eigen::Vector3d(12, 6, 3)};
  c.max_range = max_range;
  c.unknown_is_free = true;  // optimistic, as the navigator plans: only the rule looks at unknown space
  return c;
}

// Rays from kOrigin over ±60° azimuth and ±50° elevation around +x, ending on a wall at x = `wall_x`
// (mapped when within range) or, with no wall, far away: free space is observed up to max_range.
VolumetricMap observedMap(std::optional<double> wall_x, double max_range) {
  VolumetricMap map(mapConfig(max_range));
  std::vector<Eigen::Vector3d> points;
  for (double az = -60.0; az <= 60.0; az += 0.5)
    for (double el = -50.0; el <= 50.0; el += 0.5) {
      const double a = az * M_PI / 180, e = el * M_PI / 180;
      const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      points.push_back(kOrigin + d * (wall_x ? (*wall_x - kOrigin.x()) / d.x() : 30.0));
    }
  map.insertPointCloud(points, kOrigin);
  return map;
}

MinSnapTrajectory straightAlongX(double x0, double speed, double duration) {
  MinSnapTrajectory t =
      MinSnapTrajectory::constantVelocity({x0, 0.0, kOrigin.z()}, Eigen::Vector3d(speed, 0, 0), duration);
  t.setYaw(YawProfile::constant(0.0, duration));
  return t;
}

}  // namespace

TEST_CASE("CommittedSafetyConfig is validated by name and value") {
  CommittedSafetyConfig c;
  CHECK_NOTHROW(c.validate());
  c.latency = -0.1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("CommittedSafetyConfig.latency") && Catch::Contains("-0.1"));
  c = {};
  c.slowdown_scales = {1.5, 0.5};
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("CommittedSafetyConfig.slowdown_scales"));
  c = {};
  c.sample_step = 0.0;
  CHECK_THROWS_AS(c.validate(), Error);
  c = {};
  c.veer_angles = {0.35, 2.0};
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("CommittedSafetyConfig.veer_angles") && Catch::Contains("2"));
  c.veer_angles.clear();  // none: a stop that straight braking cannot verify stays a last resort
  CHECK_NOTHROW(c.validate());
  c = {};
  c.touch_corridor_radius = -0.1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("CommittedSafetyConfig.touch_corridor_radius") &&
                                      Catch::Contains("-0.1"));
}

TEST_CASE("A backup that stops in observed free space is safe; one reaching unknown space is not") {
  // Depth clipped at 3 m: free space up to x ≈ 2, unknown beyond, nothing mapped as occupied.
  const VolumetricMap map = observedMap(std::nullopt, 3.0);
  REQUIRE(map.occupiedVoxelCount() == 0);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  rule.markSwept({0.0, 0.0, kOrigin.z()});

  SECTION("slow, far from the frontier") {
    const BackupVerdict v = rule.check(straightAlongX(0.0, 0.3, 5.0), 0.0, 0.3, {});
    CHECK(v.safe);
    CHECK(v.problem.empty());
    CHECK(v.commit_time == Approx(0.3));
    // The backup starts at the commit state and ends at rest.
    CHECK((v.backup.position(0.0) - Eigen::Vector3d(0.09, 0, kOrigin.z())).norm() < 1e-9);
    CHECK(v.backup.velocity(v.backup.duration()).norm() < 1e-6);
  }
  SECTION("fast toward the frontier: the braking path leaves observed space") {
    const MinSnapTrajectory fast = straightAlongX(1.2, 0.95, 5.0);
    CHECK(map.isFree(fast.position(2.0)));  // the map alone is optimistic there
    const BackupVerdict v = rule.check(fast, 0.0, 0.3, {});
    CHECK_FALSE(v.safe);
    CHECK_THAT(v.problem, Catch::Contains("unobserved space"));
    CHECK(v.where.x() > 1.1);
  }
  SECTION("the committed piece itself may reach unknown space") {
    const BackupVerdict v = rule.check(straightAlongX(1.5, 0.9, 5.0), 0.0, 1.0, {});
    CHECK_FALSE(v.safe);
    CHECK_THAT(v.problem, Catch::Contains("committed piece"));
  }
}

TEST_CASE("A mapped obstacle inside the braking path fails the rule") {
  const VolumetricMap map = observedMap(3.0, 5.0);  // the wall at x = 3 is mapped
  REQUIRE(map.occupiedVoxelCount() > 0);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  rule.markSwept({1.8, 0.0, kOrigin.z()});
  rule.markSwept({1.0, 0.0, kOrigin.z()});
  const BackupVerdict v = rule.check(straightAlongX(1.8, 0.95, 5.0), 0.0, 0.3, {});
  CHECK_FALSE(v.safe);
  CHECK_THAT(v.problem, Catch::Contains("mapped obstacle"));
  CHECK(rule.check(straightAlongX(1.0, 0.3, 5.0), 0.0, 0.3, {}).safe);
}

TEST_CASE("Voxels the vehicle has swept count as observed") {
  const VolumetricMap map = observedMap(std::nullopt, 5.0);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  const Eigen::Vector3d behind(-1.8, 0.0, kOrigin.z());  // behind the sensor: never seen
  std::string problem;
  CHECK_FALSE(rule.isSafe(behind, {}, -1, &problem));
  CHECK_THAT(problem, Catch::Contains("unobserved"));
  rule.markSwept(behind);
  CHECK(rule.isSafe(behind, {}));
  CHECK(rule.sweptVoxelCount() > 100);
  // A little further back is still unknown: the sweep covers the body sphere only.
  CHECK_FALSE(rule.isSafe(behind - Eigen::Vector3d(0.3, 0, 0), {}));
  rule.clearSwept();
  CHECK_FALSE(rule.isSafe(behind, {}));
}

TEST_CASE("Glass surfaces block the backup, except the exempt touch target") {
  const VolumetricMap map = observedMap(std::nullopt, 5.0);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  rule.markSwept({0.0, 0.0, kOrigin.z()});
  GlassSurface pane = paneAtX(1.0, -1.0, 1.0, 1.0, 2.0);
  pane.id = 3;
  const MinSnapTrajectory t = straightAlongX(0.0, 0.9, 5.0);  // brakes through x = 1
  const BackupVerdict blocked = rule.check(t, 0.0, 0.3, {pane});
  CHECK_FALSE(blocked.safe);
  CHECK_THAT(blocked.problem, Catch::Contains("surface 3"));
  CHECK(rule.check(t, 0.0, 0.3, {pane}, 3).safe);
  CHECK(rule.check(t, 0.0, 0.3, {}).safe);
}

TEST_CASE("An approach exempts its target and the target's pane's other surfaces on the touch line only") {
  // Held-out enclosure seed 5161 (paper, with a stall rule tried in stop 42): approaching a potential
  // pane seen in part, the approach swung past the plane 0.7 m beside the aim point, where the rule had
  // exempted the target (and dropped the pane's second surface) for the whole approach; the body met
  // the pane. Pane plane x = 2 (observed free space round it, the rule's unknown space out of the way):
  // the target (id 0) spans y in [-0.2, 1.5], its pane's second surface (id 1) y in [0.9, 2.0]; the
  // touch line runs along x through y = 1.
  const VolumetricMap map = observedMap(std::nullopt, 6.0);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  const double z = kOrigin.z();
  GlassSurface target = makePane({{2.0, -0.2, 0.5}, {2.0, 1.5, 0.5}, {2.0, 1.5, 2.2}, {2.0, -0.2, 2.2}});
  target.id = 0;
  GlassSurface second = makePane({{2.0, 0.9, 0.5}, {2.0, 2.0, 0.5}, {2.0, 2.0, 2.2}, {2.0, 0.9, 2.2}});
  second.id = 1;
  const std::vector<GlassSurface> both{target, second};
  const Exemption approach(0, TouchLine{{1.0, 1.0, z}, {3.0, 1.0, z}}, {1});
  const Eigen::Vector3d on_line(1.8, 1.0, z), beside(1.8, 0.0, z), near_line(1.8, 1.25, z);
  REQUIRE(map.isFree(on_line));
  REQUIRE(map.isFree(beside));
  // On the line both surfaces are the touch's: its tips meet their common plane first.
  CHECK(rule.isSafe(on_line, both, approach));
  CHECK(rule.isSafe(near_line, both, approach));  // 0.25 m off the line, within touch_corridor_radius
  // A plain id exempts the target everywhere but not its pane's other surface.
  std::string problem;
  CHECK_FALSE(rule.isSafe(on_line, both, 0, &problem));
  CHECK_THAT(problem, Catch::Contains("surface 1"));
  // Beside the line (1 m from it, 0.2 m from the target's plane inside its polygon) nothing is exempt.
  CHECK(rule.isSafe(beside, both, 0));
  problem.clear();
  CHECK_FALSE(rule.isSafe(beside, both, approach, &problem));
  CHECK_THAT(problem, Catch::Contains("surface 0"));
  // A narrower corridor leaves the sample 0.25 m off the line outside it.
  CommittedSafetyConfig narrow;
  narrow.touch_corridor_radius = 0.2;
  CommittedSafety narrow_rule(map, PlanningConfig{}, narrow);
  CHECK(narrow_rule.isSafe(on_line, both, approach));
  CHECK_FALSE(narrow_rule.isSafe(near_line, both, approach));
  // Braking along the line toward the plane (an approach's end at 1 m/s) is the touch's; the same
  // braking 1 m beside the line is not.
  const auto along = [&](double y) {
    MinSnapTrajectory t = MinSnapTrajectory::constantVelocity({1.2, y, z}, Eigen::Vector3d(1.0, 0, 0), 0.3);
    t.setYaw(YawProfile::constant(0.0, 0.3));
    return t;
  };
  CHECK(rule.check(along(1.0), 0.0, 0.3, both, approach).safe);
  CHECK_FALSE(rule.check(along(0.0), 0.0, 0.3, both, approach).safe);
  CHECK(rule.check(along(0.0), 0.0, 0.3, both, 0).safe);
}

TEST_CASE("safeStop verifies a hold where the vehicle is and braking into observed space") {
  const VolumetricMap map = observedMap(std::nullopt, 3.0);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  VehicleState s;
  s.position = {0.0, 0.0, kOrigin.z()};
  rule.markSwept(s.position);
  CHECK(rule.safeStop(s, {}).verified_free);
  s.velocity = {0.5, 0, 0};
  CHECK(rule.safeStop(s, {}).verified_free);
  s.position.x() = 1.6;
  s.velocity = {1.0, 0, 0};
  rule.markSwept(s.position);
  CHECK_FALSE(rule.safeStop(s, {}).verified_free);
}

TEST_CASE("spliceTrajectory follows the trajectory, then the tail") {
  const std::vector<Eigen::Vector3d> wp{{0, 0, 1}, {1, 0.5, 1.2}, {2, 0, 1.5}, {3, 1, 1}};
  MinSnapTrajectory a = MinSnapTrajectory::solve(wp, {1.0, 1.2, 0.9}, {Eigen::Vector3d(0.2, 0, 0), Eigen::Vector3d::Zero()}, {});
  a.setYaw(YawProfile::constant(0.4, a.duration()));
  const double tau0 = 0.7, tau1 = 2.5;
  VehicleState s;
  s.position = a.position(tau1);
  s.velocity = a.velocity(tau1);
  s.acceleration = a.acceleration(tau1);
  s.yaw = 0.4;
  const StopPlan stop = planStop(s, PlanningConfig{}, nullptr);
  const MinSnapTrajectory b = spliceTrajectory(a, tau0, tau1, stop.trajectory);
  CHECK(b.duration() == Approx(tau1 - tau0 + stop.trajectory.duration()));
  for (double t = 0.0; t <= tau1 - tau0; t += 0.05) {
    CHECK((b.position(t) - a.position(tau0 + t)).norm() < 1e-9);
    CHECK((b.velocity(t) - a.velocity(tau0 + t)).norm() < 1e-8);
  }
  for (double t = 0.0; t <= stop.trajectory.duration(); t += 0.05)
    CHECK((b.position(tau1 - tau0 + t) - stop.trajectory.position(t)).norm() < 1e-9);
  CHECK(b.yaw(0.3) == Approx(0.4));
}

TEST_CASE("turnFirst turns on the spot within the yaw limits, then flies the trajectory") {
  MinSnapTrajectory t = straightAlongX(1.0, 0.5, 2.0);
  t.setYaw(YawProfile::constant(M_PI / 2, 2.0));
  DynamicLimits limits;  // 1.05 rad/s, 1.05 rad/s²
  const MinSnapTrajectory turned = turnFirst(t, 0.0, limits);
  // Trapezoid: π/2 > ξ̇²/ξ̈, so e/ξ̇ + ξ̇/ξ̈.
  const double t_turn = (M_PI / 2) / 1.05 + 1.0;
  CHECK(turned.duration() == Approx(2.0 + t_turn).margin(1e-9));
  CHECK((turned.position(0.5 * t_turn) - t.position(0.0)).norm() < 1e-12);
  CHECK(turned.velocity(0.5 * t_turn).norm() < 1e-12);
  CHECK(turned.yaw(t_turn) == Approx(M_PI / 2).margin(1e-3));
  CHECK(turned.yawProfile()->maxRate() <= 1.05 + 1e-6);
  CHECK(turned.yawProfile()->maxAcceleration() <= 1.05 + 1e-6);
  CHECK((turned.position(t_turn + 1.0) - t.position(1.0)).norm() < 1e-9);
  CHECK(firstHeading(t).value() == Approx(0.0));
  CHECK_FALSE(firstHeading(MinSnapTrajectory::constantVelocity({0, 0, 0}, {0, 0, 0.5}, 2.0)));
  // A hook: along +y for 0.1 m, then along +x. The heading is where the plan first gets min_distance
  // away; a coarse sampling only sees it later.
  MinSnapTrajectory up = MinSnapTrajectory::constantVelocity({0, 0, 0}, {0, 0.1, 0}, 1.0);
  const MinSnapTrajectory across = MinSnapTrajectory::constantVelocity({0, 0.1, 0}, {1, 0, 0}, 3.0);
  std::vector<PolynomialSegment> pieces = up.segments();
  pieces.insert(pieces.end(), across.segments().begin(), across.segments().end());
  const MinSnapTrajectory hook(pieces);
  CHECK(firstHeading(hook, 0.05, 0.01).value() == Approx(M_PI / 2));
  CHECK(std::abs(firstHeading(hook, 0.05, 2.0).value() - std::atan2(0.1, 1.0)) < 1e-6);
  CHECK_THROWS_AS(firstHeading(hook, 0.1, 0.0), Error);
  CHECK_THROWS_AS(firstHeading(hook, 0.0, 0.02), Error);
}

TEST_CASE("turnOnSpot turns a full circle in place within the yaw limits") {
  DynamicLimits limits;  // 1.05 rad/s, 1.05 rad/s²
  const Eigen::Vector3d p(1.0, 2.0, 1.2);
  const MinSnapTrajectory scan = turnOnSpot(p, 0.3, 2.0 * M_PI, limits);
  CHECK(scan.duration() == Approx(2.0 * M_PI / 1.05 + 1.0).margin(1e-9));
  double turned = 0.0, prev = scan.yaw(0.0);
  for (double t = 0.0; t <= scan.duration(); t += 0.05) {
    CHECK((scan.position(t) - p).norm() < 1e-12);
    turned += wrapAngle(scan.yaw(t) - prev);
    prev = scan.yaw(t);
  }
  turned += wrapAngle(scan.yaw(scan.duration()) - prev);
  // All the way round, one way, not back and forth.
  CHECK(turned == Approx(2.0 * M_PI).margin(1e-3));
  CHECK(scan.yawProfile()->maxRate() <= 1.05 + 1e-6);
  CHECK(scan.yawProfile()->maxAcceleration() <= 1.05 + 1e-6);
  CHECK(turnOnSpot(p, 0.0, -0.5, limits).yaw(10.0) == Approx(-0.5).margin(1e-6));
  CHECK_THROWS_AS(turnOnSpot(p, 0.0, std::nan(""), limits), Error);
}

TEST_CASE("The take-off assumption is a flat cylinder: beside the body, not above it") {
  VolumetricMapConfig mc = mapConfig(5.0);
  mc.collision_radius = 0.01;
  const VolumetricMap map(mc);  // nothing observed
  PlanningConfig pc;
  pc.vehicle_radius = 0.01;  // with the map's radius: a sphere of one voxel centre, isSafe looks up that voxel
  CommittedSafetyConfig sc;  // 0.5 m radius, 0.35 m half height
  CommittedSafety rule(map, pc, sc);
  const Eigen::Vector3d start(0.05, 0.05, 1.05);  // a voxel centre
  rule.markTakeOff(start);
  const auto known = [&](double dx, double dy, double dz) {
    return rule.isSafe(start + Eigen::Vector3d(dx, dy, dz), {});
  };
  CHECK(known(0.0, 0.0, 0.0));
  CHECK(known(0.5, 0.0, 0.0));
  CHECK(known(0.3, -0.4, 0.3));
  CHECK(known(0.0, 0.0, -0.3));
  CHECK_FALSE(known(0.6, 0.0, 0.0));
  CHECK_FALSE(known(0.4, 0.4, 0.0));  // 0.57 m away horizontally
  CHECK_FALSE(known(0.0, 0.0, 0.4));  // above the body: a climb is never assumed clear
  CHECK_FALSE(known(0.0, 0.0, -0.4));
  // Analytic count: voxel columns within 0.5 m (81 centres on a 0.1 m grid), 7 voxels high (±0.3).
  CHECK(rule.sweptVoxelCount() == 81u * 7u);
  sc.initial_free_half_height = -0.1;
  CHECK_THROWS_WITH(CommittedSafety(map, pc, sc), Catch::Contains("initial_free_half_height"));
}

TEST_CASE("The observed sphere is the map's collision sphere: no unknown voxel it could later see occupied") {
  // Vehicle radius 0.25 m, map clearance 0.30 m: a voxel whose centre is 0.33 m away is outside the body
  // sphere (0.25 + res/2) but inside the map's (0.30 + res/2). Left unknown, a verified backup through
  // it would be taken away mid-flight once that voxel is seen occupied.
  VolumetricMapConfig mc = mapConfig(5.0);
  mc.collision_radius = 0.30;
  const VolumetricMap map(mc);
  PlanningConfig pc;
  pc.vehicle_radius = 0.25;
  CommittedSafety rule(map, pc, CommittedSafetyConfig{});
  CHECK(rule.observedRadius() == Approx(0.30));
  const Eigen::Vector3d p(2.05, 0.05, 1.05);  // a voxel centre
  rule.markFree(p, 0.25);                    // what sweeping the body there marks
  std::string problem;
  Eigen::Vector3d unobserved = Eigen::Vector3d::Zero();
  CHECK_FALSE(rule.isSafe(p, {}, -1, &problem, &unobserved));
  CHECK(problem.find("unobserved") != std::string::npos);
  const double d = (unobserved - p).norm();
  CHECK(d > 0.25 + 0.05);
  CHECK(d <= 0.30 + 0.05 + 1e-9);
  rule.markFree(p, 0.30);
  CHECK(rule.isSafe(p, {}));
}

// ---------------------------------------------------------------------------------------------------
// The navigator under the rule, with depth from an analytic hall (floor, ceiling, side walls, end wall).

namespace {

const AxisAlignedBox kHallBounds{Eigen::Vector3d(-3, -1.9, 0.05), Eigen::Vector3d(11, 1.9, 2.55)};
const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> kHallBoxes{
    {{-4, -3, -0.3}, {12, 3, 0.0}},  {{-4, -3, 2.6}, {12, 3, 2.9}},    {{-4, -3, 0}, {12, -2.0, 2.6}},
    {{-4, 2.0, 0}, {12, 3, 2.6}},    {{11.5, -3, 0}, {12, 3, 2.6}},    {{-4, -3, 0}, {-3.5, 3, 2.6}}};

NavigatorConfig safeTestConfig(double max_range) {
  NavigatorConfig c = testConfig(kHallBounds);
  c.safety.enabled = true;
  c.volumetric.max_range = max_range;
  return c;
}

using Boxes = std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>;

// Depth of the hall (and of `extra` boxes in it) from the body pose, every 0.2 s, as a 5 Hz camera
// would give it.
void feedHallDepthWith(Flight& f, const Boxes& extra) {
  if (std::fmod(f.t + 1e-9, 0.2) > f.dt - 1e-6) return;
  const PinholeIntrinsics k = f.nav.detector().intrinsics();
  const Eigen::Isometry3d T =
      TouchActionPlanner::bodyPose(f.state.position, f.state.yaw) * TouchActionConfig::defaultBodyCamera();
  std::vector<float> depth(static_cast<size_t>(k.width * k.height), 0.0f);
  Boxes boxes = kHallBoxes;
  boxes.insert(boxes.end(), extra.begin(), extra.end());
  for (const auto& [lo, hi] : boxes) {
    const std::vector<float> d = boxDepth(k, T, lo, hi, 30.0);
    for (size_t i = 0; i < d.size(); ++i)
      if (d[i] > 0 && (depth[i] == 0 || d[i] < depth[i])) depth[i] = d[i];
  }
  f.nav.addDepth(DepthImageView::fromFloat(depth.data(), k.width, k.height), T);
}

void feedHallDepth(Flight& f) {
  feedHallDepthWith(f, {});
}

std::string lastReasons(const Flight& f, size_t n = 6) {
  std::string out = "at " + detail::concat(f.state.position.transpose()) + ":";
  for (size_t i = f.reasons.size() > n ? f.reasons.size() - n : 0; i < f.reasons.size(); ++i)
    out += "\n  " + f.reasons[i];
  return out;
}

// Flies the hall to `goal` within `limit` [s]: the flight must end at the goal without a last resort.
void requireReached(Flight& f, const Eigen::Vector3d& goal, double limit) {
  f.before_step = feedHallDepth;
  f.nav.setGoal(goal);
  const bool ended = f.runToEnd(limit);
  INFO(lastReasons(f));
  REQUIRE(ended);
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(f.nav.stats().last_resort_stops == 0);
}

}  // namespace

TEST_CASE("Under the rule the navigator reaches a goal through observed space, without a last resort") {
  Navigator nav(testIntrinsics(), safeTestConfig(5.0));
  Flight f(nav, {0.0, 0.0, 1.2});
  requireReached(f, {8.0, 0.0, 1.2}, 90.0);
}

TEST_CASE("Facing away from its goal, the vehicle turns on the spot before it moves") {
  Navigator nav(testIntrinsics(), safeTestConfig(5.0));
  Flight f(nav, {4.0, 0.0, 1.2}, M_PI);
  f.before_step = feedHallDepth;
  nav.setGoal({9.0, 0.0, 1.2});
  bool checked = false;
  f.after_step = [&](Flight& g) {
    if (checked || (g.state.position - Eigen::Vector3d(4.0, 0.0, 1.2)).norm() < 0.05) return;
    checked = true;
    // By the time it has moved 5 cm the camera faces within the heading tolerance of +x.
    CHECK(std::abs(wrapAngle(g.state.yaw)) < nav.config().safety.max_heading_error + 0.05);
  };
  REQUIRE(f.runToEnd(90.0));
  CHECK(checked);
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(nav.stats().turns_first >= 1);
}

TEST_CASE("With a short sensor range the flight still ends at the goal, never beyond what it could stop in") {
  // 1.5 m of range: braking from v_m (1.5 v²/2a_m = 0.75 m) plus the commit horizon (0.3 m) plus the body
  // sphere fits, so the vehicle keeps v_m; at every step it could stop within the range ahead.
  Navigator nav(testIntrinsics(), safeTestConfig(1.5));
  Flight f(nav, {0.0, 0.0, 1.2});
  f.before_step = feedHallDepth;
  nav.setGoal({8.0, 0.0, 1.2});
  const PlanningConfig& pc = nav.config().planning;
  double worst = 0.0;
  f.after_step = [&](Flight& g) {
    const double v = g.state.velocity.norm();
    const double reach = v * (nav.config().collision_check_interval + nav.config().safety.latency) +
                         1.5 * v * v / (2 * pc.limits.max_acceleration) + pc.vehicle_radius;
    worst = std::max(worst, reach);
  };
  const bool ended = f.runToEnd(120.0);
  INFO(lastReasons(f));
  REQUIRE(ended);
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(worst <= 1.5 + 0.1);
  CHECK(nav.stats().last_resort_stops == 0);
}

TEST_CASE("Without depth the vehicle never leaves the space it has swept") {
  Navigator nav(testIntrinsics(), safeTestConfig(5.0));
  Flight f(nav, {0.0, 0.0, 1.2});
  nav.setGoal({8.0, 0.0, 1.2});
  double farthest = 0.0;
  f.after_step = [&](Flight& g) {
    farthest = std::max(farthest, (g.state.position - Eigen::Vector3d(0.0, 0.0, 1.2)).norm());
  };
  f.runUntil([](const Flight&) { return false; }, 10.0);
  // Only the take-off cylinder is known; with the body's radius the centre may move a little inside it.
  CHECK(farthest < nav.config().safety.initial_free_radius - nav.config().planning.vehicle_radius + 0.1);
  CHECK(nav.stats().last_resort_stops == 0);
  bool said = false;
  for (const std::string& r : f.reasons) said = said || r.find("verified backup") != std::string::npos;
  CHECK(said);
}

TEST_CASE("A goal above the camera's view is reached by looking round and back, not by climbing blind") {
  // From (2, 0, 0.7) the goal 1.3 m up and 0.6 m ahead is 65° above the horizon, beyond the camera's
  // vertical half field of view: the climb's space is unobserved until the vehicle has backed off.
  Navigator nav(testIntrinsics(), safeTestConfig(5.0));
  Flight f(nav, {2.0, 0.0, 0.7});
  requireReached(f, {2.6, 0.0, 2.0}, 120.0);
  CHECK(nav.stats().look_arounds >= 1);
  CHECK(nav.stats().look_backs >= 1);
}

TEST_CASE("From rest the vehicle looks at a column above the camera's view before it climbs into it") {
  // The goal 0.45 m up and 0.3 m ahead: the voxels its sphere needs above the take-off cylinder are
  // 50-70 deg above the camera's horizon from every point of the climb, so following a climb toward
  // them never observes them. The rule refuses such a plan from rest (counted) and the vehicle looks
  // before it has risen toward the goal; then it gets there.
  Navigator nav(testIntrinsics(), safeTestConfig(5.0));
  Flight f(nav, {2.0, 0.0, 1.2});
  f.before_step = feedHallDepth;
  nav.setGoal({2.3, 0.0, 1.65});
  const auto looked = [](const Flight& g) {
    return std::any_of(g.reasons.begin(), g.reasons.end(), [](const std::string& r) {
      return r.find("to look at the unobserved space") != std::string::npos ||
             r.find("turning a full circle") != std::string::npos;
    });
  };
  double rise = 0.0;
  f.after_step = [&](Flight& g) { rise = std::max(rise, g.state.position.z() - 1.2); };
  const bool first_look = f.runUntil(looked, 20.0);
  INFO(lastReasons(f));
  REQUIRE(first_look);
  REQUIRE(rise < 0.05);
  REQUIRE(nav.stats().blind_entries >= 1);
  CHECK(std::any_of(f.reasons.begin(), f.reasons.end(), [](const std::string& r) {
    return r.find("outside the camera's view on the way") != std::string::npos;
  }));
  f.after_step = nullptr;
  REQUIRE(f.runToEnd(120.0));
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(nav.stats().last_resort_stops == 0);
}

TEST_CASE("The navigator counts the detector's rejections by reason") {
  // A wall 3 m ahead; a glass instance over the image centre whose frame ring has no depth: rejected for
  // too few boundary points when confident, for low confidence below τ_s. Its depth is still inserted.
  const PinholeIntrinsics k = testIntrinsics();
  auto [frame, g] = ringlessGlass();
  const Eigen::Isometry3d T = *frame.T_world_camera;
  const auto rejected = [](const Navigator& nav, DetectionRejection r) {
    return nav.stats().rejected_detections[static_cast<size_t>(r)];
  };
  Navigator nav(k, safeTestConfig(5.0));
  nav.addFrame(frame, {g});
  CHECK(rejected(nav, DetectionRejection::TooFewBoundaryPoints) == 1);
  g.confidence = 0.5;
  nav.addFrame(frame, {g});
  CHECK(rejected(nav, DetectionRejection::LowConfidence) == 1);
  CHECK(nav.surfaces().surfaces().empty());
  CHECK(nav.volumetricMap().state(T * Eigen::Vector3d(0.0, 0.0, 1.5)) == VoxelState::Free);
}

TEST_CASE("The take-off cylinder covers the observed sphere plus a voxel vertically") {
  VolumetricMapConfig mc = mapConfig(5.0);
  mc.collision_radius = 0.30;  // the simulator's: the observed sphere reaches 0.35 m
  const VolumetricMap map(mc);
  PlanningConfig pc;
  pc.vehicle_radius = 0.25;
  CommittedSafety rule(map, pc, CommittedSafetyConfig{});
  const Eigen::Vector3d start(0.05, 0.05, 1.05);  // a voxel centre
  rule.markTakeOff(start);
  // At rest at the start, and a voxel's move down or up, are verified: the cylinder reaches 0.40 m.
  CHECK(rule.isSafe(start, {}));
  CHECK(rule.isSafe(start + Eigen::Vector3d(0, 0, -0.05), {}));
  CHECK(rule.isSafe(start + Eigen::Vector3d(0, 0, 0.05), {}));
  CHECK_FALSE(rule.isSafe(start + Eigen::Vector3d(0, 0, 0.25), {}));
  // 81 columns within 0.5 m; centres within 0.40 m vertically: 9 of them (the body's 0.35 m: 7).
  CHECK(rule.sweptVoxelCount() == 81u * 9u);
}

namespace {

// An opening across the hall at x = 4, seen as potential glass, and a camera with `range` of depth that
// stops delivering it once the touch has begun (a dropout). Flies toward x = 8 until the first touch ends.
struct DropoutTouch {
  bool touched = false;
  double farthest = 0.0;  // the largest x the body reached [m]
  NavigatorStats stats;
  std::string reasons;
};

DropoutTouch touchWithDropout(double range, double touch_velocity = 0.2) {
  NavigatorConfig config = safeTestConfig(range);
  config.planning.touch.touch_velocity = touch_velocity;
  Navigator nav(testIntrinsics(), config);
  nav.addDetections({paneAtX(4.0, -1.4, 1.4, 0.1, 2.5)});
  Flight f(nav, {0.0, 0.0, 1.2});
  bool dropped = false;
  f.before_step = [&](Flight& g) {
    dropped = dropped || g.nav.mode() == NavigatorMode::Touching;
    if (!dropped) feedHallDepth(g);
  };
  DropoutTouch out;
  f.after_step = [&](Flight& g) { out.farthest = std::max(out.farthest, g.state.position.x()); };
  nav.setGoal({8.0, 0.0, 1.2});
  out.touched = f.runUntil([](const Flight& g) { return !g.nav.stats().touches.empty(); }, 120.0);
  out.stats = nav.stats();
  out.reasons = lastReasons(f, 12);
  return out;
}

}  // namespace

TEST_CASE("A touch segment is stopped where it would enter space the camera has not seen") {
  // With 1.5 m of range: the touch segment runs δ_e = 1 m past the plane, into space nobody has seen.
  // Past the plane it may go only as far as it could stop in observed space; past the plane without
  // contact the opening is invalidated there.
  const DropoutTouch r = touchWithDropout(1.5);
  INFO(r.reasons);
  REQUIRE(r.touched);
  CHECK(r.stats.touches[0].outcome == TouchOutcome::Invalidated);
  CHECK(r.stats.touch_safety_stops == 1);
  // Stopped just past the plane, where its sphere still lies in the space seen from the ready pose
  // (x = 3, 1.5 m of range), not at the segment's end at x = 5; the stop itself verified (no last resort).
  CHECK(r.farthest > 4.0);
  CHECK(r.farthest < 4.4);
  CHECK(r.stats.last_resort_stops == 0);
}

TEST_CASE("A touch stopped by what lies past the target's plane invalidates it, even before the body is past") {
  // As above, with less range: the space seen from the ready pose (x = 3) ends near the opening's plane
  // (x = 4), so the rule fails on the committed piece or the backup a few centimetres ahead, past the
  // plane, while the body may still be short of it. The modules' tips (0.35 m ahead of the body) have
  // crossed the plane without contact by then: the opening is invalidated, not aborted. (With 1.0-1.1 m
  // of range the failure lies short of the plane and the touch is aborted, as it should be.)
  int short_of_plane = 0;
  for (const double range : {1.15, 1.2, 1.25, 1.5}) {
    const DropoutTouch r = touchWithDropout(range);
    INFO("range " << range << " m, farthest x = " << r.farthest << "; " << r.reasons);
    REQUIRE(r.touched);
    CHECK(r.stats.touches[0].outcome == TouchOutcome::Invalidated);
    CHECK(r.stats.last_resort_stops == 0);
    CHECK(r.farthest < 4.4);
    if (r.farthest < 4.0) ++short_of_plane;
  }
  CHECK(short_of_plane >= 1);  // the case this test is for: invalidated with the body short of the plane
}

TEST_CASE("A fast touch stopped by what lies past the plane is invalidated only once the modules' tips are past it") {
  // At v_touch = 1 m/s the braking candidates reach far ahead of the modules' tips (0.35 m ahead of the
  // body): a failure past the plane alone does not show that the tips found nothing there. Here every
  // touch stops with the body about 0.6-0.8 m short of the plane, so every one must end aborted.
  const double tip_lead = ContactGeometryConfig{}.tips.front().x();
  for (const double range : {1.15, 1.25, 1.5}) {
    const DropoutTouch r = touchWithDropout(range, 1.0);
    INFO("range " << range << " m, farthest x = " << r.farthest << "; " << r.reasons);
    REQUIRE(r.touched);
    CHECK(r.stats.last_resort_stops == 0);
    CHECK(r.farthest + tip_lead < 4.0);
    CHECK(r.stats.touches[0].outcome == TouchOutcome::Aborted);
  }
}

TEST_CASE("A pane seen too few times to touch is avoided and kept clear of") {
  // A real pane may be seen once before its masks are rejected (too close to show its frame): l-corner
  // soak seed 5106 flew into one at 0.15 m/s. It stands across most of the hall at x = 4, with room on
  // the +y side.
  NavigatorConfig config = safeTestConfig(5.0);
  config.min_observations = 2;
  Navigator nav(testIntrinsics(), config);
  Flight f(nav, {0.0, 0.0, 1.2});
  const GlassSurface pane = paneAtX(4.0, -1.9, 0.3, 0.3, 2.2);
  f.glass = {pane};
  nav.addDetections({pane});
  REQUIRE(nav.surfaces().surface(0).observations == 1);
  requireReached(f, {8.0, 0.0, 1.2}, 90.0);
  CHECK(nav.stats().touches_started == 0);  // not acted on: avoided
  CHECK(f.min_glass_distance >= config.planning.vehicle_radius + config.safety.surface_margin - 0.02);
}

TEST_CASE("A pane seen too few times to touch is touched when it closes the only way") {
  // Enclosure soak seeds 5026 and 5162 (smart): the openings of an enclosure seen once each, every other
  // pane confirmed; avoided as sightings they closed every way in, and the goal was given up at rest in
  // front of them. Here an opening seen once spans the whole hall at x = 4.
  NavigatorConfig config = safeTestConfig(5.0);
  config.min_observations = 2;
  Navigator nav(testIntrinsics(), config);
  Flight f(nav, {0.0, 0.0, 1.2});
  nav.addDetections({paneAtX(4.0, -1.9, 1.9, 0.05, 2.55)});  // an opening: no f.glass
  REQUIRE(nav.surfaces().surface(0).observations == 1);
  requireReached(f, {8.0, 0.0, 1.2}, 120.0);
  CHECK(nav.stats().sightings_acted_on == 1);
  REQUIRE(nav.stats().touches.size() == 1);
  CHECK(nav.stats().touches[0].outcome == TouchOutcome::Invalidated);
}

TEST_CASE(
    "An opening whose aim point lies within the body's radius of a post on its plane is not flown through") {
  // Enclosure soak seed 1056 (smart): a partial polygon of an opening had its centroid 0.23 m from the
  // pane's end post; the touch passed the plane and the body met the post, which the touch segment's
  // check left out because it stands on the target's plane. Only what stands in front of the tips is
  // theirs to meet; a post beside them, the body meets when the surface is open.
  NavigatorConfig config = safeTestConfig(5.0);
  Navigator nav(testIntrinsics(), config);
  // The polygon ends at the post, its centroid (y = -0.065) 0.185 m from it: an opening (no f.glass).
  const Eigen::Vector3d post_lo(3.95, 0.12, 0.0), post_hi(4.05, 0.22, 2.6);
  nav.addDetections({paneAtX(4.0, -0.25, 0.12, 0.6, 1.8)});
  Flight f(nav, {0.0, 0.0, 1.2});
  double nearest = 1e9;  // closest approach of the body's centre to the post [m]
  f.before_step = [&](Flight& g) { feedHallDepthWith(g, {{post_lo, post_hi}}); };
  f.after_step = [&](Flight& g) {
    const Eigen::Vector3d q = g.state.position.cwiseMax(post_lo).cwiseMin(post_hi);
    nearest = std::min(nearest, (g.state.position - q).norm());
  };
  nav.setGoal({8.0, 0.0, 1.2});
  const bool ended = f.runToEnd(120.0);
  INFO(lastReasons(f, 12) << "\nnearest approach to the post " << nearest << " m");
  REQUIRE(ended);
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(nearest >= config.planning.vehicle_radius);
  CHECK(nav.stats().last_resort_stops == 0);
}

TEST_CASE("A touch is not stopped by a second surface of the same pane") {
  // Enclosure soak seed 1056 (smart, once the post above was kept clear of): a pane seen in parts
  // farther apart than τ_c became two potential surfaces that grew over each other. Each touch of one
  // stopped short of the plane because the other stood within the surface clearance of its backup,
  // and the vehicle touched them in turn until its time ran out. The other is the same pane (the
  // duplicate test a touch's outcome is copied by): the tips meet their common plane first.
  NavigatorConfig config = safeTestConfig(5.0);
  Navigator nav(testIntrinsics(), config);
  nav.addDetections({paneAtX(4.0, -1.9, 0.0, 0.3, 2.2)});  // part A, centroid y = -0.95
  nav.addDetections({paneAtX(4.0, -0.9, 1.9, 0.3, 2.2)});  // part B, 1.45 m from A: a second surface
  // A grows over B: each one's centroid now lies ≥ 0.45 m inside the other, so a touch of either passes
  // the plane inside the other's polygon.
  nav.addDetections({paneAtX(4.0, -1.9, 1.0, 0.3, 2.2)});
  REQUIRE(nav.surfaces().size() == 2);
  REQUIRE(nav.surfaces().lyingOn(0) == std::vector<int>{1});
  Flight f(nav, {0.0, 0.0, 1.2});  // an opening: no glass
  requireReached(f, {8.0, 0.0, 1.2}, 120.0);
  REQUIRE(!nav.stats().touches.empty());
  CHECK(nav.stats().touches.back().outcome == TouchOutcome::Invalidated);
  int aborted = 0;
  for (const auto& t : nav.stats().touches) aborted += t.outcome == TouchOutcome::Aborted;
  CHECK(aborted == 0);
  CHECK(nav.surfaces().surface(0).state == SurfaceState::Invalidated);
  CHECK(nav.surfaces().surface(1).state == SurfaceState::Invalidated);
}

TEST_CASE("With the modules' tips the rule keeps them off glass the body passes, at the trajectory's yaw") {
  // A pane beside the path, 0.34 m from the body's centre: the body sphere (0.25 m + 0.05 m) clears it,
  // the tips (0.35 m ahead) would rub along it if the body faced it (a protocol flight, enclosure 7008).
  const VolumetricMap map = observedMap(std::nullopt, 5.0);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  for (double x = 0.0; x <= 2.0; x += 0.1) rule.markSwept({x, 0.0, kOrigin.z()});
  GlassSurface pane =
      makePane({{-1.0, 0.34, 1.0}, {3.0, 0.34, 1.0}, {3.0, 0.34, 2.0}, {-1.0, 0.34, 2.0}}, 0.9);
  pane.id = 4;
  // Along x at 0.3 m/s while the yaw turns toward the pane by π/8 every 0.1 s (or holds `yaw`).
  const auto along = [](double yaw, bool turning) {
    MinSnapTrajectory t =
        MinSnapTrajectory::constantVelocity({0.0, 0.0, kOrigin.z()}, Eigen::Vector3d(0.3, 0, 0), 4.0);
    std::vector<double> samples(41, yaw);
    for (size_t k = 0; turning && k < samples.size(); ++k) samples[k] = std::min(M_PI / 2, k * M_PI / 8);
    t.setYaw(YawProfile(0.1, samples));
    return t;
  };
  CHECK(rule.check(along(0.0, true), 0.0, 0.3, {pane}).safe);  // no tips set: the body alone
  rule.setTips(ContactGeometryConfig{}.tips);
  const BackupVerdict turning = rule.check(along(0.0, true), 0.0, 0.3, {pane});
  CHECK_FALSE(turning.safe);
  CHECK_THAT(turning.problem, Catch::Contains("tip") && Catch::Contains("surface 4"));
  CHECK(rule.check(along(0.0, false), 0.0, 0.3, {pane}).safe);    // facing the way it flies
  CHECK(rule.check(along(0.0, true), 0.0, 0.3, {pane}, 4).safe);  // the touch target is exempt
  // Braking toward a pane 0.42 m away: the body stops clear of it, tips facing it would not.
  GlassSurface ahead =
      makePane({{-1.0, 0.42, 1.0}, {3.0, 0.42, 1.0}, {3.0, 0.42, 2.0}, {-1.0, 0.42, 2.0}}, 0.9);
  ahead.id = 6;
  VehicleState s;
  s.position = {1.0, 0.0, kOrigin.z()};
  s.velocity = {0.0, 0.3, 0.0};
  s.yaw = 0.0;
  const StopPlan clear = rule.safeStop(s, {ahead});
  INFO(clear.message);
  CHECK(clear.verified_free);
  s.yaw = M_PI / 2;
  CHECK_FALSE(rule.safeStop(s, {ahead}).verified_free);
  // A start with the tips nearer already (after a touch): they may stay, or leave, never come nearer.
  // The tips 0.03 m from it (inside the margin), the body 0.38 m.
  GlassSurface near =
      makePane({{-1.0, 0.38, 1.0}, {3.0, 0.38, 1.0}, {3.0, 0.38, 2.0}, {-1.0, 0.38, 2.0}}, 0.9);
  near.id = 5;
  const auto flight = [](const Eigen::Vector3d& velocity, double yaw0, double yaw_step) {
    MinSnapTrajectory t = MinSnapTrajectory::constantVelocity({1.0, 0.0, kOrigin.z()}, velocity, 2.0);
    std::vector<double> samples(21);
    for (size_t k = 0; k < samples.size(); ++k) samples[k] = yaw0 + yaw_step * std::min<double>(k, 4);
    t.setYaw(YawProfile(0.1, samples));
    return t;
  };
  CHECK(rule.check(flight({0.3, 0, 0}, M_PI / 2, 0.0), 0.0, 0.3, {near}).safe);     // stays beside it
  CHECK(rule.check(flight({0.3, -0.3, 0}, M_PI / 2, 0.0), 0.0, 0.3, {near}).safe);  // leaves it
  CHECK_FALSE(rule.check(flight({0.3, 0, 0}, 3 * M_PI / 8, M_PI / 32), 0.0, 0.3, {near}).safe);  // turns in
  // At the touch speed the modules may meet glass (what they are made for): no tip check.
  CHECK(rule.check(flight({0.15, 0, 0}, 3 * M_PI / 8, M_PI / 32), 0.0, 0.3, {near}).safe);
  CHECK_THROWS_WITH(rule.setTips({Eigen::Vector3d(0.35, std::nan(""), 0.0)}), Catch::Contains("tip"));
}

TEST_CASE("Past a pane it has confirmed the vehicle plans the rule's clearance from it and does not stall") {
  // Held-out enclosure seed 5036 (paper): after a touch confirmed a pane, each plan to the goal ran
  // along it a voxel inflation from its glass layer, nearer to its polygon than the rule's surface
  // clearance; no plan had a verified backup, and the vehicle stopped, backed off 0.15 m and tried
  // again beside the pane until its time ran out. Here the pane stands across most of the hall at x = 4,
  // the way round on the +y side past its edge: planned off the glass layer alone, the path hugs the
  // edge and its backups reach the space behind the pane that depth (bounded by the glass) has not
  // observed, 5 decisions without a verified plan.
  NavigatorConfig config = safeTestConfig(5.0);
  Navigator nav(testIntrinsics(), config);
  const GlassSurface pane = paneAtX(4.0, -1.9, 0.3, 0.3, 2.2);
  nav.addDetections({pane});
  nav.addDetections({pane});
  Flight f(nav, {0.0, 0.0, 1.2});
  f.glass = {pane};
  requireReached(f, {8.0, 0.0, 1.2}, 120.0);
  REQUIRE(!nav.stats().touches.empty());
  CHECK(nav.stats().touches.front().outcome == TouchOutcome::Confirmed);
  int unverified = 0;  // decisions that found no plan with a verified backup
  for (const std::string& r : f.reasons)
    unverified += r.find("no plan with a verified backup") != std::string::npos;
  INFO(lastReasons(f, 12));
  CHECK(unverified == 0);
  CHECK(f.min_glass_distance >= config.planning.vehicle_radius + config.safety.surface_margin - 0.02);
}

TEST_CASE("With the modules' tips the rule keeps them off mapped obstacles the body passes") {
  // Held-out enclosure seed 5010 (paper): flying on sideways past a corner post, the body 0.08 m clear of
  // it, a module's tip (0.35 m ahead of the body) struck the post at 0.74 m/s. Here a post stands at
  // x = 1.05, y = 0.45 (voxel centres), the body flies along x at y = 0.05: 0.40 m from it, clear.
  VolumetricMap map = observedMap(std::nullopt, 5.0);
  std::vector<Eigen::Vector3d> post;
  for (double z = 1.02; z <= 1.99; z += 0.05) post.push_back({1.02, 0.42, z});
  map.insertPointCloud(post, kOrigin);
  REQUIRE(map.state({1.05, 0.45, 1.55}) == VoxelState::Occupied);
  CommittedSafety rule(map, PlanningConfig{}, CommittedSafetyConfig{});
  for (double x = 0.0; x <= 2.0; x += 0.1) rule.markSwept({x, 0.05, kOrigin.z()});
  const auto along = [](double yaw, double speed) {
    const double duration = 1.6 / speed;
    MinSnapTrajectory t =
        MinSnapTrajectory::constantVelocity({0.0, 0.05, kOrigin.z()}, Eigen::Vector3d(speed, 0, 0), duration);
    t.setYaw(YawProfile::constant(yaw, duration));
    return t;
  };
  const auto whole = [](const MinSnapTrajectory& t) { return t.duration(); };
  const MinSnapTrajectory sideways = along(M_PI / 2, 0.3);  // facing the post's side of the path
  CHECK(rule.check(sideways, 0.0, whole(sideways), {}).safe);  // no tips set: the body alone
  rule.setTips(ContactGeometryConfig{}.tips);
  const BackupVerdict strike = rule.check(sideways, 0.0, whole(sideways), {});
  CHECK_FALSE(strike.safe);
  CHECK_THAT(strike.problem, Catch::Contains("tip") && Catch::Contains("mapped obstacle"));
  CHECK(strike.where.x() == Approx(1.05).margin(0.2));
  const MinSnapTrajectory ahead = along(0.0, 0.3);  // facing the way it flies: tips 0.3 m off the post
  CHECK(rule.check(ahead, 0.0, whole(ahead), {}).safe);
  const MinSnapTrajectory slow = along(M_PI / 2, 0.15);  // at the touch speed the modules may touch
  CHECK(rule.check(slow, 0.0, whole(slow), {}).safe);
  // Braking toward the post with the tips facing it, from 0.5 m/s (over 0.19 m): the body stops 0.36 m
  // from the post's voxel centres, clear; a tip, 0.21 m from them at the start, would not.
  VehicleState s;
  s.position = {0.95, -0.1, kOrigin.z()};
  s.velocity = {0.0, 0.5, 0.0};
  s.yaw = 0.0;
  const StopPlan clear = rule.safeStop(s, {});
  INFO(clear.message);
  CHECK(clear.verified_free);
  s.yaw = M_PI / 2;
  CHECK_FALSE(rule.safeStop(s, {}).verified_free);
  // 0 turns the test off.
  CommittedSafetyConfig off;
  off.tip_obstacle_clearance = 0.0;
  CommittedSafety without(map, PlanningConfig{}, off);
  for (double x = 0.0; x <= 2.0; x += 0.1) without.markSwept({x, 0.05, kOrigin.z()});
  without.setTips(ContactGeometryConfig{}.tips);
  CHECK(without.check(sideways, 0.0, whole(sideways), {}).safe);
  off.tip_obstacle_clearance = -0.1;
  CHECK_THROWS_WITH(CommittedSafety(map, PlanningConfig{}, off), Catch::Contains("tip_obstacle_clearance"));
}
