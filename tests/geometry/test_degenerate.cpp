// Degenerate geometry everywhere (docs/RELIABILITY.md): collinear boundary points, zero-area polygons,
// panes seen exactly edge-on, coincident centroids, flipped normals, far-away and huge polygons. Every
// operation gives a defined, finite result; nothing throws except where documented.
#include "glassnav/error.hpp"
#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/geometry/plane.hpp"
#include "glassnav/geometry/polygon.hpp"
#include "glassnav/geometry/polygon_ops.hpp"
#include "glassnav/geometry/ransac.hpp"
#include "random_polygons.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace glassnav;
using glassnav::test::rect;

namespace {

bool finite(const Polygon2& p) {
  for (const auto& q : p)
    if (!q.allFinite()) return false;
  return true;
}

// Every operation on (a, b): finite, in range, symmetric. polygon_ops.hpp drops non-finite vertices;
// polygon.hpp's own functions are only specified for finite input.
void checkPairIsSane(const Polygon2& a, const Polygon2& b) {
  const double i = iou(a, b);
  CHECK(i >= 0.0);
  CHECK(i <= 1.0);
  CHECK(iou(b, a) == Approx(i).margin(1e-9));
  const double inter = intersectionArea(a, b);
  CHECK(inter >= 0.0);
  const Polygon2 u = polygonUnion(a, b);
  CHECK(finite(u));
  if (!finite(a) || !finite(b)) return;
  const auto areaOf = [](const Polygon2& p) { return isDegenerate(p) ? 0.0 : area(p); };
  CHECK(inter <= std::min(areaOf(a), areaOf(b)) + 1e-9);
  CHECK(area(u) + 1e-9 >= std::max(areaOf(a), areaOf(b)));
  CHECK(finite(clipConvex(a, b)));
  CHECK(finite(simplify(a, 0.1)));
  CHECK(areaCentroid(a).allFinite());
}

}  // namespace

TEST_CASE("degenerate: collinear boundary points give no hull and no plane") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-5, 5);
  // Exactly collinear (on a lattice): the hull is the two extreme points.
  std::vector<Eigen::Vector2d> lattice;
  for (int k = -20; k <= 20; ++k) lattice.emplace_back(3 * (k % 7), 2 * (k % 7));
  CHECK(convexHull(lattice).size() == 2);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d a(U(rng), U(rng), U(rng));
    const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    std::vector<Eigen::Vector3d> line;
    std::vector<Eigen::Vector2d> line2;
    for (int k = 0; k < 40; ++k) {
      const double t = U(rng);
      line.push_back(a + t * dir);
      line.push_back(a + t * dir);  // duplicates too
      line2.emplace_back(a.x() + t * dir.x(), a.y() + t * dir.y());
    }
    INFO("trial " << trial);
    // Rounding leaves such points a hair off the line: the hull may keep a sliver, but of no area.
    const Polygon2 hull = convexHull(line2);
    CHECK(isDegenerate(hull));
    CHECK(area(hull) < 1e-12);
    CHECK(fitPlaneRansac(line).status == PlaneFitStatus::Collinear);
    CHECK(fitPlaneLeastSquares(line).status == PlaneFitStatus::Collinear);
    // Spread across the line below degenerate_extent (1 mm) is still a line.
    std::vector<Eigen::Vector3d> thin = line;
    const Eigen::Vector3d across = dir.unitOrthogonal();
    for (size_t k = 0; k < thin.size(); k += 2) thin[k] += 2e-4 * across;
    CHECK(fitPlaneRansac(thin).status == PlaneFitStatus::Collinear);
  }
}

TEST_CASE("degenerate: zero-area polygons have overlap 0 and never poison a union") {
  const Polygon2 sq = rect(0, 0, 1, 1);
  const std::vector<Polygon2> degenerate = {
      {},
      {{0.5, 0.5}},
      {{0.5, 0.5}, {0.5, 0.5}, {0.5, 0.5}, {0.5, 0.5}},       // one point repeated
      {{0, 0}, {1, 1}, {0, 0}, {1, 1}},                       // back and forth
      {{0, 0.5}, {0.5, 0.5}, {1, 0.5}},                       // collinear through the square
      {{0, 0}, {1, 0}, {1, 1e-14}},                           // area 5e-15 < eps
      {{0, 0}, {NAN, 0}, {1, 1}},                             // a NaN vertex
      {{0, 0}, {INFINITY, 0}, {1, 1}},                        // an infinite vertex
  };
  for (size_t k = 0; k < degenerate.size(); ++k) {
    const Polygon2& d = degenerate[k];
    INFO("degenerate polygon " << k);
    if (finite(d)) {
      CHECK(area(d) <= 1e-12);
      CHECK(isDegenerate(d));
      CHECK_FALSE(contains(d, {0.5, 0.5}));
      CHECK(areaCentroid(d).allFinite());
      CHECK(clipConvex(d, sq).empty());
      CHECK(clipConvex(sq, d).empty());
      CHECK(samplePolygonCloud(PlaneFrame{}, d, 0.1).size() == d.size());  // only its vertices
    }
    CHECK(iou(sq, d) == 0.0);
    CHECK(iou(d, sq) == 0.0);
    CHECK(intersectionArea(d, sq) == 0.0);
    CHECK(area(polygonUnion(sq, d)) == Approx(1.0));
    CHECK(area(polygonUnion(d, sq)) == Approx(1.0));
    // Two degenerate inputs: a degenerate (possibly empty) union, finite.
    const Polygon2 both = polygonUnion(d, degenerate[(k + 1) % degenerate.size()]);
    CHECK(isDegenerate(both));
    CHECK(finite(both));
  }
}

TEST_CASE("degenerate: a closing vertex repeated, duplicate vertices and a clockwise ring are the same square") {
  const Polygon2 sq = rect(0, 0, 1, 1);
  Polygon2 closed = sq;
  closed.push_back(sq.front());
  const Polygon2 dup = {{0, 0}, {0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 1}};
  Polygon2 cw(sq.rbegin(), sq.rend());
  for (const Polygon2& p : {closed, dup, cw}) {
    CHECK(iou(p, sq) == Approx(1.0));
    CHECK(area(polygonUnion(p, sq)) == Approx(1.0));
    CHECK(intersectionArea(p, sq) == Approx(1.0));
  }
}

TEST_CASE("degenerate: a pane seen exactly edge-on projects to a zero-area polygon") {
  // A 1 x 1.2 m pane in the plane x = 3; a camera plane containing the pane's normal sees it edge-on.
  const std::vector<Eigen::Vector3d> pane = {{3, -0.5, 0.6}, {3, 0.5, 0.6}, {3, 0.5, 1.8}, {3, -0.5, 1.8}};
  const PlaneFrame edge_on = PlaneFrame::fromPlane(Plane::fromPointNormal({0, 0, 0}, {0, 1, 0}), {3, 0, 1.2});
  const Polygon2 seen = edge_on.to2d(pane);
  CHECK(isDegenerate(seen));
  CHECK(area(seen) < 1e-12);
  CHECK(isDegenerate(convexHull(seen)));
  CHECK(iou(seen, rect(-10, -10, 10, 10)) == 0.0);
  // Slightly off edge-on (1e-3 rad): a thin but valid sliver with the exact projected area.
  const Eigen::Vector3d n(std::sin(1e-3), std::cos(1e-3), 0);
  const PlaneFrame almost = PlaneFrame::fromPlane(Plane::fromPointNormal({0, 0, 0}, n), {3, 0, 1.2});
  const Polygon2 sliver = counterClockwise(almost.to2d(pane));
  CHECK_FALSE(isDegenerate(sliver));
  CHECK(area(sliver) == Approx(1.2 * std::sin(1e-3)).epsilon(1e-6));
}

TEST_CASE("degenerate: coincident centroids of different polygons") {
  // A 2 x 1 and a 1 x 2 rectangle, both centred on the origin: the cross.
  const Polygon2 wide = rect(-1, -0.5, 1, 0.5), tall = rect(-0.5, -1, 0.5, 1);
  CHECK(areaCentroid(wide).isZero(1e-15));
  CHECK(areaCentroid(tall).isZero(1e-15));
  CHECK(intersectionArea(wide, tall) == Approx(1.0));
  CHECK(iou(wide, tall) == Approx(1.0 / 3.0));
  const Polygon2 cross = simplify(polygonUnion(wide, tall), 1e-9);  // backends may keep collinear points
  CHECK(area(cross) == Approx(3.0));
  CHECK(cross.size() == 12);
  CHECK(areaCentroid(cross).isZero(1e-12));
  // Nested squares with one centre: IoU is the area ratio, the union the outer square.
  CHECK(iou(rect(-1, -1, 1, 1), rect(-0.5, -0.5, 0.5, 0.5)) == Approx(0.25));
  CHECK(area(polygonUnion(rect(-0.5, -0.5, 0.5, 0.5), rect(-1, -1, 1, 1))) == Approx(4.0));
  // Identical polygons.
  CHECK(iou(wide, wide) == Approx(1.0));
  CHECK(area(polygonUnion(wide, wide)) == Approx(2.0));
}

TEST_CASE("degenerate: flipped normals describe the same plane and the same outline") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Vector3d n(U(rng), U(rng), U(rng));
    if (trial == 0) n = Eigen::Vector3d::UnitZ();   // horizontal planes: the u-axis fallback
    if (trial == 1) n = -Eigen::Vector3d::UnitZ();
    n.normalize();
    const Eigen::Vector3d p(U(rng), U(rng), U(rng));
    INFO("trial " << trial << ", n = " << n.transpose());
    const Plane a = Plane::fromPointNormal(p, n), b = Plane::fromPointNormal(p, -n);
    CHECK(unsignedAngle(a.normal, b.normal) == Approx(0.0).margin(1e-7));
    const Eigen::Vector3d q(U(rng), U(rng), U(rng));
    CHECK(a.signedDistance(q) == Approx(-b.signedDistance(q)).margin(1e-12));
    CHECK((a.project(q) - b.project(q)).norm() < 1e-12);
    CHECK(a.flipped().normal.isApprox(b.normal));
    const PlaneFrame fa = PlaneFrame::fromPlane(a, p), fb = PlaneFrame::fromPlane(b, p);
    for (const PlaneFrame& f : {fa, fb}) {
      CHECK(f.u.cross(f.v).isApprox(f.normal, 1e-12));
      CHECK(std::abs(f.u.dot(f.v)) < 1e-12);
    }
    // The same world outline in both frames: equal area, opposite winding, same 3D centroid.
    const Polygon2 outline = test::randomStarPolygon(rng, {0, 0}, 7, 0.3, 1.0);
    const std::vector<Eigen::Vector3d> world = fa.to3d(outline);
    const Polygon2 in_b = fb.to2d(world);
    CHECK(signedArea(in_b) == Approx(-signedArea(outline)).epsilon(1e-9));
    CHECK((fb.to3d(areaCentroid(in_b)) - fa.to3d(areaCentroid(outline))).norm() < 1e-9);
  }
  // A zero direction has no angle to anything: documented as π/2 ("different surfaces").
  CHECK(unsignedAngle(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()) == Approx(M_PI / 2));
  CHECK_THROWS_AS(Plane::fromPointNormal({0, 0, 0}, Eigen::Vector3d::Zero()), Error);
}

TEST_CASE("degenerate: far-away and huge polygons keep precision and bounded clouds") {
  // A unit square 1e6 m from the origin.
  const Polygon2 far = rect(1e6, 1e6, 1e6 + 1, 1e6 + 1);
  CHECK(area(far) == Approx(1.0).epsilon(1e-6));
  CHECK((areaCentroid(far) - Eigen::Vector2d(1e6 + 0.5, 1e6 + 0.5)).norm() < 1e-6);
  CHECK(iou(far, far) == Approx(1.0).epsilon(1e-6));
  CHECK(area(polygonUnion(far, rect(1e6 + 0.5, 1e6, 1e6 + 1.5, 1e6 + 1))) == Approx(1.5).epsilon(1e-6));
  // A 10 km square sampled at 1 cm would be 1e12 points: the spacing widens, the count stays bounded.
  const Polygon2 huge = rect(-5000, -5000, 5000, 5000);
  const auto cloud = samplePolygonCloud(PlaneFrame{}, huge, 0.01);
  CHECK(cloud.size() > 100000);
  CHECK(cloud.size() <= 200000 + huge.size());
  CHECK_THROWS_AS(samplePolygonCloud(PlaneFrame{}, huge, 0.0), Error);
  CHECK_THROWS_AS(samplePolygonCloud(PlaneFrame{}, huge, NAN), Error);
}

TEST_CASE("degenerate: seeded sweep of squashed, tiny and NaN-riddled polygon pairs stays sane") {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> U(-1, 1);
  std::uniform_int_distribution<int> kind(0, 4);
  auto make = [&](int k) {
    Polygon2 p = test::randomStarPolygon(rng, {U(rng), U(rng)}, 3 + static_cast<int>(rng() % 8), 0.1, 1.0);
    switch (k) {
      case 0:  // squashed onto a line
        for (auto& q : p) q.y() = 0.25;
        break;
      case 1:  // squashed almost onto a line (a sliver)
        for (auto& q : p) q.y() = 0.25 + 1e-9 * q.y();
        break;
      case 2:  // tiny
        for (auto& q : p) q *= 1e-7;
        break;
      case 3:  // a NaN vertex
        p[rng() % p.size()].x() = NAN;
        break;
      default:  // ordinary
        break;
    }
    return p;
  };
  for (int trial = 0; trial < 300; ++trial) {
    const int ka = kind(rng), kb = kind(rng);
    const Polygon2 a = make(ka), b = make(kb);
    INFO("trial " << trial << " kinds " << ka << ", " << kb);
    checkPairIsSane(a, b);
  }
}
