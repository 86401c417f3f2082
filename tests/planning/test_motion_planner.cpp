// MotionPlanner, the planning path every navigator shares: bounds-margin retries, moving starts and
// ends, the planned stop, and its configuration.
#include "glassnav/planning/motion_planner.hpp"
#include "glassnav/planning/vehicle_geometry.hpp"

#include "glassnav/error.hpp"
#include "planning_helpers.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace glassnav;
using glassnav::test::wallWorld;

namespace {

MotionPlannerConfig motionTestConfig() {
  MotionPlannerConfig c;
  c.planning.search.resolution = 0.2;  // coarser grid keeps the tests quick
  c.planning.search.region_margin = 20;
  return c;
}

void requireFlownFree(const CollisionChecker& world, const MinSnapTrajectory& traj) {
  for (double t = 0; t <= traj.duration(); t += 0.01) {
    INFO("t = " << t);
    REQUIRE(world.isFree(traj.position(t)));
  }
}

double closestApproach(const MinSnapTrajectory& traj, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (double t = 0; t <= traj.duration(); t += 0.001) best = std::min(best, (traj.position(t) - p).norm());
  return best;
}

VehicleState movingAt(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  VehicleState s;
  s.position = p;
  s.velocity = v;
  return s;
}

}  // namespace

TEST_CASE("MotionPlanner: a goal inside the bounds margin is planned without the margin") {
  const BoxWorld world({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 4, 3)});
  const MotionPlannerConfig config = motionTestConfig();
  REQUIRE(config.bounds_margin == Approx(0.1));
  VehicleState start;
  start.position = {1, 2, 1.5};
  const Eigen::Vector3d goal(9.95, 2, 1.5);  // 5 cm from the x bound: outside the bounds shrunk by 0.1 m

  // With the margin alone the planner refuses it.
  BoundsMarginChecker margin(world);
  margin.setMargin(config.bounds_margin);
  Replanner plain(margin, config.planning);
  CHECK(plain.plan(start, goal).status == PlanStatus::OutOfBounds);

  MotionPlanner planner(world, config);
  const ReplanResult r = planner.planTo(start, goal);
  REQUIRE(r.ok());
  CHECK((r.trajectory.position(r.trajectory.duration()) - goal).norm() < 1e-8);
  requireFlownFree(world, r.trajectory);
  // The margin is off again after the plan: the checker offers the whole box.
  CHECK(planner.replanner().checker().bounds().max.x() == 10.0);

  // Without a margin there is nothing to retry: the same goal is simply planned.
  MotionPlannerConfig none = config;
  none.bounds_margin = 0.0;
  MotionPlanner unmargined(world, none);
  CHECK(unmargined.planTo(start, goal).ok());
  // A goal outside the bounds themselves stays OutOfBounds after the retry.
  CHECK(planner.planTo(start, {10.5, 2, 1.5}).status == PlanStatus::OutOfBounds);
}

TEST_CASE("BoundsMarginChecker shrinks the finite bounds only and keeps the base's free space") {
  AxisAlignedBox box;
  box.min = {0, 0, -std::numeric_limits<double>::infinity()};
  box.max = {10, 0.1, std::numeric_limits<double>::infinity()};
  const BoxWorld world(box);
  BoundsMarginChecker margin(world);
  CHECK(margin.bounds().max.x() == 10.0);  // margin 0: the base's bounds
  margin.setMargin(0.2);
  const AxisAlignedBox b = margin.bounds();
  CHECK(b.min.x() == Approx(0.2));
  CHECK(b.max.x() == Approx(9.8));
  CHECK(b.min.y() == Approx(0.05));  // thinner than twice the margin: its middle
  CHECK(b.max.y() == Approx(0.05));
  CHECK(std::isinf(b.min.z()));
  CHECK(std::isinf(b.max.z()));
  // A point in the margin is still free: only the search region shrinks.
  CHECK(margin.isFree({0.05, 0.05, 0}));
  CHECK(margin.isSegmentFree({0.05, 0.05, 0}, {9.95, 0.05, 0}, 0.05));
  CHECK_FALSE(margin.isFree({10.05, 0.05, 0}));
  CHECK_THROWS_AS(margin.setMargin(-0.1), Error);
  CHECK_THROWS_AS(margin.setMargin(NAN), Error);
}

TEST_CASE("MotionPlanner: a moving start keeps its velocity, leads along it and reaches the target") {
  const BoxWorld world = wallWorld();
  const MotionPlannerConfig config = motionTestConfig();
  MotionPlanner planner(world, config);
  const VehicleState start = movingAt({5, 10, 1.5}, {0, 0.8, 0});  // across the wall's direction
  const Eigen::Vector3d target(15, 10, 1.5);                       // behind the wall
  const ReplanResult r = planner.planTo(start, target);
  REQUIRE(r.ok());
  CHECK((r.trajectory.velocity(0.0) - start.velocity).norm() < 1e-6);
  CHECK((r.trajectory.position(0.0) - start.position).norm() < 1e-9);
  CHECK((r.trajectory.position(r.trajectory.duration()) - target).norm() < 1e-8);
  CHECK(r.trajectory.velocity(r.trajectory.duration()).norm() < 1e-6);
  // The lead leg: 1.5 braking distances v²/(2 a_m) straight on, here 0.48 m.
  const double lead = 1.5 * 0.8 * 0.8 / (2.0 * config.planning.limits.max_acceleration);
  const Eigen::Vector3d lead_point = start.position + Eigen::Vector3d(0, lead, 0);
  CHECK(std::any_of(r.waypoints.begin(), r.waypoints.end(),
                    [&](const Eigen::Vector3d& w) { return (w - lead_point).norm() < 1e-9; }));
  CHECK(closestApproach(r.trajectory, lead_point) < 1e-3);
  requireFlownFree(world, r.trajectory);
  CHECK_FALSE(planner.firstCollision(r.trajectory));
  const DynamicLimits& limits = config.planning.limits;
  CHECK(r.trajectory.maxVelocity(0.005) <= limits.max_velocity * (1 + 1e-6));
  CHECK(r.trajectory.maxAcceleration(0.005) <= limits.max_acceleration * (1 + 1e-6));

  // A moving end as well: the trajectory arrives with the requested velocity.
  GoalOptions arrive;
  arrive.velocity = {0.2, 0, 0};
  const ReplanResult m = planner.planTo(start, target, arrive);
  REQUIRE(m.ok());
  CHECK((m.trajectory.velocity(0.0) - start.velocity).norm() < 1e-6);
  CHECK((m.trajectory.position(m.trajectory.duration()) - target).norm() < 1e-8);
  CHECK((m.trajectory.velocity(m.trajectory.duration()) - arrive.velocity).norm() < 1e-6);
  requireFlownFree(world, m.trajectory);
}

TEST_CASE("MotionPlanner: at rest it plans as the replanner over the margin does") {
  const BoxWorld world = wallWorld();
  const MotionPlannerConfig config = motionTestConfig();
  MotionPlanner planner(world, config);
  BoundsMarginChecker margin(world);
  margin.setMargin(config.bounds_margin);
  Replanner plain(margin, config.planning);
  VehicleState start;
  start.position = {5, 10, 1.5};
  const ReplanResult a = planner.planTo(start, {15, 10, 1.5});
  const ReplanResult b = plain.plan(start, {15, 10, 1.5});
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a.trajectory.duration() == b.trajectory.duration());
  CHECK(a.waypoints == b.waypoints);
}

TEST_CASE("MotionPlanner: a planned stop from speed ends at rest at its target") {
  const BoxWorld world = wallWorld();
  MotionPlanner planner(world, motionTestConfig());
  const VehicleState start = movingAt({5, 10, 1.5}, {0.8, 0, 0});
  const Eigen::Vector3d stop(6.5, 10, 1.5);
  const ReplanResult r = planner.planStopAt(start, stop);
  REQUIRE(r.ok());
  CHECK((r.trajectory.velocity(0.0) - start.velocity).norm() < 1e-6);
  CHECK((r.trajectory.position(r.trajectory.duration()) - stop).norm() < 1e-8);
  CHECK(r.trajectory.velocity(r.trajectory.duration()).norm() < 1e-6);
  requireFlownFree(world, r.trajectory);
}

TEST_CASE("MotionPlanner: plannable clips the state to the limits") {
  const BoxWorld world = wallWorld();
  MotionPlanner planner(world, motionTestConfig());
  VehicleState s = movingAt({5, 10, 1.5}, {1.5, 0, 0});
  s.acceleration = {0, 2.0, 0};
  s.yaw = 3 * M_PI;
  s.yaw_rate = -5.0;
  const VehicleState p = planner.plannable(s);
  const DynamicLimits& l = planner.config().planning.limits;
  CHECK(p.velocity.norm() == Approx(0.98 * l.max_velocity));
  CHECK(p.acceleration.norm() == Approx(0.98 * l.max_acceleration));
  CHECK(p.yaw_rate == Approx(-l.max_yaw_rate));
  CHECK(std::abs(p.yaw) == Approx(M_PI));
  CHECK(p.position == s.position);
  // The fraction is MotionPlannerConfig::state_limit_fraction.
  MotionPlannerConfig c = motionTestConfig();
  c.state_limit_fraction = 0.5;
  MotionPlanner half(world, c);
  const VehicleState h = half.plannable(s);
  CHECK(h.velocity.norm() == Approx(0.5 * l.max_velocity));
  CHECK(h.acceleration.norm() == Approx(0.5 * l.max_acceleration));
}

TEST_CASE("motionPlannerConfig: the facade's own tuning travels with the shared fields") {
  MotionPlannerTuning tuning;
  tuning.moving_end_scales = {1.0, 1.5};
  tuning.state_limit_fraction = 0.9;
  tuning.collision_margin_factor = 3.0;
  PlanningConfig planning;
  planning.limits.max_velocity = 2.0;
  const MotionPlannerConfig c = motionPlannerConfig(planning, 0.2, 0.1, tuning);
  CHECK(c.planning.limits.max_velocity == 2.0);
  CHECK(c.bounds_margin == 0.2);
  CHECK(c.rest_speed == 0.1);
  CHECK(c.moving_end_scales == std::vector<double>{1.0, 1.5});
  CHECK(c.state_limit_fraction == 0.9);
  CHECK(c.collision_margin_factor == 3.0);
  // Without tuning: the defaults.
  const MotionPlannerConfig d = motionPlannerConfig(planning, 0.2, 0.1);
  CHECK(d.state_limit_fraction == 0.98);
  CHECK(d.moving_end_scales == MotionPlannerConfig{}.moving_end_scales);
}

TEST_CASE("MotionPlannerConfig::validate names the bad field and value") {
  CHECK_NOTHROW(MotionPlannerConfig{}.validate());
  CHECK(MotionPlannerConfig{}.planning.time_allocation.max_scaling_iterations == 4);
  MotionPlannerConfig c;
  c.bounds_margin = -0.5;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("MotionPlannerConfig.bounds_margin") && Catch::Contains("-0.5"));
  c = {};
  c.rest_speed = 0.0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("MotionPlannerConfig.rest_speed"));
  c = {};
  c.moving_end_scales.clear();
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("MotionPlannerConfig.moving_end_scales"));
  c = {};
  c.moving_end_scales = {1.0, 1.5, 1.2};
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("moving_end_scales") && Catch::Contains("increasing"));
  c = {};
  c.lead_braking_distances = NAN;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("MotionPlannerConfig.lead_braking_distances"));
  c = {};
  c.moving_scaling_trials = 0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("MotionPlannerConfig.moving_scaling_trials"));
  c = {};
  c.state_limit_fraction = 0;
  CHECK_THROWS_WITH(c.validate(), "MotionPlannerConfig.state_limit_fraction must be in (0, 1] (got 0)");
  c = {};
  c.lead_min_cells = -1;
  CHECK_THROWS_WITH(c.validate(), "MotionPlannerConfig.lead_min_cells must be finite and > 0 (got -1)");
  c = {};
  c.lead_target_factor = 0.5;
  CHECK_THROWS_WITH(c.validate(), "MotionPlannerConfig.lead_target_factor must be finite and >= 1 (got 0.5)");
  c = {};
  c.collision_margin_factor = 0.5;
  CHECK_THROWS_WITH(c.validate(),
                    "MotionPlannerConfig.collision_margin_factor must be finite and >= 1 (got 0.5)");
  c = {};
  c.planning.limits.max_velocity = -1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("DynamicLimits.max_velocity"));
  // The planner validates what it is given.
  const BoxWorld world = wallWorld();
  c = {};
  c.bounds_margin = INFINITY;
  CHECK_THROWS_AS(MotionPlanner(world, c), Error);
}

TEST_CASE("VehicleGeometry: one owner of the shared radii and resolution; requireRelation names both sides") {
  VehicleGeometry g;
  CHECK(g.body_radius == PlanningConfig{}.vehicle_radius);
  CHECK(g.resolution == PathSearchConfig{}.resolution);
  CHECK(g.collisionRadius() == g.body_radius);
  g.map_clearance = 0.05;
  CHECK(g.collisionRadius() == 0.30);
  CHECK_NOTHROW(g.validate());
  g.body_radius = -0.1;
  CHECK_THROWS_WITH(g.validate(), "VehicleGeometry.body_radius must be finite and >= 0 m (got -0.1)");
  g = {};
  g.resolution = 20;
  CHECK_THROWS_WITH(g.validate(), "VehicleGeometry.resolution must be in [0.01, 10] m (got 20)");
  CHECK_NOTHROW(requireRelation(true, "A.x", 1.0, "<=", "A.y", 2.0, "why"));
  CHECK_THROWS_WITH(requireRelation(false, "A.x", 3.0, "<=", "A.y", 2.0, "why"),
                    "A.x (3) must be <= A.y (2): why");
}
