// The navigation module's parts: SurfaceObstacles, planStop/holdTrajectory, configuration, names, and
// a whole RGB-D frame through addFrame.
#include "glassnav/navigation/stop.hpp"
#include "nav_fixtures.hpp"
#include "validation.hpp"

#include <catch2/catch.hpp>

#include <utility>

#include <opencv2/core.hpp>

#include <cmath>
#include <random>

using namespace glassnav;
using namespace glassnav::test;

TEST_CASE("distanceToSurfacePolygon is the 3D distance to the polygon") {
  const GlassSurface pane = paneAtX(3.0, -1.0, 1.0, 0.0, 2.0);
  CHECK(distanceToSurfacePolygon(pane.frame, pane.polygon, {3.0, 0.0, 1.0}) == Approx(0.0).margin(1e-12));
  CHECK(distanceToSurfacePolygon(pane.frame, pane.polygon, {2.5, 0.0, 1.0}) == Approx(0.5));
  CHECK(distanceToSurfacePolygon(pane.frame, pane.polygon, {3.0, 1.3, 1.0}) == Approx(0.3));
  CHECK(distanceToSurfacePolygon(pane.frame, pane.polygon, {2.7, 1.4, 2.0}) == Approx(0.5));
  // Seeded sweep: matches the distance to a dense sampling of the rectangle.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(3 + u(rng), u(rng), 1 + u(rng));
    const Eigen::Vector3d q(3.0, std::clamp(p.y(), -1.0, 1.0), std::clamp(p.z(), 0.0, 2.0));
    CHECK(distanceToSurfacePolygon(pane.frame, pane.polygon, p) == Approx((p - q).norm()).margin(1e-9));
  }
}

TEST_CASE("SurfaceObstacles blocks within the clearance of its surfaces, on top of the base") {
  BoxWorld base(AxisAlignedBox{Eigen::Vector3d(-5, -5, -5), Eigen::Vector3d(5, 5, 5)}, 0.25);
  base.addBox({-4, -4, -4}, {-3, -3, -3});
  SurfaceObstacles obstacles(base, 0.3);
  GlassSurface pane = paneAtX(0.0, -1.0, 1.0, -1.0, 1.0);
  pane.id = 4;
  CHECK(obstacles.isFree({0, 0, 0}));
  obstacles.add(pane);
  CHECK(obstacles.size() == 1);
  CHECK(obstacles.ids() == std::vector<int>{4});
  CHECK(obstacles.containsId(4));
  CHECK_FALSE(obstacles.containsId(3));
  CHECK_FALSE(obstacles.isFree({0.29, 0, 0}));
  CHECK(obstacles.isFree({0.31, 0, 0}));
  CHECK_FALSE(obstacles.isFree({0, 1.29, 0}));
  CHECK(obstacles.isFree({0, 1.31, 0}));
  CHECK_FALSE(obstacles.isFree({-3.5, -3.5, -3.5}));  // the base's box
  CHECK_FALSE(obstacles.isFree({6, 0, 0}));           // the base's bounds
  CHECK(obstacles.surfaceDistance({2, 0, 0}) == Approx(2.0));
  obstacles.clear();
  CHECK(obstacles.isFree({0, 0, 0}));
  CHECK(std::isinf(obstacles.surfaceDistance({0, 0, 0})));

  obstacles.setBoundsMargin(0.5);
  CHECK(obstacles.bounds().min.x() == Approx(-4.5));
  CHECK(obstacles.bounds().max.z() == Approx(4.5));
  CHECK(obstacles.isFree({4.8, 0, 0}));  // still free: only the planner's region shrinks
  CHECK_THROWS_WITH(obstacles.setBoundsMargin(-1),
                    "SurfaceObstacles bounds margin must be finite and >= 0 m (got -1)");
  CHECK_THROWS_WITH(SurfaceObstacles(base, -0.1),
                    "SurfaceObstacles clearance must be finite and >= 0 m (got -0.1)");
  GlassSurface degenerate = pane;
  degenerate.polygon.resize(2);
  CHECK_THROWS_WITH(obstacles.add(degenerate), Catch::Contains("degenerate polygon"));
}

TEST_CASE("SurfaceObstacles: a segment it calls free is free at every point") {
  BoxWorld base(AxisAlignedBox{Eigen::Vector3d(-5, -5, -5), Eigen::Vector3d(5, 5, 5)}, 0.0);
  SurfaceObstacles obstacles(base, 0.3);
  GlassSurface pane = paneAtX(0.0, -1.0, 1.0, -1.0, 1.0);
  pane.id = 1;
  obstacles.add(pane);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int free = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    if (!obstacles.isSegmentFree(a, b, 0.05)) continue;
    ++free;
    const int n = static_cast<int>(std::ceil((b - a).norm() / 1e-3));
    for (int i = 0; i <= n; ++i) REQUIRE(obstacles.isFree(a + (b - a) * (static_cast<double>(i) / n)));
  }
  CHECK(free > 30);
  // Grazing by less than the sample spacing still counts as blocked.
  CHECK_FALSE(obstacles.isSegmentFree({0.31, -1.5, 0}, {0.31, 1.5, 0}, 0.05));
  CHECK(obstacles.isSegmentFree({0.36, -1.5, 0}, {0.36, 1.5, 0}, 0.05));
}

TEST_CASE("planStop: holds at rest, brakes to rest within the limits when moving") {
  PlanningConfig config;
  VehicleState s;
  s.position = {1, 2, 1};
  s.yaw = 0.5;
  StopPlan hold = planStop(s, config, nullptr);
  CHECK(hold.trajectory.velocity(0.3).norm() == 0.0);
  CHECK((hold.trajectory.position(10.0) - s.position).norm() < 1e-12);
  CHECK(hold.trajectory.yaw(2.0) == Approx(0.5));
  CHECK(hold.verified_free);

  for (const double speed : {0.3, 0.7, 1.0, 1.2}) {
    CAPTURE(speed);
    s.velocity = Eigen::Vector3d(speed, speed, 0).normalized() * speed;
    const StopPlan stop = planStop(s, config, nullptr);
    const auto& t = stop.trajectory;
    CHECK(stop.within_limits);
    CHECK(t.velocity(t.duration()).norm() < 1e-6);
    CHECK((t.position(t.duration()) - stop.stop_position).norm() < 1e-9);
    CHECK(t.maxAcceleration() <= config.limits.max_acceleration * 1.001);
    CHECK(t.maxVelocity() <= std::max(speed, config.limits.max_velocity) * 1.001);  // continuous at the start
    // Along the direction of travel, no shorter than physics allows at a_m.
    const Eigen::Vector3d d = stop.stop_position - s.position;
    const double v = std::min(speed, config.limits.max_velocity);
    CHECK(d.normalized().dot(s.velocity.normalized()) == Approx(1.0));
    CHECK(d.norm() >= v * v / (2 * config.limits.max_acceleration));
  }
  // A wall right ahead: the braking path is reported as not verified.
  BoxWorld world(AxisAlignedBox{}, 0.25);
  world.addBox({1.5, -5, -5}, {2, 5, 5});
  s.velocity = {1, 0, 0};
  s.position = {0.6, 0, 0};
  CHECK_FALSE(planStop(s, config, &world).verified_free);
  s.position = {-2.0, 0, 0};
  CHECK(planStop(s, config, &world).verified_free);
  CHECK_THROWS_WITH(holdTrajectory(s.position, 0.0, 0.0), Catch::Contains("duration"));
}

TEST_CASE("planVeeringStop: brakes turned off the direction of travel when straight on is blocked") {
  PlanningConfig config;
  VehicleState s;
  s.position = {0.6, 0, 1};
  s.velocity = {0.5, 0.1, 0};  // along a wall, drifting toward it (the case of a pane found late)
  // The wall's clearance begins at y = 0.03: braking straight on drifts past it.
  BoxWorld world(AxisAlignedBox{}, 0.25);
  world.addBox({-5, 0.28, -5}, {5, 5, 5});
  const StopPlan straight = planStop(s, config, &world);
  REQUIRE_FALSE(straight.verified_free);
  const std::vector<double> angles{0.35, 0.7, 1.05};
  const std::optional<StopPlan> veer = planVeeringStop(s, config, world, angles);
  REQUIRE(veer);
  CHECK(veer->verified_free);
  CHECK(veer->within_limits);
  const auto& t = veer->trajectory;
  CHECK(t.velocity(t.duration()).norm() < 1e-6);
  CHECK((t.position(t.duration()) - veer->stop_position).norm() < 1e-9);
  CHECK(t.maxAcceleration() <= config.limits.max_acceleration * 1.001);
  for (double tau = 0; tau <= t.duration(); tau += 0.01) REQUIRE(world.isFree(t.position(tau)));
  const Eigen::Vector3d d = (veer->stop_position - s.position).normalized();
  const double off = std::acos(d.dot(s.velocity.normalized()));
  CHECK(off == Approx(0.35).margin(1e-9));                   // the first angle that is free ...
  CHECK(veer->stop_position.y() < straight.stop_position.y());  // ... turned away from the wall
  CHECK(std::abs(d.z()) < 1e-12);                             // about the world z axis only
  CHECK(veer->message.find("veering") != std::string::npos);
  // No angles, straight up (turning about z changes nothing), or at rest: nothing.
  CHECK_FALSE(planVeeringStop(s, config, world, {}));
  VehicleState up = s;
  up.velocity = {0, 0, 0.5};
  CHECK_FALSE(planVeeringStop(up, config, world, angles));
  s.velocity.setZero();
  CHECK_FALSE(planVeeringStop(s, config, world, angles));
}

TEST_CASE("NavigatorConfig validation names the field and value") {
  auto message = [](auto mutate) {
    NavigatorConfig c;
    mutate(c);
    try {
      c.validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("valid");
  };
  CHECK(message([](NavigatorConfig&) {}) == "valid");
  CHECK(message([](NavigatorConfig& c) { c.goal_tolerance = -1; }) ==
        "NavigatorConfig.goal_tolerance must be finite and > 0 m (got -1)");
  CHECK(message([](NavigatorConfig& c) { c.collision_check_interval = -0.5; }) ==
        "NavigatorConfig.collision_check_interval must be finite and >= 0 s (got -0.5)");
  CHECK(message([](NavigatorConfig& c) { c.collision_horizon = 0; }) ==
        "NavigatorConfig.collision_horizon must be finite and > 0 s (got 0)");
  CHECK(message([](NavigatorConfig& c) { c.min_observations = 0; }) ==
        "NavigatorConfig.min_observations must be >= 1 (got 0)");
  CHECK(message([](NavigatorConfig& c) { c.hover_retry_interval = 0; }) ==
        "NavigatorConfig.hover_retry_interval must be finite and > 0 s (got 0)");
  CHECK(message([](NavigatorConfig& c) { c.surface_clearance_margin = -0.1; }) ==
        "NavigatorConfig.surface_clearance_margin must be finite and >= 0 m (got -0.1)");
  CHECK(message([](NavigatorConfig& c) { c.bounds_margin = std::nan(""); }) ==
        "NavigatorConfig.bounds_margin must be finite and >= 0 m (got nan)");
  CHECK(message([](NavigatorConfig& c) { c.max_decision_iterations = 0; }) ==
        "NavigatorConfig.max_decision_iterations must be in [1, 100] (got 0)");
  CHECK(message([](NavigatorConfig& c) { c.rest_speed = 0; }) ==
        "NavigatorConfig.rest_speed must be finite and > 0 m/s (got 0)");
  CHECK(message([](NavigatorConfig& c) { c.ready_tolerance = -1; }) ==
        "NavigatorConfig.ready_tolerance must be finite and > 0 m (got -1)");
  // The parts' own validation runs too.
  CHECK(message([](NavigatorConfig& c) { c.planning.touch.touch_velocity = 0; }).find("touch_velocity") !=
        std::string::npos);
  CHECK(message([](NavigatorConfig& c) { c.surfaces.iou_threshold = 2; }).find("iou_threshold") !=
        std::string::npos);
  CHECK(message([](NavigatorConfig& c) { c.contact.tips.clear(); }) != "valid");
  NavigatorConfig bad;
  bad.goal_tolerance = 0;
  CHECK_THROWS_AS(Navigator(testIntrinsics(), bad), Error);
  PinholeIntrinsics k = testIntrinsics();
  k.fx = -1;
  CHECK_THROWS_WITH(Navigator(k, {}), Catch::Contains("PinholeIntrinsics.fx"));
}

TEST_CASE("names of policies, modes and outcomes") {
  for (const TouchPolicy p : {TouchPolicy::Paper, TouchPolicy::Smart, TouchPolicy::NoContact})
    CHECK(touchPolicyFromString(toString(p)) == p);
  CHECK_THROWS_WITH(touchPolicyFromString("clever"),
                    "unknown touch policy 'clever' (expected paper, smart or no-contact)");
  CHECK(std::string(toString(NavigatorMode::Hovering)) == "hovering");
  CHECK(std::string(toString(NavigatorMode::Approaching)) == "approaching");
  CHECK(std::string(toString(TouchOutcome::Aborted)) == "aborted");
  // Each policy's own aim; the navigator keeps the configured one (it is not overwritten).
  CHECK(defaultTouchTarget(TouchPolicy::Paper) == TouchTarget::Centroid);
  CHECK(defaultTouchTarget(TouchPolicy::Smart) == TouchTarget::Crossing);
  CHECK(defaultTouchTarget(TouchPolicy::NoContact) == TouchTarget::Centroid);
  NavigatorConfig c;
  c.policy = TouchPolicy::Paper;
  c.planning.touch.target = TouchTarget::Crossing;
  CHECK(Navigator(testIntrinsics(), c).config().planning.touch.target == TouchTarget::Crossing);
  c.policy = TouchPolicy::Smart;
  c.planning.touch.target = TouchTarget::Centroid;
  CHECK(Navigator(testIntrinsics(), c).config().planning.touch.target == TouchTarget::Centroid);
}

TEST_CASE("inputs are checked") {
  Navigator nav(testIntrinsics(), {});
  CHECK_THROWS_WITH(nav.setGoal(Eigen::Vector3d(std::nan(""), 0, 0)), Catch::Contains("goal must be finite"));
  VehicleState s;
  CHECK_THROWS_WITH(nav.step(std::nan(""), s), Catch::Contains("time must be finite"));
  s.velocity.x() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(nav.step(0.0, s), Catch::Contains("state must be finite"));
  RgbdFrame frame;
  CHECK_THROWS_WITH(nav.addFrame(frame, {}), "Navigator::addFrame: the frame carries no T_world_camera");
}

TEST_CASE("addFrame: depth maps the wall, the detector finds the window in it, the navigator touches it") {
  // A wall at x = 3 seen from (0, 0, 1.2) with a window (y ∈ ±0.8, z ∈ [0.6, 1.8]); through the glass the
  // depth camera sees a wall at x = 7.
  const PinholeIntrinsics k = testIntrinsics();
  const AxisAlignedBox hall{Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(9, 3, 2.4)};
  Navigator nav(k, testConfig(hall));
  RgbdFrame frame;
  frame.T_world_camera = cameraLookingAlongX({0, 0, 1.2});
  frame.depth_scale = 5000.0;
  frame.depth = cv::Mat(k.height, k.width, CV_16UC1);
  cv::Mat mask(k.height, k.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double y = -(u - k.cx) / k.fx * 3.0, z = 1.2 - (v - k.cy) / k.fy * 3.0;
      const bool glass = std::abs(y) < 0.8 && z > 0.6 && z < 1.8;
      mask.at<std::uint8_t>(v, u) = glass ? 255 : 0;
      frame.depth.at<std::uint16_t>(v, u) =
          static_cast<std::uint16_t>((glass ? 7.0 : 3.0) * frame.depth_scale);
    }
  GlassInstance instance;
  instance.mask = mask;
  cv::Rect box;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      if (mask.at<std::uint8_t>(v, u)) box |= cv::Rect(u, v, 1, 1);
  instance.box = box;
  instance.confidence = 0.9;
  instance.label = 1;
  nav.addFrame(frame, {instance});
  CHECK(nav.detector().stats().accepted == 1);
  REQUIRE(nav.surfaces().size() == 1);
  const GlassSurface& s = nav.surfaces().surface(0);
  CHECK(s.centroid.x() == Approx(3.0).margin(0.05));
  CHECK(s.centroid.z() == Approx(1.2).margin(0.1));
  CHECK(std::abs(s.normal.x()) == Approx(1.0).margin(0.01));
  CHECK_FALSE(nav.volumetricMap().isFree({3.0, 1.5, 1.2}));  // the wall
  CHECK(nav.volumetricMap().isFree({3.0, 0.0, 1.2}));        // the window: depth saw through it
  Flight f(nav, {0, 0, 1.2});
  nav.setGoal({6, 0, 1.2});
  f.once();
  INFO(f.command.reason);
  CHECK(f.command.mode == NavigatorMode::Approaching);
  REQUIRE(nav.currentTouch());
  CHECK(nav.currentTouch()->ready_position.x() == Approx(2.0).margin(0.05));
}

namespace {

// The message of NavigatorConfig::validate after `mutate`, or "valid".
template <typename F>
std::string validation(F&& mutate) {
  return glassnav::test::validation<NavigatorConfig>(std::forward<F>(mutate));
}

}  // namespace

TEST_CASE("NavigatorConfig: the shared geometry is checked across fields, naming both") {
  // The map's sphere below the body's: the map would let the body touch what it holds.
  CHECK(
      validation([](NavigatorConfig& c) { c.volumetric.collision_radius = 0.2; }) ==
      "NavigatorConfig.volumetric.collision_radius (0.2) must be >= NavigatorConfig.planning.vehicle_radius "
      "(0.25): a smaller map sphere lets the body touch what the map holds");
  CHECK(validation([](NavigatorConfig& c) { c.planning.vehicle_radius = 0.3; })
            .find("NavigatorConfig.volumetric.collision_radius (0.25) must be >= "
                  "NavigatorConfig.planning.vehicle_radius "
                  "(0.3)") == 0);
  CHECK(validation([](NavigatorConfig& c) { c.volumetric.collision_radius = 0.3; }) == "valid");
  // The resolutions are one value by default (withGeometry) but nothing relies on their being equal: a
  // caller's finer map (NavigatorParts) keeps the surface map's tolerance.
  CHECK(validation([](NavigatorConfig& c) { c.volumetric.resolution = 0.05; }) == "valid");
  CHECK(validation([](NavigatorConfig& c) { c.surfaces.resolution = 0.2; }) == "valid");
  // Modules that do not reach past the body by more than the stop after a contact.
  const std::string short_tips = validation([](NavigatorConfig& c) {
    c.contact.tips = {Eigen::Vector3d(0.28, 0.0, 0.0)};  // 3 cm past the 0.25 m body
  });
  CHECK(short_tips.find(
            "NavigatorConfig.contact_stop_distance (0.05) must be < the contact modules' reach beyond "
            "planning.vehicle_radius (0.03") == 0);
  CHECK(short_tips.find("would carry the body onto the pane") != std::string::npos);
  CHECK(validation([](NavigatorConfig& c) {
          c.contact.tips = {Eigen::Vector3d(0.28, 0.0, 0.0)};
          c.contact_stop_distance = 0.02;
        }) == "valid");
  // The A* lattice may differ from the voxel either way (PathSearchConfig::resolution): no rule.
  CHECK(validation([](NavigatorConfig& c) { c.planning.search.resolution = 0.2; }) == "valid");
  CHECK(validation([](NavigatorConfig& c) { c.planning.search.resolution = 0.05; }) == "valid");
  // The shared block's parts are validated too (motion_tuning under MotionPlannerConfig's names).
  CHECK(validation([](NavigatorConfig& c) {
          c.motion_tuning.state_limit_fraction = 1.5;
        }).find("MotionPlannerConfig.state_limit_fraction") == 0);
}

TEST_CASE("NavigatorConfig::withGeometry writes every copy of the geometry from one VehicleGeometry") {
  VehicleGeometry g;
  g.body_radius = 0.3;
  g.map_clearance = 0.05;
  g.resolution = 0.05;
  const NavigatorConfig base;
  const NavigatorConfig c = base.withGeometry(g);
  CHECK(c.planning.vehicle_radius == 0.3);
  CHECK(c.volumetric.collision_radius == g.collisionRadius());
  CHECK(c.volumetric.collision_radius == Approx(0.35));
  for (const double r : {c.volumetric.resolution, c.planning.search.resolution, c.surfaces.resolution,
                         c.detector.cloud_resolution})
    CHECK(r == 0.05);
  CHECK_NOTHROW(c.validate());
  // Nothing else changes; the defaults are one geometry.
  CHECK(c.goal_tolerance == base.goal_tolerance);
  CHECK(c.planning.limits.max_velocity == base.planning.limits.max_velocity);
  const NavigatorConfig same = base.withGeometry(VehicleGeometry{});
  CHECK(same.planning.vehicle_radius == base.planning.vehicle_radius);
  CHECK(same.volumetric.collision_radius == base.volumetric.collision_radius);
  CHECK(same.surfaces.resolution == base.surfaces.resolution);
  // The simulator's margin gives its 0.30 m map sphere exactly.
  g = VehicleGeometry{};
  g.map_clearance = 0.05;
  CHECK(base.withGeometry(g).volumetric.collision_radius == 0.30);
  // An invalid geometry is refused before anything is written.
  g.map_clearance = -0.1;
  CHECK_THROWS_WITH(base.withGeometry(g),
                    "VehicleGeometry.map_clearance must be finite and >= 0 m (got -0.1)");
  g = VehicleGeometry{};
  g.resolution = 0;
  CHECK_THROWS_WITH(base.withGeometry(g), Catch::StartsWith("VehicleGeometry.resolution"));
}

TEST_CASE("NavigatorConfig: the FlightConfig block reaches the motion planner whole") {
  NavigatorConfig c;
  c.bounds_margin = 0.2;
  c.rest_speed = 0.1;
  c.planning.limits.max_velocity = 2.0;
  c.motion_tuning.state_limit_fraction = 0.9;
  c.motion_tuning.moving_end_scales = {1.0, 2.0};
  const MotionPlannerConfig m = c.motionPlanner();
  CHECK(m.bounds_margin == 0.2);
  CHECK(m.rest_speed == 0.1);
  CHECK(m.planning.limits.max_velocity == 2.0);
  CHECK(m.state_limit_fraction == 0.9);
  CHECK(m.moving_end_scales == std::vector<double>{1.0, 2.0});
  // A FlightConfig taken from the navigator's is the same block.
  FlightConfig flight = c;
  CHECK(flight.motionPlanner().state_limit_fraction == 0.9);
  flight.goal_tolerance = 0;
  CHECK_THROWS_WITH(flight.validate(), "FlightConfig.goal_tolerance must be finite and > 0 m (got 0)");
}

TEST_CASE(
    "planStop flies planning.braking's distances; the tuning constants are validated with their values") {
  PlanningConfig config;
  VehicleState s;
  s.velocity = {1, 0, 0};
  const double braking = 1.0 / (2 * config.limits.max_acceleration);  // v²/(2 a_m) at 1 m/s
  // The defaults: the first distance within the limits, 1.5 or 2 braking distances.
  const StopPlan first = planStop(s, config, nullptr);
  REQUIRE(first.within_limits);
  const double d0 = first.stop_position.x() / braking;
  CHECK((d0 == Approx(1.5) || d0 == Approx(2.0)));
  // Only far stops allowed: the stop lies where the config says.
  config.braking.distance_factors = {5.0, 6.0, 7.0, 8.0};
  const StopPlan far = planStop(s, config, nullptr);
  CHECK(far.within_limits);
  CHECK(far.stop_position.x() / braking == Approx(5.0));
  // Validation names the field and value.
  config.braking.distance_factors = {2.0, 1.5, 3.0, 4.0};
  CHECK_THROWS_WITH(config.validate(),
                    "BrakingConfig.distance_factors must be finite, >= 1 and increasing (got 1.5)");
  config = PlanningConfig{};
  config.braking.duration_stretches[0] = 0.5;
  CHECK_THROWS_WITH(config.validate(), Catch::StartsWith("BrakingConfig.duration_stretches"));
  config = PlanningConfig{};
  config.braking.min_duration = 0;
  CHECK_THROWS_WITH(config.validate(), "BrakingConfig.min_duration must be finite and > 0 s (got 0)");
  CHECK(validation([](NavigatorConfig& c) {
          c.step_out.step_voxels = 3.0;
        }).find("StepOutConfig.step_voxels") == 0);
  CHECK(validation([](NavigatorConfig& c) {
          c.re_approach_within_cells = 0;
        }).find("NavigatorConfig.re_approach_within_cells") == 0);
  CHECK(validation([](NavigatorConfig& c) {
          c.safety.heading_sample_interval = -1;
        }).find("CommittedSafetyConfig.heading_sample_interval") == 0);
}

TEST_CASE("stepOutTarget marches in StepOutConfig's steps, within its reach") {
  VolumetricMapConfig mc;
  mc.collision_radius = 0.35;
  VolumetricMap map(mc);
  // A wall in the voxels at x = 0.45: a vehicle at x = 0.12 is clear of its own 0.25 m sphere (+ res/2)
  // but inside the map's 0.35 m clearance (+ res/2) of the wall's voxel centres.
  std::vector<Eigen::Vector3d> wall;
  for (double y = -1.975; y < 2; y += 0.05)
    for (double z = -1.975; z < 2; z += 0.05) wall.emplace_back(0.45, y, z);
  map.insertGlassPoints(wall);
  const Eigen::Vector3d p(0.12, 0.02, 0.03);
  REQUIRE_FALSE(map.isFree(p));
  for (const double step_voxels : {0.5, 1.5}) {
    CAPTURE(step_voxels);
    StepOutConfig c;
    c.step_voxels = step_voxels;
    const auto out = stepOutTarget(map, map, p, 0.25, c);
    REQUIRE(out);
    CHECK(map.isFree(*out));
    CHECK(out->x() < p.x());  // away from the wall
    const double d = (*out - p).norm();
    CHECK(d <= mc.collision_radius + c.reach_voxels * mc.resolution + 1e-9);
    const double steps = d / (step_voxels * mc.resolution);
    CHECK(steps == Approx(std::round(steps)).margin(1e-9));
  }
  StepOutConfig bad;
  bad.step_voxels = 0;
  CHECK_THROWS_WITH(stepOutTarget(map, map, p, 0.25, bad), Catch::StartsWith("StepOutConfig.step_voxels"));
}

TEST_CASE("planStop refuses a braking config it could not fly (no candidate would be left)") {
  PlanningConfig config;
  config.braking.distance_factors[0] = std::nan("");
  VehicleState s;
  s.velocity = {1, 0, 0};
  CHECK_THROWS_WITH(planStop(s, config, nullptr), Catch::StartsWith("BrakingConfig.distance_factors"));
}
