#include "glassnav/planning/time_allocation.hpp"
#include "glassnav/planning/yaw.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace glassnav;

TEST_CASE("wrapAngle maps angles to the half-open interval from -pi to pi") {
  CHECK(wrapAngle(0.0) == 0.0);
  CHECK(wrapAngle(3 * M_PI) == Approx(M_PI));
  CHECK(wrapAngle(-M_PI) == Approx(M_PI));
  CHECK(wrapAngle(2 * M_PI + 0.1) == Approx(0.1));
  CHECK(wrapAngle(-0.5) == Approx(-0.5));
}

TEST_CASE("planYaw: faces the direction of travel within the yaw rate and acceleration limits") {
  PlanningConfig config;
  const auto r = generateTrajectory({{0, 0, 1}, {4, 0, 1}, {4, 4, 1}}, {}, {}, config.limits);
  REQUIRE(r.ok());
  // Start facing sideways: the profile has to turn by pi/2 first (about 2.5 s).
  const YawProfile yaw = planYaw(r.trajectory, M_PI / 2, 0.0, std::nullopt, config);
  CHECK(yaw.maxRate() <= config.limits.max_yaw_rate * (1 + 1e-9));
  CHECK(yaw.maxAcceleration() <= config.limits.max_yaw_acceleration * (1 + 1e-6));
  CHECK(yaw.yaw(0) == Approx(M_PI / 2));
  // Once the initial turn is done (about 2.5 s), the yaw follows the heading of travel, first +x, then +y.
  auto heading = [&](double t) {
    const Eigen::Vector3d v = r.trajectory.velocity(t);
    return std::atan2(v.y(), v.x());
  };
  const double total = r.trajectory.duration();
  for (double t : {3.0, 3.25, 3.5, total - 1.5, total - 1.2, total - 0.9}) {
    INFO("t = " << t);
    CHECK(std::abs(wrapAngle(yaw.yaw(t) - heading(t))) < 0.06);
  }
  CHECK(std::abs(wrapAngle(yaw.yaw(3.25))) < 0.1);
  CHECK(std::abs(wrapAngle(yaw.yaw(total - 1.2) - M_PI / 2)) < 0.1);
}

TEST_CASE("planYaw: reaches a requested final yaw, hovering longer if the turn needs it") {
  PlanningConfig config;
  const auto r = generateTrajectory({{0, 0, 1}, {0.5, 0, 1}}, {}, {}, config.limits);
  REQUIRE(r.ok());
  const YawProfile yaw = planYaw(r.trajectory, 0.0, 0.0, -2.5, config);
  CHECK(std::abs(wrapAngle(yaw.yaw(yaw.duration()) + 2.5)) < 1e-3);
  CHECK(yaw.duration() >= r.trajectory.duration());
  CHECK(yaw.maxRate() <= config.limits.max_yaw_rate * (1 + 1e-9));
  CHECK(yaw.maxAcceleration() <= config.limits.max_yaw_acceleration * (1 + 1e-6));
}

TEST_CASE("YawProfile: constant profile and interpolation") {
  const YawProfile c = YawProfile::constant(1.2, 3.0);
  CHECK(c.yaw(1.7) == Approx(1.2));
  CHECK(c.yawRate(1.7) == 0.0);
  const YawProfile p(0.5, {0.0, 0.5, 1.5});
  CHECK(p.yaw(0.25) == Approx(0.25));
  CHECK(p.yawRate(0.75) == Approx(2.0));
  CHECK(p.maxRate() == Approx(2.0));
  CHECK(p.maxAcceleration() == Approx(2.0));
  CHECK(p.yaw(10.0) == Approx(1.5));
  CHECK_THROWS_WITH(YawProfile(0.0, {0.0}), Catch::Contains("interval must be finite and > 0 s (got 0)"));
}

TEST_CASE("wrapAngle: inside [-pi, pi] the angle itself, as the remainder gives it") {
  for (double a : {0.0, -0.0, 1e-300, -1.0, 2.5, M_PI, -M_PI, std::nextafter(M_PI, 0.0), 3.2, -7.0, 1e6})
    CHECK(wrapAngle(a) == (std::remainder(a, 2.0 * M_PI) <= -M_PI ? std::remainder(a, 2.0 * M_PI) + 2.0 * M_PI
                                                                  : std::remainder(a, 2.0 * M_PI)));
}

TEST_CASE("planYaw's velocity cursor equals MinSnapTrajectory::velocity to the bit for rising times") {
  const auto r = generateTrajectory({{0, 0, 1}, {4, 0, 1}, {4, 4, 1}, {0, 5, 2}}, {}, {}, DynamicLimits{});
  REQUIRE(r.ok());
  detail::VelocityCursor cursor(r.trajectory);
  const double total = r.trajectory.duration();
  std::vector<double> times{-1.0, 0.0};
  for (size_t i = 1; i < r.trajectory.segments().size(); ++i) times.push_back(r.trajectory.segmentStart(i));
  for (double t = 0.0; t < total; t += 0.0137) times.push_back(t);
  times.insert(times.end(), {total, total + 1.0});
  std::sort(times.begin(), times.end());
  for (double t : times) {
    INFO("t = " << t);
    CHECK(cursor(t) == r.trajectory.velocity(t));
  }
}
