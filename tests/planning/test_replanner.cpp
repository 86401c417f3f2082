#include "glassnav/planning/replanner.hpp"

#include "glassnav/error.hpp"
#include "planning_helpers.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using glassnav::test::wallWorld;

namespace {

PlanningConfig testConfig() {
  PlanningConfig c;
  c.search.resolution = 0.2;  // coarser grid keeps the tests quick
  c.search.region_margin = 20;
  return c;
}

void requireCollisionFree(const CollisionChecker& world, const MinSnapTrajectory& traj) {
  for (double t = 0; t <= traj.duration(); t += 0.01) {
    INFO("t = " << t);
    REQUIRE(world.isFree(traj.position(t)));
  }
}

}  // namespace

TEST_CASE("Replanner: start to goal behind a wall, collision-free within every limit") {
  const BoxWorld world = wallWorld();
  Replanner planner(world, testConfig());
  VehicleState start;
  start.position = {5, 10, 1.5};
  const Eigen::Vector3d goal(15, 10, 1.5);
  const auto r = planner.plan(start, goal);
  REQUIRE(r.ok());
  CHECK(r.message.empty());
  CHECK((r.trajectory.position(0) - start.position).norm() < 1e-9);
  CHECK((r.trajectory.position(r.trajectory.duration()) - goal).norm() < 1e-8);
  requireCollisionFree(world, r.trajectory);
  const auto& limits = planner.config().limits;
  CHECK(r.trajectory.maxVelocity(0.005) <= limits.max_velocity * (1 + 1e-6));
  CHECK(r.trajectory.maxAcceleration(0.005) <= limits.max_acceleration * (1 + 1e-6));
  REQUIRE(r.trajectory.yawProfile());
  CHECK(r.trajectory.yawProfile()->maxRate() <= limits.max_yaw_rate * (1 + 1e-9));
  CHECK(r.trajectory.yawProfile()->maxAcceleration() <= limits.max_yaw_acceleration * (1 + 1e-6));
  CHECK(r.expansions > 0);
  CHECK_FALSE(planner.firstCollision(r.trajectory));
}

TEST_CASE("Replanner: a segment that hits the map gets its A* midpoint inserted until it is free") {
  // An L-shaped corridor 1 m wide. Without leg splitting the pruned corner's long polynomials bulge into
  // the walls, so only waypoint insertion can make the trajectory collision-free.
  BoxWorld world({Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(9, 9, 3)});
  world.addBox({-1, 1.0, 0}, {7.0, 9, 3});
  world.addBox({-1, -1, 0}, {9, 0, 3});
  world.addBox({8, -1, 0}, {9, 9, 3});
  PlanningConfig config = testConfig();
  config.search.resolution = 0.1;
  config.time_allocation.max_segment_length = 50;
  VehicleState start;
  start.position = {0.5, 0.5, 1.5};
  const Eigen::Vector3d goal(7.5, 8, 1.5);

  config.search.max_insertions = 0;
  config.search.stop_and_go = false;
  const auto blocked = Replanner(world, config).plan(start, goal);
  CHECK(blocked.status == PlanStatus::InCollision);
  REQUIRE(blocked.collision_time);
  CHECK_FALSE(world.isFree(blocked.trajectory.position(*blocked.collision_time)));
  CHECK_THAT(blocked.message, Catch::Contains("still collides"));

  config.search.max_insertions = 12;
  const auto r = Replanner(world, config).plan(start, goal);
  REQUIRE(r.ok());
  CHECK(r.insertions >= 1);
  CHECK_FALSE(r.stop_and_go);
  CHECK(r.waypoints.size() > blocked.waypoints.size());
  requireCollisionFree(world, r.trajectory);
}

TEST_CASE("Replanner: when insertions cannot clear the map, it stops at every waypoint") {
  BoxWorld world({Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(9, 9, 3)});
  world.addBox({-1, 1.0, 0}, {7.0, 9, 3});
  world.addBox({-1, -1, 0}, {9, 0, 3});
  world.addBox({8, -1, 0}, {9, 9, 3});
  PlanningConfig config = testConfig();
  config.search.resolution = 0.1;
  config.time_allocation.max_segment_length = 50;
  config.search.max_insertions = 0;
  VehicleState start;
  start.position = {0.5, 0.5, 1.5};
  const Eigen::Vector3d goal(7.5, 8, 1.5);
  const auto r = Replanner(world, config).plan(start, goal);
  REQUIRE(r.ok());
  CHECK(r.stop_and_go);
  requireCollisionFree(world, r.trajectory);
  CHECK((r.trajectory.position(r.trajectory.duration()) - goal).norm() < 1e-8);
  // At rest at every waypoint, and each leg on its chord.
  REQUIRE(r.waypoints.size() >= 3);
  double t = 0;
  size_t leg = 0;
  for (const auto& seg : r.trajectory.segments()) {
    t += seg.duration;
    const Eigen::Vector3d p = r.trajectory.position(t);
    if (leg + 1 < r.waypoints.size() && (p - r.waypoints[leg + 1]).norm() < 1e-6) {
      CHECK(r.trajectory.velocity(t).norm() < 1e-6);
      ++leg;
    }
  }
  CHECK(leg == r.waypoints.size() - 1);
  const auto& limits = config.limits;
  CHECK(r.trajectory.maxVelocity(0.005) <= limits.max_velocity * (1 + 1e-6));
}

TEST_CASE("Replanner: failures are results") {
  BoxWorld closed({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20, 20, 3)});
  closed.addBox({9.9, -1, -1}, {10.1, 21, 4});
  Replanner planner(closed, testConfig());
  VehicleState start;
  start.position = {5, 10, 1.5};
  const auto none = planner.plan(start, {15, 10, 1.5});
  CHECK(none.status == PlanStatus::NoPath);
  CHECK(planner.plan(start, {10, 10, 1.5}).status == PlanStatus::GoalBlocked);
  const auto mid = planner.planThrough(start, {{10, 5, 1.5}, {6, 10, 1.5}});
  CHECK(mid.status == PlanStatus::GoalBlocked);
  CHECK_THAT(mid.message, Catch::Contains("leg 0"));
  start.velocity = {3, 0, 0};
  CHECK(planner.plan(start, {6, 10, 1.5}).status == PlanStatus::Infeasible);
  start.velocity = {NAN, 0, 0};
  CHECK_THROWS_WITH(planner.plan(start, {6, 10, 1.5}), Catch::Contains("start state must be finite"));
}

TEST_CASE("Replanner: through several goals, moving start, goal velocity and yaw") {
  const BoxWorld world = wallWorld();
  Replanner planner(world, testConfig());
  VehicleState start;
  start.position = {3, 10, 1.0};
  start.velocity = {0.5, 0, 0};
  start.yaw = 0.3;
  GoalOptions goal;
  goal.velocity = {0, 0.2, 0};
  goal.yaw = 1.0;
  const std::vector<Eigen::Vector3d> goals{{6, 10, 1.0}, {15, 12, 2.0}};
  const auto r = planner.planThrough(start, goals, goal);
  REQUIRE(r.ok());
  requireCollisionFree(world, r.trajectory);
  CHECK((r.trajectory.velocity(0) - start.velocity).norm() < 1e-9);
  CHECK((r.trajectory.velocity(r.trajectory.duration()) - goal.velocity).norm() < 1e-7);
  CHECK(r.trajectory.yaw(0) == Approx(0.3));
  CHECK(r.trajectory.yaw(r.trajectory.yawProfile()->duration()) == Approx(1.0).margin(1e-3));
  // The intermediate goal is passed exactly.
  double best = 1e9;
  for (double t = 0; t <= r.trajectory.duration(); t += 0.005)
    best = std::min(best, (r.trajectory.position(t) - goals[0]).norm());
  CHECK(best < 0.01);
}
