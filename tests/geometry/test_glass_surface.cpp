#include "glassnav/geometry/glass_surface.hpp"

#include "glassnav/error.hpp"
#include "random_polygons.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;

TEST_CASE("surface state names round trip") {
  for (auto s : {SurfaceState::Potential, SurfaceState::Confirmed, SurfaceState::Invalidated,
                 SurfaceState::Unresolved})
    CHECK(surfaceStateFromString(toString(s)) == s);
  CHECK_THROWS_WITH(surfaceStateFromString("open"), Catch::StartsWith("unknown surface state 'open'"));
}

TEST_CASE("samplePolygonCloud: grid points inside, all on the plane, count ~ area / res²") {
  const PlaneFrame f = PlaneFrame::fromPlane(Plane::fromPointNormal({2, 0, 1}, {1, 0, 0}), {2, 0, 1});
  const Polygon2 poly = test::rect(-0.6, -0.5, 0.6, 0.5);
  const auto cloud = samplePolygonCloud(f, poly, 0.1);
  CHECK(cloud.size() == 4 + 12 * 10);
  for (const auto& p : cloud) {
    CHECK(std::abs(p.x() - 2.0) < 1e-12);
    CHECK(distanceToPolygon(poly, f.to2d(p)) < 1e-9);
  }
  CHECK_THROWS_AS(samplePolygonCloud(f, poly, 0.0), Error);
  CHECK(samplePolygonCloud(f, {{0, 0}, {1, 0}}, 0.1).size() == 2);
}

TEST_CASE("normalToward orients the stored normal toward a viewpoint") {
  GlassSurface s;
  s.centroid = {1, 0, 0};
  s.normal = {1, 0, 0};
  CHECK(s.normalToward({0, 0, 0}).isApprox(Eigen::Vector3d(-1, 0, 0)));
  CHECK(s.normalToward({3, 0, 0}).isApprox(Eigen::Vector3d(1, 0, 0)));
}
