#include "glassnav/geometry/polygon_ops.hpp"

#include "random_polygons.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace glassnav;
using glassnav::test::rect;

TEST_CASE("backend name is reported") {
  const std::string name = polygonBackend();
  CHECK((name == "CGAL" || name == "Boost"));
}

TEST_CASE("analytic intersection, union and IoU of squares") {
  const Polygon2 a = rect(0, 0, 2, 2);
  SECTION("offset") {
    const Polygon2 b = rect(1, 1, 3, 3);
    CHECK(intersectionArea(a, b) == Approx(1.0));
    CHECK(area(polygonUnion(a, b)) == Approx(7.0));
    CHECK(iou(a, b) == Approx(1.0 / 7.0));
  }
  SECTION("nested") {
    const Polygon2 b = rect(0.5, 0.5, 1.5, 1.5);
    CHECK(intersectionArea(a, b) == Approx(1.0));
    CHECK(area(polygonUnion(a, b)) == Approx(4.0));
    CHECK(iou(a, b) == Approx(0.25));
  }
  SECTION("disjoint: no overlap, union is the conservative hull") {
    const Polygon2 b = rect(3, 0, 4, 2);
    CHECK(intersectionArea(a, b) == 0.0);
    CHECK(iou(a, b) == 0.0);
    CHECK(area(polygonUnion(a, b)) == Approx(8.0));
  }
  SECTION("touching along an edge: union is one rectangle") {
    const Polygon2 b = rect(2, 0, 4, 2);
    CHECK(intersectionArea(a, b) == Approx(0.0).margin(1e-12));
    CHECK(iou(a, b) == Approx(0.0).margin(1e-12));
    CHECK(area(polygonUnion(a, b)) == Approx(8.0));
  }
  SECTION("identical") {
    CHECK(iou(a, a) == Approx(1.0));
    CHECK(area(polygonUnion(a, a)) == Approx(4.0));
  }
}

TEST_CASE("union of two overlapping rectangles is the exact cross shape") {
  const Polygon2 h = rect(0, 1, 3, 2);
  const Polygon2 v = rect(1, 0, 2, 3);
  const Polygon2 u = simplify(polygonUnion(h, v), 1e-9);
  CHECK(u.size() == 12);
  CHECK(signedArea(u) == Approx(5.0));
  CHECK(areaCentroid(u).isApprox(Eigen::Vector2d(1.5, 1.5)));
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 0), Eigen::Vector2d(2, 0),
        Eigen::Vector2d(2, 1), Eigen::Vector2d(3, 1)}) {
    bool found = false;
    for (const auto& p : u) found |= (p - corner).norm() < 1e-12;
    CHECK(found);
  }
}

TEST_CASE("union of overlapping rectangles at a corner is the exact L shape") {
  const Polygon2 u = simplify(polygonUnion(rect(0, 0, 2, 1), rect(0, 0, 1, 2)), 1e-9);
  CHECK(u.size() == 6);
  CHECK(area(u) == Approx(3.0));
}

TEST_CASE("union fills holes: a ring of rectangles becomes its outer boundary") {
  Polygon2 u = polygonUnion(rect(0, 0, 3, 1), rect(0, 0, 1, 3));
  u = polygonUnion(u, rect(2, 0, 3, 3));
  u = polygonUnion(u, rect(0, 2, 3, 3));
  CHECK(area(u) == Approx(9.0));  // the 1×1 hole in the middle is filled
}

TEST_CASE("degenerate polygons: overlap 0, union returns the other, never NaN") {
  const Polygon2 a = rect(0, 0, 1, 1);
  const Polygon2 seg = {{0, 0}, {1, 1}, {2, 2}};
  const Polygon2 few = {{0, 0}, {1, 0}};
  for (const auto& d : {seg, few, Polygon2{}}) {
    CHECK(iou(a, d) == 0.0);
    CHECK(iou(d, a) == 0.0);
    CHECK(intersectionArea(a, d) == 0.0);
    CHECK(area(polygonUnion(a, d)) == Approx(1.0));
  }
  // A self-intersecting bow tie is treated as its convex hull.
  const Polygon2 bowtie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  CHECK(iou(bowtie, a) == Approx(1.0));
}

TEST_CASE("seeded random properties: IoU(A,A)=1, symmetry, union area identity") {
  std::mt19937_64 rng(2025);
  std::uniform_real_distribution<double> off(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    INFO("case " << i);
    // Star polygons are non-convex, so the backend (not the convex clipping path) computes overlaps.
    const Polygon2 a = test::randomStarPolygon(rng, {0, 0}, 8 + i % 9, 0.5, 1.5);
    const Polygon2 b = test::randomStarPolygon(rng, {off(rng), off(rng)}, 8 + i % 7, 0.5, 1.5);
    CHECK(iou(a, a) == Approx(1.0).epsilon(1e-9));
    const double ab = iou(a, b), ba = iou(b, a);
    CHECK(ab == Approx(ba).epsilon(1e-9).margin(1e-12));
    CHECK(ab >= 0.0);
    CHECK(ab <= 1.0);
    const double inter = intersectionArea(a, b);
    CHECK(inter == Approx(intersectionArea(b, a)).epsilon(1e-9).margin(1e-12));
    CHECK(inter <= std::min(area(a), area(b)) * (1 + 1e-12));
    // Filling holes can only add area to a connected union.
    if (inter > 0) CHECK(area(polygonUnion(a, b)) + inter >= (area(a) + area(b)) * (1 - 1e-9));
  }
}

TEST_CASE("seeded random convex pairs: area(A∪B) + area(A∩B) = area(A) + area(B) within 1e-9") {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> pt(-1, 1), off(-1.2, 1.2);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    std::vector<Eigen::Vector2d> pa, pb;
    const Eigen::Vector2d shift(off(rng), off(rng));
    for (int k = 0; k < 16; ++k) {
      pa.emplace_back(pt(rng), pt(rng));
      pb.emplace_back(Eigen::Vector2d(pt(rng), pt(rng)) + shift);
    }
    const Polygon2 a = convexHull(pa), b = convexHull(pb);
    const double inter = intersectionArea(a, b);
    if (inter <= 1e-6) continue;  // disjoint pairs have a hull as union by definition
    ++checked;
    INFO("case " << i);
    const double lhs = area(polygonUnion(a, b)) + inter, rhs = area(a) + area(b);
    CHECK(lhs == Approx(rhs).epsilon(1e-9));
    CHECK(iou(a, b) == Approx(iou(b, a)).epsilon(1e-12));
  }
  CHECK(checked > 100);
}

TEST_CASE("union keeps vertex counts bounded after simplification") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> off(-0.05, 0.05);
  Polygon2 u = rect(0, 0, 1.2, 1.5);
  for (int i = 0; i < 100; ++i) {
    Polygon2 obs = rect(off(rng), off(rng), 1.2 + off(rng), 1.5 + off(rng));
    u = simplify(polygonUnion(u, obs), 0.1);
  }
  CHECK(u.size() <= 24);
  CHECK(area(u) == Approx(1.8).epsilon(0.15));
}
