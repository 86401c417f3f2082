// The contact-based baseline: plans through unknown space, stops at a bumper contact, marks the region
// around the contact point occupied, backs off away from it and replans around it.
#include "glassnav/error.hpp"
#include "glassnav/sim/contact_based.hpp"
#include "glassnav/sim/simulator.hpp"

#include "validation.hpp"
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

using namespace glassnav;

namespace {

ContactBasedConfig roomConfig() {
  ContactBasedConfig c;
  c.volumetric.bounds = {Eigen::Vector3d(0, -3, 0), Eigen::Vector3d(8, 3, 3)};
  return c;
}

VehicleState at(const Eigen::Vector3d& p) {
  VehicleState s;
  s.position = p;
  return s;
}

}  // namespace

TEST_CASE("ContactBasedNavigator: bump, mark, back off, replan around the mark", "[contact-based]") {
  ContactBasedNavigator cb(PinholeIntrinsics{}, roomConfig());
  const Eigen::Vector3d start(1, 0, 1.5), goal(7, 0, 1.5);
  cb.setGoal(goal);
  NavigatorCommand cmd = cb.step(0.0, at(start));
  REQUIRE(cmd.mode == NavigatorMode::Following);
  REQUIRE(cmd.new_trajectory);
  REQUIRE(cmd.trajectory);
  // The map knows nothing: the standard trajectory is the straight line, flown at normal speed.
  CHECK(cmd.trajectory->position(cmd.trajectory->duration()).isApprox(goal, 1e-6));
  CHECK(cmd.trajectory->maxVelocity() > 0.8);

  // The bumper (0.3 m) meets invisible glass at x = 4 while the centre is at x = 3.7.
  const Eigen::Vector3d stopped(3.7, 0, 1.5), contact(4.0, 0, 1.5);
  cb.addBumperContact(5.0, contact);
  cmd = cb.step(5.0, at(stopped));
  CHECK(cmd.mode == NavigatorMode::Returning);
  CHECK(cmd.new_trajectory);
  CHECK(cb.stats().bumper_contacts == 1);
  CHECK(cb.stats().marked_voxels > 50);
  CHECK(cb.volumetricMap().state(contact) == VoxelState::Occupied);
  CHECK(cb.volumetricMap().state(contact + Eigen::Vector3d(0, 0.25, 0)) == VoxelState::Occupied);
  CHECK(cb.volumetricMap().state(contact + Eigen::Vector3d(0, 0.45, 0)) != VoxelState::Occupied);
  // Back off along the line from the contact point through the centre.
  const Eigen::Vector3d back = cmd.trajectory->position(cmd.trajectory->duration());
  CHECK((back - stopped).norm() == Approx(0.6).margin(1e-6));
  CHECK(back.x() < stopped.x());
  CHECK(cb.volumetricMap().isFree(back));

  // Once backed off, the new standard trajectory avoids the marked region.
  const double t_back = 5.0 + cmd.trajectory->duration();
  cmd = cb.step(t_back + 0.01, at(back));
  REQUIRE(cmd.mode == NavigatorMode::Following);
  REQUIRE(cmd.new_trajectory);
  double closest = 1e9;
  for (double t = 0; t <= cmd.trajectory->duration(); t += 0.02)
    closest = std::min(closest, (cmd.trajectory->position(t) - contact).norm());
  CHECK(closest > 0.3 + 0.25);
  CHECK(cb.stats().replans == 2);

  // At the goal: Reached, holding.
  cmd = cb.step(100.0, at(goal));
  CHECK(cmd.mode == NavigatorMode::Reached);
}

TEST_CASE("ContactBasedNavigator: a replan in flight goes through the navigator's planner", "[contact-based]") {
  ContactBasedNavigator cb(PinholeIntrinsics{}, roomConfig());
  const Eigen::Vector3d start(1, 0, 1.5), goal(7, 0, 1.5);
  cb.setGoal(goal);
  REQUIRE(cb.step(0.0, at(start)).mode == NavigatorMode::Following);
  // Something appears on the straight line ahead (as new depth would map it).
  std::vector<Eigen::Vector3d> wall;
  for (double y = -0.6; y <= 0.6; y += 0.05)
    for (double z = 1.0; z <= 2.0; z += 0.05) wall.emplace_back(3.5, y, z);
  REQUIRE(cb.volumetricMap().insertGlassPoints(wall) > 0);
  // In flight, a little faster than v_m (tracking error): the planner starts from the state clipped to
  // 0.98 v_m, as the navigator's does, instead of failing on it.
  VehicleState flying = at({1.5, 0, 1.5});
  flying.velocity = {1.02, 0, 0};
  const NavigatorCommand cmd = cb.step(0.25, flying);
  REQUIRE(cmd.mode == NavigatorMode::Following);
  REQUIRE(cmd.new_trajectory);
  CHECK(cb.stats().collision_replans == 1);
  const MinSnapTrajectory& traj = *cmd.trajectory;
  CHECK((traj.velocity(0.0) - Eigen::Vector3d(0.98, 0, 0)).norm() < 1e-6);
  // The moving start's lead leg: straight on for 1.5 braking distances before turning off the line.
  const Eigen::Vector3d lead = flying.position + Eigen::Vector3d(1.5 * 0.98 * 0.98 / 2.0, 0, 0);
  double closest = 1e9;
  for (double t = 0; t <= traj.duration(); t += 0.001) closest = std::min(closest, (traj.position(t) - lead).norm());
  CHECK(closest < 2e-3);
  CHECK((traj.position(traj.duration()) - goal).norm() < 1e-6);
  for (double t = 0; t <= traj.duration(); t += 0.01) {
    INFO("t = " << t);
    REQUIRE(cb.volumetricMap().isFree(traj.position(t)));
  }
}

TEST_CASE("ContactBasedNavigator: no trajectory from this speed brakes first, as the navigator does",
          "[contact-based]") {
  ContactBasedNavigator cb(PinholeIntrinsics{}, roomConfig());
  cb.setGoal({7, 0, 1.5});
  REQUIRE(cb.step(0.0, at({1, 0, 1.5})).mode == NavigatorMode::Following);
  // A wall appears 0.5 m ahead of a vehicle flying at 0.98 m/s (braking takes 0.48 m), with a way round
  // it at the side: there is a path, but no trajectory from this speed.
  std::vector<Eigen::Vector3d> wall;
  for (double y = -3.0; y <= 1.5; y += 0.05)
    for (double z = 0.0; z <= 3.0; z += 0.05) wall.emplace_back(2.0, y, z);
  REQUIRE(cb.volumetricMap().insertGlassPoints(wall) > 0);
  VehicleState flying = at({1.5, 0, 1.5});
  flying.velocity = {0.98, 0, 0};
  const NavigatorCommand cmd = cb.step(0.25, flying);
  INFO(cmd.reason);
  CHECK(cb.stats().failed_replans == 1);
  // Not an instant stop on the spot (Hovering): a braking trajectory from the current velocity to rest.
  REQUIRE(cmd.mode == NavigatorMode::Following);
  REQUIRE(cmd.new_trajectory);
  CHECK(cmd.reason.find("braking first") != std::string::npos);
  const MinSnapTrajectory& traj = *cmd.trajectory;
  CHECK((traj.velocity(0.0) - flying.velocity).norm() < 1e-6);
  CHECK(traj.velocity(traj.duration()).norm() < 1e-6);
  CHECK(traj.duration() > 0.5);
}

TEST_CASE("ContactBasedNavigator: no path means hovering, retried", "[contact-based]") {
  ContactBasedConfig c = roomConfig();
  c.retry_interval = 1.0;
  ContactBasedNavigator cb(PinholeIntrinsics{}, c);
  cb.setGoal({7, 0, 1.5});
  // A goal outside the bounds cannot be planned to.
  cb.setGoal({9, 0, 1.5});
  NavigatorCommand cmd = cb.step(0.0, at({1, 0, 1.5}));
  CHECK(cmd.mode == NavigatorMode::Hovering);
  CHECK(cmd.new_trajectory);
  CHECK(cmd.trajectory->position(10.0).isApprox(Eigen::Vector3d(1, 0, 1.5)));
  cmd = cb.step(0.5, at({1, 0, 1.5}));
  CHECK_FALSE(cmd.new_trajectory);
  cb.step(1.1, at({1, 0, 1.5}));
  CHECK(cb.stats().failed_replans == 2);
}

TEST_CASE("ContactBasedNavigator: at rest inside the map's clearance it steps out, then plans", "[contact-based]") {
  ContactBasedNavigator cb(PinholeIntrinsics{}, roomConfig());
  // A wall of voxels at x ∈ [2.0, 2.1]: the vehicle at x = 1.72 is clear of it by more than its 0.25 m sphere plus half a
  // voxel, but inside the map's 0.30 m clearance, so no plan can start there.
  std::vector<Eigen::Vector3d> wall;
  for (double y = -1.0; y <= 1.0; y += 0.05)
    for (double z = 0.5; z <= 2.5; z += 0.05) wall.emplace_back(2.0, y, z);
  REQUIRE(cb.volumetricMap().insertGlassPoints(wall) > 0);
  const Eigen::Vector3d p(1.72, 0.0, 1.5);  // 0.33 m from the wall voxels' centres (x = 2.05)
  REQUIRE_FALSE(cb.volumetricMap().isFree(p));
  cb.setGoal({1.0, 2.5, 1.5});
  NavigatorCommand cmd = cb.step(0.0, at(p));
  INFO(cmd.reason);
  REQUIRE(cmd.mode == NavigatorMode::Returning);
  CHECK(cmd.reason.find("stepping out") != std::string::npos);
  CHECK(cb.stats().step_outs == 1);
  const Eigen::Vector3d out = cmd.trajectory->position(cmd.trajectory->duration());
  CHECK(cb.volumetricMap().isFree(out));
  CHECK(out.x() < p.x());  // away from the wall
  CHECK((out - p).norm() < 0.5);
  // At its end a plan starts from there.
  cmd = cb.step(cmd.trajectory->duration() + 0.01, at(out));
  CHECK(cmd.mode == NavigatorMode::Following);
}

TEST_CASE("ContactBasedConfig::validate and input errors name the value", "[contact-based]") {
  ContactBasedConfig c;
  c.mark_radius = 0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ContactBasedConfig.mark_radius"));
  c = {};
  c.bounds_margin = -0.1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ContactBasedConfig.bounds_margin"));
  c = {};
  c.bumper_radius = -1;
  CHECK_THROWS_WITH(ContactBasedNavigator(PinholeIntrinsics{}, c),
                    Catch::Contains("ContactBasedConfig.bumper_radius"));
  ContactBasedNavigator cb(PinholeIntrinsics{}, ContactBasedConfig{});
  CHECK_THROWS_AS(cb.setGoal({NAN, 0, 0}), Error);
  CHECK_THROWS_AS(cb.addBumperContact(0.0, {0, INFINITY, 0}), Error);
}

using glassnav::test::validation;

TEST_CASE("ContactBasedConfig: the shared block and the bumper are checked across fields",
          "[contact-based]") {
  using C = ContactBasedConfig;
  CHECK(validation<C>([](C&) {}) == "valid");
  // The bumper must enclose the body.
  CHECK(
      validation<C>([](C& c) { c.bumper_radius = 0.25; }) ==
      "ContactBasedConfig.bumper_radius (0.25) must be > ContactBasedConfig.planning.vehicle_radius (0.25): "
      "the bumper must meet an obstacle before the body does");
  // FlightConfig's rule, under the baseline's name.
  CHECK(validation<C>([](C& c) { c.volumetric.collision_radius = 0.2; })
            .find("ContactBasedConfig.volumetric.collision_radius (0.2) must be >= "
                  "ContactBasedConfig.planning.vehicle_radius (0.25)") == 0);
  CHECK(validation<C>([](C& c) { c.back_off_shrink = 1.0; }) ==
        "ContactBasedConfig.back_off_shrink must be in (0, 1) (got 1)");
  CHECK(validation<C>([](C& c) { c.back_off_retries = -1; }) ==
        "ContactBasedConfig.back_off_retries must be >= 0 (got -1)");
  // As the navigator: a check interval of 0 checks every step.
  CHECK(validation<C>([](C& c) { c.collision_check_interval = 0; }) == "valid");
}

TEST_CASE("SimulatorConfig: one geometry, the baseline flies the navigator's block", "[contact-based]") {
  const SimulatorConfig d;
  // simulatorGeometry() owns the body radius, the map's clearance and the resolution.
  CHECK(d.safety_radius == simulatorGeometry().body_radius);
  CHECK(d.navigator.planning.vehicle_radius == 0.25);
  CHECK(d.navigator.volumetric.collision_radius == 0.30);
  CHECK(d.navigator.volumetric.resolution == simulatorGeometry().resolution);
  CHECK_NOTHROW(d.validate());
  // contactBased(): the navigator's FlightConfig block with the baseline's own fields.
  SimulatorConfig c;
  c.navigator.goal_tolerance = 0.3;
  c.navigator.collision_horizon = 3.0;
  c.navigator.motion_tuning.state_limit_fraction = 0.9;
  c.navigator.volumetric.bounds = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 4, 3)};
  c.contact_based.back_off_distance = 0.8;
  c.contact_based.goal_tolerance = 99;  // replaced by the navigator's
  const ContactBasedConfig b = c.contactBased(c.navigator);
  CHECK(b.goal_tolerance == 0.3);
  CHECK(b.collision_horizon == 3.0);
  CHECK(b.motionPlanner().state_limit_fraction == 0.9);
  CHECK(b.volumetric.collision_radius == 0.30);
  CHECK(b.volumetric.bounds.max == Eigen::Vector3d(4, 4, 3));
  CHECK(b.planning.vehicle_radius == c.navigator.planning.vehicle_radius);
  CHECK(b.back_off_distance == 0.8);
  CHECK(b.bumper_radius == c.contact_based.bumper_radius);
}

TEST_CASE("SimulatorConfig: the truth's sphere and the baseline are checked against the navigator",
          "[contact-based]") {
  using S = SimulatorConfig;
  // A truth sphere larger than the navigator's body.
  CHECK(validation<S>([](S& c) { c.safety_radius = 0.3; })
            .find("SimulatorConfig.safety_radius (0.3) must be <= "
                  "SimulatorConfig.navigator.planning.vehicle_radius "
                  "(0.25)") == 0);
  CHECK(validation<S>([](S& c) { c.safety_radius = 0.2; }) == "valid");
  // A larger navigator body: valid for the navigator, but the baseline flying it would have its bumper
  // inside the body.
  const std::string bumper = validation<S>([](S& c) {
    VehicleGeometry g = simulatorGeometry();
    g.body_radius = 0.3;
    c.navigator = c.navigator.withGeometry(g);
  });
  CHECK(bumper.find(
            "ContactBasedConfig.bumper_radius (0.3) must be > ContactBasedConfig.planning.vehicle_radius "
            "(0.3)") == 0);
  CHECK(validation<S>([](S& c) {
          VehicleGeometry g = simulatorGeometry();
          g.body_radius = 0.3;
          c.navigator = c.navigator.withGeometry(g);
          c.contact_based.bumper_radius = 0.35;
        }) == "valid");
}
