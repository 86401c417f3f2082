// The obstacle planner alone: every query names its obstacle set, and one query's set never leaks into
// the next.
#include "glassnav/navigation/obstacle_planner.hpp"
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using glassnav::test::paneAtX;

namespace {

struct World {
  VolumetricMap map;
  GlassSurfaceMap surfaces;
  World() : map(config()) {
    // A pane across the whole hall at x = 3: with it as an obstacle nothing passes.
    surfaces.integrate({paneAtX(3.0, -2.0, 2.0, 0.0, 2.4)});
  }
  static VolumetricMapConfig config() {
    VolumetricMapConfig c;
    c.bounds = {Eigen::Vector3d(-1, -2, 0), Eigen::Vector3d(7, 2, 2.4)};
    c.unknown_is_free = true;
    return c;
  }
};

}  // namespace

TEST_CASE("queries on different obstacle sets do not leak into each other") {
  World w;
  const int id = w.surfaces.surfaces().front().id;
  ObstaclePlanner planner(w.map, w.surfaces, 0.3, MotionPlannerConfig{});
  const Eigen::Vector3d near(3.1, 0.0, 1.2);
  CHECK_FALSE(planner.checker({id}).isFree(near));
  CHECK(planner.checker({}).isFree(near));
  CHECK_FALSE(planner.checker({id}).isFree(near));
  VehicleState start;
  start.position = Eigen::Vector3d(0.0, 0.0, 1.2);
  const Eigen::Vector3d goal(6.0, 0.0, 1.2);
  CHECK(planner.planTo({}, start, goal).ok());
  CHECK_FALSE(planner.planTo({id}, start, goal).ok());
  CHECK(planner.planTo({}, start, goal).ok());  // the set of the previous query is gone
  const ReplanResult straight = planner.planTo({}, start, goal);
  REQUIRE(straight.ok());
  CHECK(planner.firstCollision({id}, straight.trajectory));
  CHECK_FALSE(planner.firstCollision({}, straight.trajectory));
}

TEST_CASE("an outline given to the planner replaces the surface's polygon in every query") {
  // A pane seen in part (y in [-0.5, 0.5]) whose frame-extended outline reaches y = 1.5: the navigator
  // plans round the outline its committed-safe rule keeps clear of.
  VolumetricMapConfig c = World::config();
  VolumetricMap map(c);
  GlassSurfaceMap surfaces;
  surfaces.integrate({paneAtX(3.0, -0.5, 0.5, 0.5, 1.9)});
  const GlassSurface& s = surfaces.surfaces().front();
  ObstaclePlanner planner(map, surfaces, 0.3, MotionPlannerConfig{});
  const Eigen::Vector3d beside(3.0, 1.0, 1.2);  // 0.5 m beside the detected polygon
  CHECK(planner.checker({s.id}).isFree(beside));
  // Stretch the outline along world +y by 1 m (the frame's in-plane axes are arbitrary: go through 3D).
  Polygon2 extended;
  for (const auto& q : s.polygon) {
    Eigen::Vector3d w = s.frame.to3d(q);
    if (w.y() > 0) w.y() += 1.0;
    extended.push_back(s.frame.to2d(w));
  }
  planner.setOutline([&](const GlassSurface&) -> const Polygon2& { return extended; });
  CHECK_FALSE(planner.checker({s.id}).isFree(beside));
  CHECK(planner.checker({}).isFree(beside));
}
