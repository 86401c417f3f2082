// A navigator over the caller's own map and detector (NavigatorParts): it plans in that map, sees what
// the caller writes into it between steps, and runs the caller's detector.
#include "glassnav/error.hpp"
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using namespace glassnav::test;

namespace {

const AxisAlignedBox kGivenHall{Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(9, 3, 2.4)};

}  // namespace

TEST_CASE("the navigator plans in the caller's map and sees the caller's writes") {
  NavigatorConfig config = testConfig(kGivenHall);
  VolumetricMapConfig mc = config.volumetric;
  mc.resolution = 0.05;  // the caller's map brings its own config
  auto map = std::make_shared<VolumetricMap>(mc);
  Navigator nav(testIntrinsics(), config, NavigatorParts{map, nullptr});
  CHECK(&nav.volumetricMap() == map.get());
  CHECK(nav.config().volumetric.resolution == 0.05);

  Flight f(nav, Eigen::Vector3d(0, 0, 1.2));
  nav.setGoal(Eigen::Vector3d(6, 0, 1.2));
  // Half way, the caller's other sensor maps a wall across the hall with one gap at y ∈ [1.6, 2.6].
  bool written = false;
  f.before_step = [&](Flight& fl) {
    if (written || fl.state.position.x() < 1.0) return;
    std::vector<Eigen::Vector3d> wall;
    for (const auto& [lo, hi] : {std::pair<Eigen::Vector3d, Eigen::Vector3d>{{3.0, -3.0, 0.0}, {3.1, 1.6, 2.4}},
                                 {{3.0, 2.6, 0.0}, {3.1, 3.0, 2.4}}}) {
      const auto pts = boxSurfacePoints(lo, hi);
      wall.insert(wall.end(), pts.begin(), pts.end());
    }
    const long before = map->revision();
    map->insertGlassPoints(wall);
    CHECK(map->revision() > before);
    written = true;
  };
  REQUIRE(f.runToEnd(120.0));
  CHECK(written);
  CHECK(f.command.mode == NavigatorMode::Reached);
  CHECK(nav.stats().collision_replans >= 1);
  // It went through the gap, never through the wall.
  for (size_t i = 1; i < f.positions.size(); ++i) {
    const Eigen::Vector3d& a = f.positions[i - 1];
    const Eigen::Vector3d& b = f.positions[i];
    if ((a.x() - 3.05) * (b.x() - 3.05) > 0 || a.x() == b.x()) continue;
    const double y = a.y() + (b.y() - a.y()) * ((3.05 - a.x()) / (b.x() - a.x()));
    CHECK(y > 1.6);
    CHECK(y < 2.6);
  }
}

TEST_CASE("the caller's detector is used, and must match the intrinsics") {
  NavigatorConfig config = testConfig(kGivenHall);
  GlassDetectorConfig dc;
  dc.min_depth = 0.35;
  auto detector = std::make_shared<GlassDetector>(testIntrinsics(), dc);
  Navigator nav(testIntrinsics(), config, NavigatorParts{nullptr, detector});
  CHECK(&nav.detector() == detector.get());
  CHECK(nav.config().detector.min_depth == 0.35);
  PinholeIntrinsics other = testIntrinsics();
  other.fx *= 2;
  CHECK_THROWS_WITH(Navigator(other, config, NavigatorParts{nullptr, detector}),
                    Catch::Contains("intrinsics") && Catch::Contains("differ"));
}
