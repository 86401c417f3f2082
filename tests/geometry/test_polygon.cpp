#include "glassnav/geometry/polygon.hpp"

#include "random_polygons.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace glassnav;
using glassnav::test::rect;

TEST_CASE("convexHull of a square with interior and collinear points") {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}, {0.5, 1.5}, {2, 2}};
  const Polygon2 hull = convexHull(pts);
  REQUIRE(hull.size() == 4);
  CHECK(signedArea(hull) == Approx(4.0));
}

TEST_CASE("convexHull degenerate inputs give fewer than 3 vertices") {
  CHECK(convexHull({}).empty());
  CHECK(convexHull({{1, 1}, {1, 1}}).size() == 1);
  CHECK(convexHull({{0, 0}, {1, 1}, {2, 2}, {3, 3}}).size() == 2);
  CHECK(convexHull({{0, 0}, {NAN, 1}, {1, 0}}).size() == 2);
}

TEST_CASE("area and area centroid: analytic shapes") {
  const Polygon2 sq = rect(1, 2, 3, 6);
  CHECK(area(sq) == Approx(8.0));
  CHECK(areaCentroid(sq).isApprox(Eigen::Vector2d(2, 4)));
  const Polygon2 tri = {{0, 0}, {3, 0}, {0, 3}};
  CHECK(area(tri) == Approx(4.5));
  CHECK(areaCentroid(tri).isApprox(Eigen::Vector2d(1, 1)));
  // L shape: the area centroid differs from the vertex mean, which hull vertex clusters pull.
  const Polygon2 L = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  CHECK(area(L) == Approx(3.0));
  CHECK(areaCentroid(L).isApprox(Eigen::Vector2d(5.0 / 6.0, 5.0 / 6.0)));
  Polygon2 cw = sq;
  std::reverse(cw.begin(), cw.end());
  CHECK(signedArea(cw) == Approx(-8.0));
  CHECK(signedArea(counterClockwise(cw)) == Approx(8.0));
  CHECK(areaCentroid(cw).isApprox(Eigen::Vector2d(2, 4)));
}

TEST_CASE("degenerate polygons have defined results") {
  const Polygon2 seg = {{0, 0}, {1, 0}, {2, 0}};
  CHECK(isDegenerate(seg));
  CHECK(area(seg) == 0.0);
  CHECK(areaCentroid(seg).isApprox(Eigen::Vector2d(1, 0)));
  CHECK_FALSE(contains(seg, {1, 0}));
  CHECK(areaCentroid({}).isZero());
  CHECK(clipConvex(seg, rect(0, 0, 1, 1)).empty());
}

TEST_CASE("boundingBox holds every vertex and touches the extreme ones") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    Polygon2 p;
    for (int i = 0; i < 3 + trial % 7; ++i) p.emplace_back(u(rng), u(rng));
    const Eigen::AlignedBox2d box = boundingBox(p);
    double lo_x = 1e9, hi_y = -1e9;
    for (const Eigen::Vector2d& q : p) {
      CHECK(box.contains(q));
      lo_x = std::min(lo_x, q.x()), hi_y = std::max(hi_y, q.y());
    }
    CHECK(box.min().x() == lo_x);
    CHECK(box.max().y() == hi_y);
  }
  CHECK(boundingBox(Polygon2{}).isEmpty());
}

TEST_CASE("contains and distanceToPolygon") {
  const Polygon2 sq = rect(0, 0, 1, 1);
  CHECK(contains(sq, {0.5, 0.5}));
  CHECK(contains(sq, {1.0, 0.5}));  // boundary counts as inside
  CHECK_FALSE(contains(sq, {1.5, 0.5}));
  CHECK(distanceToPolygon(sq, {0.5, 0.5}) == 0.0);
  CHECK(distanceToPolygon(sq, {1.5, 0.5}) == Approx(0.5));
  CHECK(distanceToPolygon(sq, {2, 2}) == Approx(std::sqrt(2.0)));
  CHECK(distanceToBoundary(sq, {0.5, 0.4}) == Approx(0.4));
  const Polygon2 L = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  CHECK_FALSE(contains(L, {1.5, 1.5}));
  CHECK(contains(L, {0.5, 1.5}));
}

TEST_CASE("simplify drops near-duplicate and near-collinear vertices, keeps shape") {
  Polygon2 p = {{0, 0}, {0.5, 0.0005}, {1, 0}, {1, 1}, {1.0001, 1.0001}, {0, 1}};
  const Polygon2 s = simplify(p, 0.01);
  CHECK(s.size() == 4);
  CHECK(area(s) == Approx(1.0).epsilon(1e-3));
  const Polygon2 tri = {{0, 0}, {1, 0}, {0, 1}};
  CHECK(simplify(tri, 10.0).size() == 3);  // never below 3 vertices
}

TEST_CASE("simplify keeps a corner that a vertex on the edge just before it is close to") {
  // The vertex at (0.95, 0) lies on the edge 5 cm before the corner (1, 0): it goes, the corner stays,
  // in every rotation of the vertex order.
  const Polygon2 base = {{0, 0}, {0.5, 0}, {0.95, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (size_t r = 0; r < base.size(); ++r) {
    Polygon2 p(base.begin() + static_cast<long>(r), base.end());
    p.insert(p.end(), base.begin(), base.begin() + static_cast<long>(r));
    INFO("rotation " << r);
    const Polygon2 s = simplify(p, 0.1);
    CHECK(s.size() == 4);
    CHECK(area(s) == Approx(1.0).margin(1e-12));
  }
}

TEST_CASE("clipConvex gives exact overlap areas, also for a non-convex subject") {
  CHECK(area(clipConvex(rect(0, 0, 2, 2), rect(1, 1, 3, 3))) == Approx(1.0));
  CHECK(clipConvex(rect(0, 0, 1, 1), rect(2, 2, 3, 3)).empty());
  const Polygon2 L = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  CHECK(area(clipConvex(L, rect(0.5, 0.5, 2, 2))) == Approx(1.0 - 0.25 + 0.5 * 0.5 + 0.25));
  CHECK(isConvex(rect(0, 0, 1, 1)));
  CHECK_FALSE(isConvex(L));
}

TEST_CASE("random star polygons: centroid lies inside a convex hull, area matches hull for convex input") {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 50; ++i) {
    const Polygon2 p = test::randomStarPolygon(rng, {1, 2}, 12, 0.5, 1.5);
    const Polygon2 hull = convexHull(p);
    CHECK(area(hull) >= area(p) - 1e-12);
    CHECK(contains(hull, areaCentroid(p)));
    CHECK(area(convexHull(hull)) == Approx(area(hull)));
  }
}
