#include "glassnav/planning/touch_action.hpp"

#include "glassnav/error.hpp"
#include "planning_helpers.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using glassnav::test::verticalPane;

TEST_CASE("TouchAction: ready pose c + delta_s n, end c - delta_e n, yaw turns body +x to -n") {
  TouchActionPlanner planner;  // δ_s = δ_e = 1 m, v_touch = 0.2 m/s
  GlassSurface pane = verticalPane(4, 5.0, -1, 1, 0, 2);
  pane.normal = -pane.normal;  // stored sign points away from the vehicle: must be flipped
  const TouchAction a = planner.prepare(pane, {1, 0.5, 1});
  CHECK(a.surface_id == 4);
  CHECK(a.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  CHECK(a.target.isApprox(Eigen::Vector3d(5, 0, 1)));
  CHECK(a.ready_position.isApprox(Eigen::Vector3d(4, 0, 1)));
  CHECK(a.end_position.isApprox(Eigen::Vector3d(6, 0, 1)));
  CHECK(a.touch_velocity.isApprox(Eigen::Vector3d(0.2, 0, 0)));
  CHECK(a.yaw == Approx(0.0).margin(1e-12));
  CHECK((a.T_world_body_ready.linear() * Eigen::Vector3d::UnitX()).isApprox(-a.normal));
  // Camera 0.1 m ahead of the body centre, looking along body +x, i.e. at the pane.
  CHECK(a.T_world_camera_ready.translation().isApprox(Eigen::Vector3d(4.1, 0, 1)));
  CHECK((a.T_world_camera_ready.linear() * Eigen::Vector3d::UnitZ()).isApprox(-a.normal));

  // From the other side the normal and yaw turn round.
  const TouchAction b = planner.prepare(pane, {9, 0, 1});
  CHECK(b.normal.isApprox(Eigen::Vector3d(1, 0, 0)));
  CHECK(std::abs(wrapAngle(b.yaw - M_PI)) < 1e-12);
  CHECK(b.ready_position.isApprox(Eigen::Vector3d(6, 0, 1)));
}

TEST_CASE("TouchAction: touch segment at constant v_touch and yaw from ready pose to end") {
  TouchActionPlanner planner;
  const TouchAction a = planner.prepare(verticalPane(1, 5.0, -1, 1, 0, 2), {0, 0, 1});
  const MinSnapTrajectory touch = planner.planTouch(a);
  CHECK(touch.duration() == Approx(2.0 / 0.2));
  CHECK(touch.position(0).isApprox(a.ready_position));
  CHECK(touch.position(touch.duration()).isApprox(a.end_position));
  for (double t = 0; t <= touch.duration(); t += 0.1) {
    CHECK(touch.velocity(t).isApprox(a.touch_velocity));
    CHECK(touch.yaw(t) == Approx(a.yaw).margin(1e-12));
  }
}

TEST_CASE("TouchAction: arrive-at-rest option ramps smoothly up to v_touch") {
  PlanningConfig config;
  config.touch.arrive_at_rest = true;
  TouchActionPlanner planner(config);
  const TouchAction a = planner.prepare(verticalPane(1, 5.0, -1, 1, 0, 2), {0, 0, 1});
  const MinSnapTrajectory touch = planner.planTouch(a);
  CHECK(touch.velocity(0).norm() < 1e-12);
  CHECK(touch.position(touch.duration()).isApprox(a.end_position));
  CHECK(touch.velocity(touch.duration()).isApprox(a.touch_velocity));
  double progress = -1;
  for (double t = 0; t <= touch.duration(); t += 0.05) {
    const double s = (touch.position(t) - a.ready_position).dot(-a.normal);
    CHECK(s >= progress - 1e-12);  // never backs off toward the ready pose
    progress = s;
    CHECK(touch.velocity(t).norm() <= 0.2 * (1 + 1e-6));
  }
  CHECK(touch.maxAcceleration() <= config.limits.max_acceleration);
}

TEST_CASE("TouchAction: the arrive-at-rest ramp's length is TouchActionConfig's") {
  PlanningConfig config;
  config.touch.arrive_at_rest = true;
  const GlassSurface pane = verticalPane(1, 5.0, -1, 1, 0, 2);
  const auto rampDuration = [&](const PlanningConfig& c) {
    TouchActionPlanner planner(c);
    return planner.planTouch(planner.prepare(pane, {0, 0, 1})).segments().front().duration;
  };
  // v_touch = 0.2 m/s, a_m = 1 m/s²: 4 · v_touch / a_m = 0.8 s, so the 1 s minimum decides.
  CHECK(rampDuration(config) == Approx(1.0));
  config.touch.ramp_min_duration = 2.0;
  CHECK(rampDuration(config) == Approx(2.0));
  config.touch.ramp_min_duration = 1.0;
  config.touch.ramp_time_factor = 10.0;  // 10 · 0.2 / 1 = 2 s
  CHECK(rampDuration(config) == Approx(2.0));
  PlanningConfig bad;
  bad.touch.ramp_min_duration = 0;
  CHECK_THROWS_WITH(bad.validate(), "TouchActionConfig.ramp_min_duration must be finite and > 0 s (got 0)");
  bad = PlanningConfig{};
  bad.touch.ramp_time_factor = -1;
  CHECK_THROWS_WITH(bad.validate(), "TouchActionConfig.ramp_time_factor must be finite and > 0 (got -1)");
}

TEST_CASE("TouchAction: approach arrives at the ready pose at v_touch toward the surface, return at rest") {
  BoxWorld world({Eigen::Vector3d(0, -5, 0), Eigen::Vector3d(10, 5, 3)});
  PlanningConfig config;
  config.search.resolution = 0.2;
  Replanner replanner(world, config);
  TouchActionPlanner planner(config);
  const TouchAction a = planner.prepare(verticalPane(1, 6.0, -1, 1, 0.5, 2.5), {1, 2, 1});
  VehicleState current;
  current.position = {1, 2, 1};
  current.yaw = 1.0;
  const ReplanResult approach = planner.planApproach(a, current, replanner);
  REQUIRE(approach.ok());
  const double t_end = approach.trajectory.duration();
  CHECK((approach.trajectory.position(t_end) - a.ready_position).norm() < 1e-8);
  CHECK((approach.trajectory.velocity(t_end) - a.touch_velocity).norm() < 1e-7);
  CHECK(approach.trajectory.yaw(approach.trajectory.yawProfile()->duration()) == Approx(a.yaw).margin(1e-3));
  // Velocity continues seamlessly into the touch segment.
  CHECK((planner.planTouch(a).velocity(0) - approach.trajectory.velocity(t_end)).norm() < 1e-7);

  VehicleState stopped;
  stopped.position = a.ready_position - 1.3 * a.normal;
  stopped.yaw = a.yaw;
  const TrajectoryResult back = planner.planReturn(a, stopped);
  REQUIRE(back.ok());
  CHECK((back.trajectory.position(back.trajectory.duration()) - a.ready_position).norm() < 1e-8);
  CHECK(back.trajectory.velocity(back.trajectory.duration()).norm() < 1e-8);
  for (double t = 0; t <= back.trajectory.duration(); t += 0.1)
    CHECK(back.trajectory.yaw(t) == Approx(a.yaw).margin(1e-12));
}

TEST_CASE("TouchAction: crossing target stays inside the polygon by the margin") {
  PlanningConfig config;
  config.touch.target = TouchTarget::Crossing;
  config.touch.crossing_margin = 0.3;
  TouchActionPlanner planner(config);
  const GlassSurface pane = verticalPane(1, 5.0, -2, 2, 0, 2);  // 4 m wide, 2 m high
  // Inside with margin: aim exactly at the crossing.
  auto a = planner.prepare(pane, {0, 0, 1}, Eigen::Vector3d(5, 1.2, 1.1));
  CHECK(a.target.isApprox(Eigen::Vector3d(5, 1.2, 1.1)));
  CHECK(a.ready_position.isApprox(Eigen::Vector3d(4, 1.2, 1.1)));
  // Near the edge (and off the plane): pulled inside to exactly the margin.
  a = planner.prepare(pane, {0, 0, 1}, Eigen::Vector3d(5.2, 1.95, 1.0));
  CHECK(a.target.x() == Approx(5.0));
  CHECK(a.target.y() == Approx(1.7).margin(1e-6));
  CHECK(a.target.z() == Approx(1.0).margin(1e-6));
  // Without the option the centroid is used.
  CHECK(TouchActionPlanner()
            .prepare(pane, {0, 0, 1}, Eigen::Vector3d(5, 1.2, 1.1))
            .target.isApprox(pane.centroid));
  // A pane too small for the margin: its centroid.
  const GlassSurface small = verticalPane(2, 5.0, -0.2, 0.2, 0.8, 1.2);
  CHECK(planner.prepare(small, {0, 0, 1}, Eigen::Vector3d(5, 0.15, 1.0)).target.isApprox(small.centroid));
}

TEST_CASE("TouchAction: aimedAt moves the target in the plane and the poses with it, side and yaw kept") {
  TouchActionPlanner planner;
  const GlassSurface pane = verticalPane(3, 5.0, -1, 1, 0, 2);
  const TouchAction a = planner.prepare(pane, {9, 0, 1});  // from the far side: n = +x, yaw = pi
  const TouchAction b = planner.aimedAt(a, {5.3, -0.4, 1.2});  // off the plane by 0.3 m: projected
  CHECK(b.surface_id == a.surface_id);
  CHECK(b.normal.isApprox(a.normal));
  CHECK(b.yaw == a.yaw);
  CHECK(b.target.isApprox(Eigen::Vector3d(5, -0.4, 1.2)));
  const Eigen::Vector3d moved = b.target - a.target;
  CHECK(b.ready_position.isApprox(a.ready_position + moved));
  CHECK(b.end_position.isApprox(a.end_position + moved));
  CHECK(b.touch_velocity.isApprox(a.touch_velocity));
  CHECK(b.T_world_body_ready.translation().isApprox(b.ready_position));
  CHECK(b.T_world_camera_ready.translation().isApprox(a.T_world_camera_ready.translation() + moved));
  // Aimed at its own target it is the same action.
  const TouchAction c = planner.aimedAt(a, a.target);
  CHECK(c.ready_position.isApprox(a.ready_position));
  CHECK(c.end_position.isApprox(a.end_position));
  CHECK_THROWS_WITH(planner.aimedAt(a, Eigen::Vector3d(NAN, 0, 0)), Catch::Contains("target must be finite"));
}

TEST_CASE("TouchAction: invalid input") {
  TouchActionPlanner planner;
  GlassSurface degenerate = verticalPane(9, 5.0, -1, 1, 0, 2);
  degenerate.polygon.resize(2);
  CHECK_THROWS_WITH(planner.prepare(degenerate, {0, 0, 1}),
                    Catch::Contains("surface 9 has a degenerate polygon"));
  PlanningConfig bad;
  bad.touch.touch_velocity = -0.2;
  CHECK_THROWS_WITH(
      TouchActionPlanner{bad},
      Catch::Contains("TouchActionConfig.touch_velocity (v_touch) must be finite and > 0 m/s (got -0.2)"));
  bad = PlanningConfig{};
  bad.touch.start_distance = 0;
  CHECK_THROWS_WITH(TouchActionPlanner{bad}, Catch::Contains("TouchActionConfig.start_distance"));
}
