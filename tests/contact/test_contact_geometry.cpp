#include "glassnav/contact/contact_geometry.hpp"
#include "glassnav/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace glassnav;

TEST_CASE("default tips: 0.35 m ahead, 0.10 m left and right, past the 0.25 m safety sphere",
          "[contact][geometry]") {
  ContactGeometry g;
  REQUIRE(g.modules() == 2);
  CHECK(g.tip(0).isApprox(Eigen::Vector3d(0.35, 0.10, 0.0)));
  CHECK(g.tip(1).isApprox(Eigen::Vector3d(0.35, -0.10, 0.0)));
  CHECK(g.reach() == Approx(std::hypot(0.35, 0.10)));
  CHECK(g.reach() > 0.25);
}

TEST_CASE("contactPoint: analytic poses", "[contact][geometry]") {
  ContactGeometry g;
  CHECK(g.contactPoint(Eigen::Isometry3d::Identity(), 0).isApprox(Eigen::Vector3d(0.35, 0.10, 0.0)));
  // Yaw +90°: body x points to world y, body y (left) to world −x.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(1.0, 2.0, 1.5));
  T.rotate(Eigen::AngleAxisd(std::acos(-1.0) / 2, Eigen::Vector3d::UnitZ()));
  CHECK(g.contactPoint(T, 0).isApprox(Eigen::Vector3d(1.0 - 0.10, 2.0 + 0.35, 1.5), 1e-12));
  CHECK(g.contactPoint(T, 1).isApprox(Eigen::Vector3d(1.0 + 0.10, 2.0 + 0.35, 1.5), 1e-12));
  // Both tips on one pane: their midpoint, straight ahead.
  CHECK(g.contactPoint(T, {0, 1}).isApprox(Eigen::Vector3d(1.0, 2.35, 1.5), 1e-12));
}

TEST_CASE("property: the contact point is at the tip's distance from the body, along its direction",
          "[contact][geometry]") {
  const std::uint32_t seed = 5;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  ContactGeometry g;
  for (int i = 0; i < 200; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    T.rotate(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized());
    for (int m = 0; m < 2; ++m) {
      const Eigen::Vector3d p = g.contactPoint(T, m);
      CHECK((p - T.translation()).norm() == Approx(g.tip(m).norm()));
      CHECK((T.inverse() * p).isApprox(g.tip(m), 1e-9));
    }
  }
}

TEST_CASE("ContactGeometry errors name the module, field and value", "[contact][geometry]") {
  ContactGeometry g;
  CHECK_THROWS_WITH(g.tip(2), "ContactGeometry module is out of range (got 2)");
  CHECK_THROWS_WITH(g.contactPoint(Eigen::Isometry3d::Identity(), -1),
                    "ContactGeometry module is out of range (got -1)");
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(g.contactPoint(bad, 0), Catch::Contains("T_world_body is not finite"));
  ContactGeometryConfig c;
  c.tips.clear();
  CHECK_THROWS_WITH(ContactGeometry(c), "ContactGeometryConfig.tips size must be in [1, 16] (got 0)");
  c.tips = {Eigen::Vector3d(0.3, std::numeric_limits<double>::infinity(), 0)};
  CHECK_THROWS_WITH(ContactGeometry(c), Catch::StartsWith("ContactGeometryConfig.tips[0] must be finite"));
}
