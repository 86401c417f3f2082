#include "glassnav/map/glass_surface_map.hpp"

#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon_ops.hpp"

#include "surface_builders.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace glassnav;
using glassnav::test::detection;
using glassnav::test::rectangle;

namespace {

// Window in the wall x = 3 facing -x: in the frame of that plane, u is horizontal and v vertical.
const Eigen::Vector3d kPoint(3, 0, 1.2);
const Eigen::Vector3d kNormal(-1, 0, 0);

// The polygon of `s` and a true outline (world) compared on s's plane.
double iouWith(const GlassSurface& s, const std::vector<Eigen::Vector3d>& truth_world) {
  Polygon2 t;
  for (const auto& p : truth_world) t.push_back(s.frame.to2d(p));
  return iou(s.polygon, counterClockwise(t));
}

}  // namespace

TEST_CASE("surface map: config defaults are the paper's and are validated") {
  GlassSurfaceMapConfig c;
  CHECK(c.normal_threshold == 0.65);
  CHECK(c.centroid_threshold == 1.0);
  CHECK(c.iou_threshold == 0.1);
  c.iou_threshold = 0;
  CHECK_THROWS_WITH(GlassSurfaceMap(c), "GlassSurfaceMapConfig.iou_threshold must be in (0, 1] (got 0)");
  c = {};
  c.resolution = -1;
  CHECK_THROWS_WITH(GlassSurfaceMap(c), "GlassSurfaceMapConfig.resolution must be > 0 m (got -1)");
}

TEST_CASE("surface map: a repeated observation updates, ids are stable") {
  GlassSurfaceMap map;
  auto d = detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6));
  d.support_points = 120;
  const auto r0 = map.integrate(d);
  CHECK(r0.kind == AssociationKind::Created);
  CHECK(r0.id == 0);
  CHECK(map.surface(0).support_points == 120);
  d.support_points = 80;  // the count is the last update's plane fit, not a sum
  const auto r1 = map.integrate(d);
  CHECK(r1.kind == AssociationKind::Updated);
  CHECK(r1.id == 0);
  CHECK(r1.iou == Approx(1.0));
  REQUIRE(map.size() == 1);
  const auto& s = map.surface(0);
  CHECK(s.id == 0);
  CHECK(s.observations == 2);
  CHECK(s.support_points == 80);
  CHECK(s.area() == Approx(1.2));
  CHECK((s.centroid - kPoint).norm() < 1e-9);
  CHECK(s.state == SurfaceState::Potential);
  CHECK(map.stats().created == 1);
  CHECK(map.stats().updated == 1);
}

TEST_CASE("surface map: gates τ_n and τ_c separate overlapping polygons") {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(-2, -0.6, 2, 0.6)));
  // Same outline, normal 0.7 rad away (> τ_n = 0.65): a different surface.
  const Eigen::Vector3d tilted(-std::cos(0.7), std::sin(0.7), 0);
  CHECK(map.integrate(detection(kPoint, tilted, rectangle(-2, -0.6, 2, 0.6))).kind ==
        AssociationKind::Created);
  // Normal 0.6 rad away on the other side, flipped (unsigned): the same surface as the first.
  const Eigen::Vector3d close(std::cos(0.6), std::sin(0.6), 0);
  CHECK(map.integrate(detection(kPoint, close, rectangle(-2, -0.6, 2, 0.6))).id == 0);
  // Shifted 1.1 m along the wall: IoU 0.58 but centroid distance > τ_c.
  GlassSurfaceMap fresh;
  fresh.integrate(detection(kPoint, kNormal, rectangle(-2, -0.6, 2, 0.6)));
  const auto r = fresh.integrate(detection(kPoint, kNormal, rectangle(-0.9, -0.6, 3.1, 0.6)));
  CHECK(r.kind == AssociationKind::Created);
  CHECK(r.candidates == 0);
}

TEST_CASE("surface map: IoU below τ_i starts a surface, above it unites") {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(0, 0, 1, 1)));
  // IoU = 0.1 / 1.9 ≈ 0.053 < τ_i.
  CHECK(map.integrate(detection(kPoint, kNormal, rectangle(0.9, 0, 1.9, 1))).kind ==
        AssociationKind::Created);
  GlassSurfaceMap grow;
  grow.integrate(detection(kPoint, kNormal, rectangle(0, 0, 1, 1)));
  // IoU = 0.5 / 1.5: united into one 1.5 × 1 polygon with the area centroid in its middle.
  const auto r = grow.integrate(detection(kPoint, kNormal, rectangle(0.5, 0, 1.5, 1)));
  CHECK(r.kind == AssociationKind::Updated);
  CHECK(r.iou == Approx(1.0 / 3.0));
  REQUIRE(grow.size() == 1);
  const auto& s = grow.surface(0);
  CHECK(s.area() == Approx(1.5));
  const PlaneFrame f = PlaneFrame::fromPlane(Plane::fromPointNormal(kPoint, kNormal), kPoint);
  CHECK((s.centroid - f.to3d(Eigen::Vector2d(0.75, 0.5))).norm() < 1e-9);
  CHECK(s.cloud.size() >= 150);
  for (const auto& p : s.cloud) CHECK(std::abs(s.plane().signedDistance(p)) < 1e-9);
}

TEST_CASE("surface map: a truncated strip updates the pane it lies in instead of a duplicate") {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  // A 6 cm strip at the pane's edge: IoU 0.05, but all of it overlaps.
  const Polygon2 strip = rectangle(0.44, -0.6, 0.5, 0.6);
  const auto r = map.integrate(detection(kPoint, kNormal, strip, /*truncated=*/true));
  CHECK(r.kind == AssociationKind::Updated);
  CHECK(r.iou < 0.1);
  CHECK(r.overlap_share == Approx(1.0));
  CHECK(map.size() == 1);
  CHECK(map.stats().updated_by_overlap == 1);
  // The same strip as a complete view is judged by IoU: a new surface.
  CHECK(map.integrate(detection(kPoint, kNormal, strip)).kind == AssociationKind::Created);
}

TEST_CASE("surface map: a partial surface grows from the complete view that contains it") {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(0.4, -0.6, 0.5, 0.6), /*truncated=*/true));
  CHECK(map.isPartial(0));
  const auto r = map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  CHECK(r.kind == AssociationKind::Updated);
  CHECK(map.size() == 1);
  CHECK_FALSE(map.isPartial(0));
  CHECK(map.surface(0).area() == Approx(1.2));
}

TEST_CASE("surface map: the refit plane averages, the normal keeps its first sign") {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  const Eigen::Vector3d n2 = Eigen::Vector3d(1, 0.02, 0).normalized();  // seen from behind, 1.15° off
  map.integrate(detection(kPoint, n2, rectangle(-0.5, -0.6, 0.5, 0.6)));
  const auto& s = map.surface(0);
  CHECK(s.normal.dot(kNormal) > 0.999);  // sign of the first observation
  const double a = unsignedAngle(s.normal, kNormal);
  CHECK(a > 0.001);
  CHECK(a < unsignedAngle(n2, kNormal));
}

TEST_CASE("surface map: confirm shifts the surface onto the contact point and keeps growing") {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  const Eigen::Vector3d contact(3.05, 0.2, 1.0);  // 5 cm behind the vision estimate
  map.confirm(0, contact);
  const auto& s = map.surface(0);
  CHECK(s.state == SurfaceState::Confirmed);
  CHECK(std::abs(s.plane().signedDistance(contact)) < 1e-12);
  CHECK(s.centroid.x() == Approx(3.05));
  for (const auto& p : s.cloud) CHECK(p.x() == Approx(3.05));
  CHECK(map.contactPoint(0).value() == contact);
  // A later, larger observation at the vision depth grows the polygon; the plane stays on the contact.
  const auto r = map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.9, 0.6)));
  CHECK(r.id == 0);
  CHECK(map.surface(0).state == SurfaceState::Confirmed);
  CHECK(map.surface(0).area() == Approx(1.4 * 1.2));
  CHECK(std::abs(map.surface(0).plane().signedDistance(contact)) < 1e-9);
}

TEST_CASE("surface map: invalidated surfaces are not resurrected, unresolved is kept") {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  map.invalidate(0);
  for (int i = 0; i < 3; ++i) {
    const auto r = map.integrate(detection(kPoint, kNormal, rectangle(-0.5 + 0.05 * i, -0.6, 0.5, 0.6)));
    CHECK(r.id == 0);
  }
  CHECK(map.size() == 1);
  CHECK(map.surface(0).state == SurfaceState::Invalidated);
  CHECK(map.surface(0).observations == 4);
  CHECK(map.withState(SurfaceState::Potential).empty());
  CHECK(map.withState(SurfaceState::Invalidated).size() == 1);
  map.markUnresolved(0);
  map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  CHECK(map.surface(0).state == SurfaceState::Unresolved);
}

TEST_CASE("surface map: bad ids and bad detections raise glassnav::Error") {
  GlassSurfaceMap map;
  CHECK_THROWS_WITH(map.surface(0), "GlassSurfaceMap::surface: no surface with id 0 (the map has 0)");
  CHECK_THROWS_WITH(map.confirm(3, Eigen::Vector3d::Zero()),
                    "GlassSurfaceMap::confirm: no surface with id 3 (the map has 0)");
  CHECK_THROWS_AS(map.invalidate(-1), Error);
  CHECK_THROWS_AS(map.markUnresolved(1), Error);
  map.integrate(detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  CHECK_THROWS_WITH(map.confirm(0, Eigen::Vector3d(std::nan(""), 0, 0)),
                    Catch::StartsWith("GlassSurfaceMap::confirm: contact point of surface 0 is not finite"));
  auto bad = detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6));
  bad.polygon = {{0, 0}, {1, 0}};
  CHECK_THROWS_WITH(map.integrate(bad),
                    "GlassSurfaceMap::integrate: detection polygon is degenerate (2 vertices, area 0 m^2)");
  bad = detection(kPoint, kNormal, rectangle(-0.5, -0.6, 0.5, 0.6));
  bad.centroid.x() = std::nan("");
  CHECK_THROWS_WITH(map.integrate(bad),
                    Catch::StartsWith("GlassSurfaceMap::integrate: detection centroid/normal"));
  CHECK(map.size() == 1);
  CHECK(map.stats().integrated == 1);
}

TEST_CASE("surface map: seeded sweep of noisy partial views of a row of panes") {
  // Five 1.0 × 1.2 m panes along the wall x = 3, 1.4 m apart; each seen in 12 noisy views that cover a
  // random 30–100 % of its width, truncated when less than all of it.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> noise(0, 0.01);
  GlassSurfaceMap map;
  const PlaneFrame wall = PlaneFrame::fromPlane(Plane::fromPointNormal(kPoint, kNormal), kPoint);
  std::vector<std::vector<Eigen::Vector3d>> truth;
  for (int p = 0; p < 5; ++p) {
    const double x0 = -3.5 + 1.4 * p;
    truth.push_back(wall.to3d(rectangle(x0, -0.6, x0 + 1.0, 0.6)));
  }
  // Each pane enters the view from one side, so its views share that edge (as consecutive frames do).
  std::vector<bool> from_left;
  for (int p = 0; p < 5; ++p) from_left.push_back(U(rng) < 0.5);
  for (int view = 0; view < 12; ++view)
    for (int p = 0; p < 5; ++p) {
      const double x0 = -3.5 + 1.4 * p;
      const double cover = view == 0 ? 0.3 : 0.4 + 0.6 * U(rng);
      const bool left = from_left[static_cast<size_t>(p)];
      const double a = left ? x0 : x0 + 1.0 - cover, b = left ? x0 + cover : x0 + 1.0;
      Polygon2 poly = rectangle(a + noise(rng), -0.6 + noise(rng), b + noise(rng), 0.6 + noise(rng));
      const Eigen::Vector3d n = (kNormal + Eigen::Vector3d(0, noise(rng), noise(rng))).normalized();
      map.integrate(detection(kPoint + Eigen::Vector3d(noise(rng), 0, 0), n, poly, cover < 0.999));
    }
  REQUIRE(map.size() == 5);
  for (int p = 0; p < 5; ++p) {
    const auto& s = map.surface(p);
    CHECK(s.observations == 12);
    CHECK(iouWith(s, truth[p]) > 0.9);
    CHECK(unsignedAngle(s.normal, kNormal) < 2.0 * M_PI / 180);
  }
}

namespace {

// A 4 m pane in the wall x = 3 seen as two parts whose centroids lie 2.4 m apart (> τ_c): two surfaces.
GlassSurfaceMap twoPartsOfOnePane() {
  GlassSurfaceMap map;
  map.integrate(detection(kPoint, kNormal, rectangle(-2, -1, -0.4, 1)));
  map.integrate(detection(kPoint, kNormal, rectangle(0.4, -1, 2, 1)));
  REQUIRE(map.size() == 2);
  return map;
}

}  // namespace

TEST_CASE("surface map: a touch decides the potential duplicates of its pane") {
  GlassSurfaceMap map = twoPartsOfOnePane();
  // Part 0 grows over part 1 (IoU 0.15 ≥ τ_i); neither is touched, so both stay potential.
  const auto r = map.integrate(detection(kPoint, kNormal, rectangle(-2, -1, 1, 1)));
  CHECK(r.id == 0);
  CHECK(map.surface(1).state == SurfaceState::Potential);
  CHECK(map.stats().duplicates_resolved == 0);

  SECTION("confirmed: the duplicate is confirmed on the touched plane") {
    map.confirm(0, kPoint + Eigen::Vector3d(0.02, 0, 0));  // the glass lies 2 cm behind vision's plane
    CHECK(map.surface(1).state == SurfaceState::Confirmed);
    CHECK(map.surface(1).centroid.x() == Approx(3.02));
    REQUIRE(map.contactPoint(1));
    CHECK(map.contactPoint(1)->x() == Approx(3.02));
    CHECK(map.stats().duplicates_resolved == 1);
  }
  SECTION("invalidated either way round") {
    map.invalidate(1);
    CHECK(map.surface(0).state == SurfaceState::Invalidated);
    CHECK(map.stats().duplicates_resolved == 1);
  }
  SECTION("unresolved neither gives nor takes an outcome") {
    map.markUnresolved(0);
    CHECK(map.surface(1).state == SurfaceState::Potential);
    map.invalidate(1);
    CHECK(map.surface(0).state == SurfaceState::Unresolved);
    CHECK(map.stats().duplicates_resolved == 0);
  }
}

TEST_CASE("surface map: a potential surface that grows onto a confirmed one takes its outcome") {
  GlassSurfaceMap map = twoPartsOfOnePane();
  map.confirm(0, kPoint);
  CHECK(map.surface(1).state == SurfaceState::Potential);  // disjoint parts: nothing says they are one pane
  // Part 1 grows to overlap part 0 (its centroid stays > τ_c from part 0's): now it is the same pane.
  const auto r = map.integrate(detection(kPoint, kNormal, rectangle(-1, -1, 2, 1)));
  CHECK(r.id == 1);
  CHECK(map.surface(1).state == SurfaceState::Confirmed);
  CHECK(map.stats().duplicates_resolved == 1);
}

TEST_CASE("surface map: neighbouring panes keep their own outcome (sliding window halves, stacked panes)") {
  GlassSurfaceMap map;
  // Two halves of a sliding window side by side: they share no area.
  map.integrate(detection(kPoint, kNormal, rectangle(-1.05, -1, -0.05, 1)));
  map.integrate(detection(kPoint, kNormal, rectangle(0.05, -1, 1.05, 1)));
  REQUIRE(map.size() == 2);
  map.confirm(0, kPoint);
  CHECK(map.surface(1).state == SurfaceState::Potential);
  // A pane 0.3 m behind a touched one, seen as a surface of its own (its centroid > τ_c away): parallel
  // planes farther apart than duplicate_plane_distance are different panes.
  map.integrate(detection(kPoint + Eigen::Vector3d(0.3, 0, 0), kNormal, rectangle(-3.5, -1, -0.6, 1)));
  REQUIRE(map.size() == 3);
  CHECK(map.surface(2).state == SurfaceState::Potential);
  CHECK(map.stats().duplicates_resolved == 0);
}

TEST_CASE("surface map: lyingOn names the untouched duplicates of a surface, both ways round") {
  GlassSurfaceMap map = twoPartsOfOnePane();
  CHECK(map.lyingOn(0).empty());  // disjoint parts: nothing says they are one pane
  map.integrate(detection(kPoint, kNormal, rectangle(-2, -1, 1, 1)));  // part 0 grows over part 1
  CHECK(map.lyingOn(0) == std::vector<int>{1});
  CHECK(map.lyingOn(1) == std::vector<int>{0});
  map.markUnresolved(1);  // an aborted touch still needs one: still the same pane
  CHECK(map.lyingOn(0) == std::vector<int>{1});
  map.invalidate(0);  // unresolved takes no outcome: still one to touch, on 0's plane
  CHECK(map.lyingOn(0) == std::vector<int>{1});
  CHECK(map.lyingOn(1).empty());  // 0 is touched: not a duplicate to decide
  CHECK_THROWS_AS(map.lyingOn(7), Error);
}
