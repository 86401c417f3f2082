#include "glassnav/planning/min_snap.hpp"

#include "glassnav/error.hpp"
#include "planning_helpers.hpp"

#include <Eigen/LU>
#include <catch2/catch.hpp>

#include <random>

using namespace glassnav;
using glassnav::test::randomProblem;

namespace {

double falling(int n, int k) {
  double f = 1;
  for (int i = 0; i < k; ++i) f *= n - i;
  return f;
}

// Dense reference: min Σ ∫ snap² over all 8M coefficients per axis subject to the waypoint positions,
// C¹…C³ continuity at interior waypoints and the end velocities/accelerations, as one KKT system. Only
// C³ is imposed: the optimum over such splines is C⁶ by itself, so this is an independent check.
double referenceSnapCost(const std::vector<Eigen::Vector3d>& w, const std::vector<double>& T,
                         const EndpointDerivatives& s, const EndpointDerivatives& e) {
  const int m = static_cast<int>(T.size()), nv = 8 * m;
  const int nc = 2 * m + 3 * (m - 1) + 4;
  auto row = [](int order, double t) {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(8);
    for (int n = order; n < 8; ++n) r(n) = falling(n, order) * std::pow(t, n - order);
    return r;
  };
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(nv, nv), a = Eigen::MatrixXd::Zero(nc, nv);
  for (int i = 0; i < m; ++i)
    for (int k = 4; k < 8; ++k)
      for (int l = 4; l < 8; ++l)
        q(8 * i + k, 8 * i + l) = falling(k, 4) * falling(l, 4) * std::pow(T[i], k + l - 7) / (k + l - 7);
  double cost = 0;
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(nc);
    int c = 0;
    for (int i = 0; i < m; ++i) {
      a.block(c, 8 * i, 1, 8) = row(0, 0);
      b(c++) = w[i](axis);
      a.block(c, 8 * i, 1, 8) = row(0, T[i]);
      b(c++) = w[i + 1](axis);
    }
    for (int i = 0; i + 1 < m; ++i)
      for (int d = 1; d <= 3; ++d) {
        a.block(c, 8 * i, 1, 8) = row(d, T[i]);
        a.block(c++, 8 * (i + 1), 1, 8) = -row(d, 0);
      }
    a.block(c, 0, 1, 8) = row(1, 0);
    b(c++) = s.velocity(axis);
    a.block(c, 0, 1, 8) = row(2, 0);
    b(c++) = s.acceleration(axis);
    a.block(c, 8 * (m - 1), 1, 8) = row(1, T[m - 1]);
    b(c++) = e.velocity(axis);
    a.block(c, 8 * (m - 1), 1, 8) = row(2, T[m - 1]);
    b(c++) = e.acceleration(axis);
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nv + nc, nv + nc);
    kkt.topLeftCorner(nv, nv) = 2 * q;
    kkt.topRightCorner(nv, nc) = a.transpose();
    kkt.bottomLeftCorner(nc, nv) = a;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + nc);
    rhs.tail(nc) = b;
    const Eigen::VectorXd x = kkt.fullPivLu().solve(rhs).head(nv);
    cost += x.dot(q * x);
  }
  return cost;
}

}  // namespace

TEST_CASE("MinSnapTrajectory: waypoints met exactly and derivatives 1..6 continuous, seeded sweep") {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const auto p = randomProblem(rng, 1 + trial % 12);
    const auto traj = MinSnapTrajectory::solve(p.waypoints, p.durations, p.start, p.end);
    REQUIRE(traj.segments().size() == p.durations.size());
    double t = 0;
    for (size_t i = 0; i < p.waypoints.size(); ++i) {
      CHECK((traj.position(t) - p.waypoints[i]).norm() < 1e-9 * (1 + p.waypoints[i].norm()));
      if (i + 1 < p.waypoints.size()) t += p.durations[i];
    }
    for (size_t i = 0; i + 1 < traj.segments().size(); ++i) {
      const auto& a = traj.segments()[i];
      const auto& b = traj.segments()[i + 1];
      for (int order = 0; order <= 6; ++order) {
        Eigen::Vector3d left = Eigen::Vector3d::Zero(),
                        right = falling(order, order) * b.coefficients.col(order);
        for (int k = order; k < 8; ++k)
          left += falling(k, order) * std::pow(a.duration, k - order) * a.coefficients.col(k);
        INFO("trial " << trial << " waypoint " << i + 1 << " order " << order);
        CHECK((left - right).norm() <= 1e-6 * (1 + left.norm()));
      }
    }
    CHECK((traj.velocity(0) - p.start.velocity).norm() < 1e-9);
    CHECK((traj.acceleration(0) - p.start.acceleration).norm() < 1e-9);
    CHECK((traj.velocity(traj.duration()) - p.end.velocity).norm() < 1e-7);
    CHECK((traj.acceleration(traj.duration()) - p.end.acceleration).norm() < 1e-7);
    // Natural boundary condition of the free jerk.
    CHECK(traj.snap(0).norm() < 1e-6 * (1 + traj.snap(0.5 * p.durations[0]).norm()));
  }
}

TEST_CASE("MinSnapTrajectory: snap cost equals a dense KKT reference within 1e-6, seeded sweep") {
  std::mt19937_64 rng(2024);
  for (int trial = 0; trial < 30; ++trial) {
    const auto p = randomProblem(rng, 1 + trial % 10);
    const auto traj = MinSnapTrajectory::solve(p.waypoints, p.durations, p.start, p.end);
    const double reference = referenceSnapCost(p.waypoints, p.durations, p.start, p.end);
    INFO("trial " << trial << " segments " << p.durations.size());
    CHECK(traj.snapCost() == Approx(reference).epsilon(1e-6));
  }
}

TEST_CASE("MinSnapTrajectory: a long problem (50 segments) matches the dense KKT reference within 1e-6") {
  // Long enough that nearly every row of the banded system goes through the block path of the solver.
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 2; ++trial) {
    const auto p = randomProblem(rng, 50);
    const auto traj = MinSnapTrajectory::solve(p.waypoints, p.durations, p.start, p.end);
    INFO("trial " << trial);
    CHECK(traj.snapCost() ==
          Approx(referenceSnapCost(p.waypoints, p.durations, p.start, p.end)).epsilon(1e-6));
    double t = 0;
    for (size_t i = 0; i < p.waypoints.size(); ++i) {
      CHECK((traj.position(t) - p.waypoints[i]).norm() < 1e-9 * (1 + p.waypoints[i].norm()));
      if (i < p.durations.size()) t += p.durations[i];
    }
  }
}

TEST_CASE("MinSnapTrajectory: rest-to-rest time scaling law, snap(sT) = s^-7 snap(T)") {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    auto p = randomProblem(rng, 1 + trial);
    p.start = p.end = EndpointDerivatives{};
    const auto base = MinSnapTrajectory::solve(p.waypoints, p.durations);
    for (double s : {0.5, 1.7}) {
      std::vector<double> scaled = p.durations;
      for (double& d : scaled) d *= s;
      const auto traj = MinSnapTrajectory::solve(p.waypoints, scaled);
      CHECK(traj.snapCost() == Approx(base.snapCost() * std::pow(s, -7)).epsilon(1e-8));
      CHECK((traj.position(0.3 * s) - base.position(0.3)).norm() < 1e-8);
      CHECK(traj.maxVelocity(0.01 * s) == Approx(base.maxVelocity(0.01) / s).epsilon(1e-8));
    }
  }
}

TEST_CASE("MinSnapTrajectory: constant velocity line is reproduced with zero snap") {
  const std::vector<Eigen::Vector3d> w{{0, 0, 1}, {1, 0.5, 1}, {2, 1, 1}, {3, 1.5, 1}};
  EndpointDerivatives s, e;
  s.velocity = e.velocity = Eigen::Vector3d(0.5, 0.25, 0);
  const auto traj = MinSnapTrajectory::solve(w, {2, 2, 2}, s, e);
  CHECK(traj.snapCost() == Approx(0).margin(1e-18));
  for (double t = 0; t <= 6; t += 0.37) CHECK((traj.position(t) - (w[0] + t * s.velocity)).norm() < 1e-9);
  CHECK(traj.length() == Approx((w[3] - w[0]).norm()).epsilon(1e-9));
}

TEST_CASE(
    "MinSnapTrajectory: solve into a reused trajectory and workspace is bit-identical, any size order") {
  std::mt19937_64 rng(7);
  MinSnapTrajectory out;
  MinSnapWorkspace workspace;
  out.setYaw(YawProfile::constant(0.5, 1.0));
  for (int segments : {5, 1, 12, 12, 3, 30}) {
    const auto p = randomProblem(rng, segments);
    const auto fresh = MinSnapTrajectory::solve(p.waypoints, p.durations, p.start, p.end);
    MinSnapTrajectory::solve(p.waypoints, p.durations, p.start, p.end, out, workspace);
    REQUIRE(out.segments().size() == fresh.segments().size());
    CHECK_FALSE(out.yawProfile().has_value());
    CHECK(out.duration() == fresh.duration());
    for (size_t i = 0; i < fresh.segments().size(); ++i) {
      CHECK(out.segments()[i].duration == fresh.segments()[i].duration);
      CHECK(out.segments()[i].coefficients == fresh.segments()[i].coefficients);
      CHECK(out.segmentStart(i) == fresh.segmentStart(i));
    }
  }
  const auto p = randomProblem(rng, 4);
  std::vector<double> bad = p.durations;
  bad[2] = -1.0;
  CHECK_THROWS_AS(MinSnapTrajectory::solve(p.waypoints, bad, p.start, p.end, out, workspace), Error);
}

TEST_CASE(
    "MinSnapTrajectory: unit Hermite snap matrix is symmetric positive semidefinite with cubic null space") {
  const auto& h = detail::unitHermiteSnapCost();
  CHECK((h - h.transpose()).norm() < 1e-9);
  // End derivatives of t³: (0,0,0,6, 1,3,6,6) have zero snap.
  Eigen::Matrix<double, 8, 1> cubic;
  cubic << 0, 0, 0, 6, 1, 3, 6, 6;
  CHECK((h * cubic).norm() < 1e-6);
  Eigen::Matrix<double, 8, 1> quartic;  // t⁴: snap 24 → ∫ 576 = 576
  quartic << 0, 0, 0, 0, 1, 4, 12, 24;
  CHECK(quartic.dot(h * quartic) == Approx(576.0));
}

TEST_CASE("MinSnapTrajectory: the unit Hermite tables are the inverse of the end map and its snap cost") {
  // Recomputed as the library once did at run time: the end map A (rows: derivatives 0..3 at τ = 0,
  // then at τ = 1), its FullPivLU inverse, and H = A⁻ᵀ Q A⁻¹ symmetrised.
  Eigen::Matrix<double, 8, 8> a = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 8> q = Eigen::Matrix<double, 8, 8>::Zero();
  auto falling = [](int n, int k) {
    double f = 1.0;
    for (int i = 0; i < k; ++i) f *= n - i;
    return f;
  };
  for (int k = 0; k < 4; ++k)
    for (int n = k; n < 8; ++n) {
      a(k, n) = n == k ? falling(n, k) : 0.0;  // at τ = 0 only the τ^k term survives
      a(4 + k, n) = falling(n, k);             // at τ = 1 every power is 1
    }
  for (int i = 4; i < 8; ++i)
    for (int j = 4; j < 8; ++j) q(i, j) = falling(i, 4) * falling(j, 4) / (i + j - 7);
  const Eigen::Matrix<double, 8, 8> inv = a.fullPivLu().inverse();
  const Eigen::Matrix<double, 8, 8> r = inv.transpose() * q * inv;
  const Eigen::Matrix<double, 8, 8> h = 0.5 * (r + r.transpose());
  // Bit-identical on x86-64 with SSE2 (where the tables were taken); elsewhere round-off may differ.
  CHECK((detail::unitHermiteInverse() - inv).cwiseAbs().maxCoeff() <= 1e-12 * inv.cwiseAbs().maxCoeff());
  CHECK((detail::unitHermiteSnapCost() - h).cwiseAbs().maxCoeff() <= 1e-12 * h.cwiseAbs().maxCoeff());
  CHECK((a * detail::unitHermiteInverse() - Eigen::Matrix<double, 8, 8>::Identity()).norm() < 1e-9);
#if defined(__x86_64__) && !defined(__FMA__)
  CHECK(detail::unitHermiteInverse() == inv);
  CHECK(detail::unitHermiteSnapCost() == h);
#endif
}

TEST_CASE("MinSnapTrajectory: evaluation, locate and sampling") {
  PolynomialSegment a, b;
  a.duration = 1;
  a.coefficients.col(2) = Eigen::Vector3d(1, 0, 0);  // x = t²
  b.duration = 2;
  b.coefficients.col(0) = Eigen::Vector3d(1, 0, 0);
  b.coefficients.col(1) = Eigen::Vector3d(2, 0, 0);
  const MinSnapTrajectory traj({a, b});
  CHECK(traj.duration() == Approx(3));
  CHECK(traj.locate(0.5).first == 0);
  CHECK(traj.locate(1.0).first == 1);
  CHECK(traj.locate(99).second == Approx(2));
  CHECK(traj.position(2.0).x() == Approx(3.0));
  CHECK(traj.acceleration(0.5).x() == Approx(2.0));
  CHECK(traj.maxVelocity() == Approx(2.0));
  CHECK(traj.maxAcceleration() == Approx(2.0));
  CHECK(traj.length() == Approx(5.0));
  CHECK(traj.position(-1).isApprox(Eigen::Vector3d::Zero()));
  CHECK(traj.yaw(1.0) == 0.0);
}

TEST_CASE("MinSnapTrajectory: invalid input names the problem") {
  const std::vector<Eigen::Vector3d> w{{0, 0, 0}, {1, 0, 0}};
  CHECK_THROWS_WITH(MinSnapTrajectory::solve({w[0]}, {}), Catch::Contains("at least 2 waypoints (got 1)"));
  CHECK_THROWS_WITH(MinSnapTrajectory::solve(w, {1, 1}), Catch::Contains("need 1 durations (got 2)"));
  CHECK_THROWS_WITH(MinSnapTrajectory::solve(w, {0.0}),
                    Catch::Contains("duration 0 must be finite and > 0 s (got 0)"));
  CHECK_THROWS_WITH(MinSnapTrajectory::solve({w[0], Eigen::Vector3d(NAN, 0, 0)}, {1}),
                    Catch::Contains("waypoint 1 is not finite"));
  CHECK_THROWS_WITH(MinSnapTrajectory().position(0), Catch::Contains("empty"));
  const auto traj = MinSnapTrajectory::solve(w, {1});
  CHECK_THROWS_WITH(traj.derivative(0, 8), Catch::Contains("order must be in [0, 7] (got 8)"));
}
