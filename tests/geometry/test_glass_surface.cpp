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

TEST_CASE("GlassSurface::withoutCloud keeps every field but the point cloud") {
  GlassSurface s;
  s.id = 7;
  s.state = SurfaceState::Unresolved;
  s.centroid = Eigen::Vector3d(1, 2, 3);
  s.normal = Eigen::Vector3d::UnitY();
  s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(s.centroid, s.normal), s.centroid);
  s.polygon = {{0, 0}, {1, 0}, {1, 1}};
  s.cloud = {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 4)};
  s.support_points = 40;
  s.observations = 5;
  s.confidence = 0.7;
  s.truncated = true;
  const GlassSurface light = s.withoutCloud();
  CHECK(light.cloud.empty());
  CHECK(light.id == 7);
  CHECK(light.state == SurfaceState::Unresolved);
  CHECK(light.centroid == s.centroid);
  CHECK(light.normal == s.normal);
  CHECK(light.frame.origin == s.frame.origin);
  CHECK(light.frame.u == s.frame.u);
  CHECK(light.polygon == s.polygon);
  CHECK(light.support_points == 40);
  CHECK(light.observations == 5);
  CHECK(light.confidence == 0.7);
  CHECK(light.truncated);
}
