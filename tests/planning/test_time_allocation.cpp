#include "glassnav/planning/time_allocation.hpp"

#include "glassnav/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace glassnav;

namespace {

// Independent dense check of the limits (finer than the generator's own check interval).
void requireLimits(const MinSnapTrajectory& traj, const DynamicLimits& l) {
  CHECK(traj.maxVelocity(0.002) <= l.max_velocity * (1 + 1e-6));
  CHECK(traj.maxAcceleration(0.002) <= l.max_acceleration * (1 + 1e-6));
}

}  // namespace

TEST_CASE("Time allocation: a straight 10 m leg at v = a = 1 takes at most 1.3 x the trapezoidal 11 s") {
  const DynamicLimits limits;
  const auto r = generateTrajectory({{0, 0, 1}, {10, 0, 1}}, {}, {}, limits);
  REQUIRE(r.ok());
  // The trapezoidal minimum time at the full limits: 1 s up, 9 m cruising, 1 s down = 11 s.
  double minimum = 0;
  for (double d : trapezoidalDurations({{0, 0, 1}, {10, 0, 1}}, 0, 0, limits, 0.0)) minimum += d;
  REQUIRE(minimum == Approx(11.0));
  CHECK(r.trajectory.duration() >= minimum);
  CHECK(r.trajectory.duration() <= 1.3 * minimum);
  requireLimits(r.trajectory, limits);
  CHECK(r.trajectory.position(0).isApprox(Eigen::Vector3d(0, 0, 1)));
  CHECK(r.trajectory.position(r.trajectory.duration()).isApprox(Eigen::Vector3d(10, 0, 1)));
  CHECK(r.trajectory.velocity(0).norm() < 1e-12);
  CHECK(r.trajectory.velocity(r.trajectory.duration()).norm() < 1e-9);
  CHECK(r.trajectory.length() == Approx(10.0).epsilon(1e-6));
  // The unsplit single polynomial would need about twice the mean speed at its peak.
  TimeAllocationConfig one;
  one.max_segment_length = 100;
  const auto single = generateTrajectory({{0, 0, 1}, {10, 0, 1}}, {}, {}, limits, one);
  REQUIRE(single.ok());
  CHECK(single.trajectory.duration() > 1.6 * 11.0);
}

TEST_CASE("Time allocation: limits hold and waypoints are passed on seeded random polylines") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> pos(-4, 4);
  std::uniform_int_distribution<int> count(2, 6);
  for (int trial = 0; trial < 15; ++trial) {
    DynamicLimits limits;
    if (trial % 3 == 1) limits.max_velocity = 2.0, limits.max_acceleration = 0.5;
    std::vector<Eigen::Vector3d> w;
    const int n = count(rng);
    for (int i = 0; i < n; ++i) w.emplace_back(pos(rng), pos(rng), 0.5 * pos(rng));
    const auto r = generateTrajectory(w, {}, {}, limits);
    INFO("trial " << trial);
    REQUIRE(r.ok());
    CHECK(r.within_limits);
    requireLimits(r.trajectory, limits);
    // Every input waypoint is a waypoint of the split problem, met at a segment boundary.
    size_t k = 0;
    for (size_t i = 0; i < r.waypoints.size() && k < w.size(); ++i)
      if ((r.waypoints[i] - w[k]).norm() < 1e-12) {
        const double t =
            i == 0 ? 0.0 : r.trajectory.segmentStart(i - 1) + r.trajectory.segments()[i - 1].duration;
        CHECK((r.trajectory.position(t) - w[k]).norm() < 1e-8);
        ++k;
      }
    CHECK(k == w.size());
    CHECK(r.leg_of_segment.size() == r.trajectory.segments().size());
  }
}

TEST_CASE("Time allocation: moving start state is kept and the limits still hold") {
  const DynamicLimits limits;
  EndpointDerivatives start;
  start.velocity = Eigen::Vector3d(0, 0.8, 0);
  start.acceleration = Eigen::Vector3d(0.2, 0, 0);
  EndpointDerivatives end;
  end.velocity = Eigen::Vector3d(0.2, 0, 0);
  const auto r = generateTrajectory({{0, 0, 1}, {3, 1, 1}, {6, 0, 1}}, start, end, limits);
  REQUIRE(r.ok());
  CHECK((r.trajectory.velocity(0) - start.velocity).norm() < 1e-9);
  CHECK((r.trajectory.acceleration(0) - start.acceleration).norm() < 1e-9);
  CHECK((r.trajectory.velocity(r.trajectory.duration()) - end.velocity).norm() < 1e-7);
  requireLimits(r.trajectory, limits);
}

TEST_CASE("Time allocation: a start beyond the limits is Infeasible, not an exception") {
  EndpointDerivatives start;
  start.velocity = Eigen::Vector3d(1.5, 0, 0);
  const auto r = generateTrajectory({{0, 0, 0}, {5, 0, 0}}, start, {}, DynamicLimits{});
  CHECK(r.status == PlanStatus::Infeasible);
  CHECK_THAT(r.message, Catch::Contains("start state exceeds the limits (|v| = 1.5 m/s"));
}

TEST_CASE("Time allocation: fixed durations give one segment per leg and only report limits") {
  const std::vector<Eigen::Vector3d> w{{0, 0, 0}, {4, 0, 0}, {4, 4, 0}};
  const auto r = solveWithDurations(w, {1.0, 1.0}, {}, {}, DynamicLimits{});
  REQUIRE(r.ok());
  REQUIRE(r.trajectory.segments().size() == 2);
  CHECK(r.trajectory.segments()[0].duration == 1.0);
  CHECK(r.trajectory.duration() == Approx(2.0));
  CHECK_FALSE(r.within_limits);
  CHECK(r.max_velocity > 1.0);
  CHECK(solveWithDurations(w, {20.0, 20.0}, {}, {}, DynamicLimits{}).within_limits);
}

TEST_CASE("splitLongLegs and trapezoidalDurations") {
  std::vector<int> legs;
  const auto w = splitLongLegs({{0, 0, 0}, {2.5, 0, 0}, {2.5, 0.5, 0}}, 1.0, &legs);
  REQUIRE(w.size() == 5);
  CHECK(w[1].isApprox(Eigen::Vector3d(2.5 / 3, 0, 0)));
  CHECK(legs == std::vector<int>{0, 0, 0, 1});
  const DynamicLimits l;
  const auto d = trapezoidalDurations(splitLongLegs({{0, 0, 0}, {10, 0, 0}}, 1.0), 0, 0, l, 0.05);
  double total = 0;
  for (double x : d) total += x;
  CHECK(total == Approx(11.0));
  CHECK(d.front() == Approx(1.5));  // 1 m from rest: 1 s accelerating over 0.5 m, 0.5 s cruising
  const auto z = trapezoidalDurations({{1, 1, 1}, {1, 1, 1}}, 0, 0, l, 0.05);
  CHECK(z == std::vector<double>{0.05});
  CHECK_THROWS_WITH(generateTrajectory({{0, 0, 0}}, {}, {}, l),
                    Catch::Contains("at least 2 waypoints (got 1)"));
  TimeAllocationConfig bad;
  bad.max_segment_length = -1;
  CHECK_THROWS_WITH(
      generateTrajectory({{0, 0, 0}, {1, 0, 0}}, {}, {}, l, bad),
      Catch::Contains("TimeAllocationConfig.max_segment_length must be finite and > 0 m (got -1)"));
  DynamicLimits bad_limits;
  bad_limits.max_velocity = 0;
  CHECK_THROWS_WITH(bad_limits.validate(), Catch::Contains("DynamicLimits.max_velocity"));
}

TEST_CASE("Time allocation: the corner speed and the refinement's bounds are TimeAllocationConfig's") {
  const DynamicLimits l;
  // A reversal (cos θ = −1) slows to the floor: corner_speed_fraction · v_m.
  const std::vector<Eigen::Vector3d> reversal{{0, 0, 0}, {2, 0, 0}, {0, 0, 0}};
  const auto sum = [](const std::vector<double>& d) {
    double t = 0;
    for (double x : d) t += x;
    return t;
  };
  const auto floor02 = trapezoidalDurations(reversal, 0, 0, l, 0.05);
  CHECK(floor02 ==
        trapezoidalDurations(reversal, 0, 0, l, 0.05, TimeAllocationConfig{}.corner_speed_fraction));
  const auto floor05 = trapezoidalDurations(reversal, 0, 0, l, 0.05, 0.5);
  CHECK(sum(floor05) < sum(floor02) - 0.1);
  CHECK_THROWS_WITH(trapezoidalDurations(reversal, 0, 0, l, 0.05, 0.0),
                    "trapezoidalDurations: corner_speed_fraction must be in (0, 1] (got 0)");
  // generateTrajectory takes the fraction from its config.
  TimeAllocationConfig c;
  c.refine = false;
  const auto slow = generateTrajectory(reversal, {}, {}, l, c);
  c.corner_speed_fraction = 0.5;
  const auto fast = generateTrajectory(reversal, {}, {}, l, c);
  REQUIRE(slow.ok());
  REQUIRE(fast.ok());
  CHECK(fast.initial_duration < slow.initial_duration);
  TimeAllocationConfig bad;
  bad.corner_speed_fraction = 1.5;
  CHECK_THROWS_WITH(bad.validate(), "TimeAllocationConfig.corner_speed_fraction must be in (0, 1] (got 1.5)");
  bad = {};
  bad.refine_log_range = 0;
  CHECK_THROWS_WITH(bad.validate(), "TimeAllocationConfig.refine_log_range must be finite and > 0 (got 0)");
  bad = {};
  bad.refine_initial_step = 3.0;
  CHECK_THROWS_WITH(bad.validate(),
                    "TimeAllocationConfig.refine_initial_step must be in (0, refine_log_range] (got 3)");
  // The refinement searches within refine_log_range: a range of 1 % leaves it almost the trapezoid.
  const std::vector<Eigen::Vector3d> path{{0, 0, 0}, {3, 0, 0}, {3, 2, 0}, {0, 2, 1}};
  const auto wide = generateTrajectory(path, {}, {}, l);
  TimeAllocationConfig narrow;
  narrow.refine_log_range = 0.01;
  narrow.refine_initial_step = 0.005;
  const auto tight = generateTrajectory(path, {}, {}, l, narrow);
  REQUIRE(wide.ok());
  REQUIRE(tight.ok());
  CHECK(std::abs(tight.trajectory.duration() - wide.trajectory.duration()) > 1e-3);
}

TEST_CASE("Time allocation: repeated waypoints are merged, a single point is a hover") {
  const DynamicLimits l;
  const auto plain = generateTrajectory({{0, 0, 0}, {3, 0, 0}, {3, 2, 0}}, {}, {}, l);
  const auto repeated = generateTrajectory({{0, 0, 0}, {3, 0, 0}, {3, 0, 0}, {3, 2, 0}}, {}, {}, l);
  REQUIRE(repeated.ok());
  CHECK(repeated.trajectory.duration() == Approx(plain.trajectory.duration()));
  CHECK(repeated.leg_of_segment.back() == 2);  // legs keep their input numbering
  const auto hover = generateTrajectory({{1, 1, 1}, {1, 1, 1}}, {}, {}, l);
  REQUIRE(hover.ok());
  CHECK(hover.trajectory.maxVelocity() < 1e-12);
  CHECK(hover.trajectory.position(0.01).isApprox(Eigen::Vector3d(1, 1, 1)));
}

TEST_CASE("Time allocation: a start at the speed limit that no scale can fix fails in bounded time") {
  // Cruising at 0.996 m/s (v_m = 1) into a turn: every slower copy still overshoots v_m leaving the
  // start, so the scale bracket never closes. Before max_time_scale the durations doubled 30 times and
  // the sampled check allocated gigabytes.
  const std::vector<Eigen::Vector3d> w{{5.5010718603926998, 3.7944862644129858, 6.4818387330897034},
                                       {2.1563797098665889, 1.0705425124569279, 0.81644698587256881},
                                       {4.6895815631249569, 2.940205540295334, 3.211956353774172},
                                       {7.6319513544067963, 5.3379089224036136, 3.6253613304599406}};
  EndpointDerivatives start;
  start.velocity = {-0.1205125479561775, 0.58763940326900732, -0.79220050294080924};
  start.acceleration = {-0.070443468199714809, 0.17897208967122147, -0.15721768496458371};
  const TrajectoryResult r = generateTrajectory(w, start, {}, DynamicLimits{});
  CHECK_FALSE(r.ok());
  CHECK(r.status == PlanStatus::Infeasible);
  CHECK(r.message.find("max_time_scale = 1000") != std::string::npos);
  CHECK(r.scaling_iterations <= TimeAllocationConfig{}.max_scaling_iterations);
  TimeAllocationConfig bad;
  bad.max_time_scale = 1.0;
  CHECK_THROWS_WITH(bad.validate(), "TimeAllocationConfig.max_time_scale must be finite and > 1 (got 1)");
}
