#include "glassnav/geometry/ransac.hpp"

#include "glassnav/error.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace glassnav;

namespace {
// Points on a random plane with σ noise plus a share of gross outliers.
std::vector<Eigen::Vector3d> noisyPlane(std::mt19937_64& rng, const Plane& plane, int n, double sigma,
                                        double outlier_share) {
  const PlaneFrame f = PlaneFrame::fromPlane(plane, Eigen::Vector3d::Zero());
  std::uniform_real_distribution<double> in(-1.5, 1.5);
  std::normal_distribution<double> noise(0, sigma);
  std::uniform_real_distribution<double> box(-2, 2);
  std::uniform_real_distribution<double> coin(0, 1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) {
    if (coin(rng) < outlier_share)
      pts.push_back(f.origin + Eigen::Vector3d(box(rng), box(rng), box(rng)));
    else
      pts.push_back(f.to3d(Eigen::Vector2d(in(rng), in(rng))) + noise(rng) * f.normal);
  }
  return pts;
}
}  // namespace

TEST_CASE("fitPlaneRansac recovers noisy planes with 30% outliers over 100 seeds") {
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0, 1);
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Plane truth = Plane::fromPointNormal(Eigen::Vector3d(g(rng), g(rng), g(rng)), n);
    const auto pts = noisyPlane(rng, truth, 500, 0.01, 0.3);
    RansacConfig cfg;
    cfg.seed = seed;
    const PlaneFit fit = fitPlaneRansac(pts, cfg);
    INFO("seed " << seed);
    REQUIRE(fit.ok());
    CHECK(unsignedAngle(fit.plane.normal, truth.normal) < 1.0 * M_PI / 180.0);
    const double offset = fit.plane.normal.dot(truth.normal) > 0 ? fit.plane.offset : -fit.plane.offset;
    CHECK(std::abs(offset - truth.offset) < 0.01);
    CHECK(fit.inlier_ratio > 0.6);
    CHECK(fit.rms < 0.02);
  }
}

TEST_CASE("fitPlaneRansac is reproducible for a seed") {
  std::mt19937_64 rng(3);
  const auto pts = noisyPlane(rng, Plane::fromPointNormal({0, 0, 1}, {0, 1, 1}), 300, 0.01, 0.3);
  RansacConfig cfg;
  cfg.seed = 42;
  const PlaneFit a = fitPlaneRansac(pts, cfg), b = fitPlaneRansac(pts, cfg);
  CHECK(a.inliers == b.inliers);
  CHECK(a.plane.normal == b.plane.normal);
}

TEST_CASE("fitPlaneRansac fails cleanly on degenerate input") {
  CHECK(fitPlaneRansac({}).status == PlaneFitStatus::TooFewPoints);
  CHECK(fitPlaneRansac({{0, 0, 0}, {1, 0, 0}}).status == PlaneFitStatus::TooFewPoints);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.1 * i, 0.2 * i, 0.0);
  CHECK(fitPlaneRansac(line).status == PlaneFitStatus::Collinear);
  std::vector<Eigen::Vector3d> same(20, Eigen::Vector3d(1, 2, 3));
  CHECK_FALSE(fitPlaneRansac(same).ok());
  std::vector<Eigen::Vector3d> nan = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {NAN, 0, 0}};
  CHECK(fitPlaneRansac(nan).status == PlaneFitStatus::NonFinite);
  CHECK(fitPlaneLeastSquares(line).status == PlaneFitStatus::Collinear);
  CHECK(std::string(toString(PlaneFitStatus::Collinear)) == "collinear");
}

TEST_CASE("fitPlaneLeastSquares is exact on exact points") {
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  const PlaneFit fit = fitPlaneLeastSquares(pts);
  REQUIRE(fit.ok());
  CHECK(unsignedAngle(fit.plane.normal, Eigen::Vector3d::UnitZ()) < 1e-9);
  CHECK(fit.rms < 1e-12);
}

TEST_CASE("RansacConfig validation names the field and value") {
  RansacConfig cfg;
  cfg.inlier_threshold = -1;
  CHECK_THROWS_WITH(cfg.validate(), "RansacConfig.inlier_threshold must be > 0 m (got -1)");
  cfg = {};
  cfg.confidence = 1.5;
  CHECK_THROWS_WITH(fitPlaneRansac({{0, 0, 0}}, cfg), "RansacConfig.confidence must be in (0, 1) (got 1.5)");
  cfg = {};
  cfg.max_iterations = 0;
  CHECK_THROWS_AS(cfg.validate(), Error);
}
