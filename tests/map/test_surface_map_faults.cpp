// Fault injection for GlassSurfaceMap (docs/RELIABILITY.md): floods of detections, pose jumps, panes
// stacked along their normal, coincident centroids, flipped normals and detections seen edge-on. The map
// stays bounded (surfaces, vertices, cloud points), finite and correct; bad detections raise Error and
// change nothing.
#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon_ops.hpp"
#include "glassnav/map/glass_surface_map.hpp"

#include "surface_builders.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace glassnav;
using glassnav::test::detection;
using glassnav::test::rectangle;

namespace {

const Eigen::Vector3d kFaultPoint(3, 0, 1.2);
const Eigen::Vector3d kFaultNormal(-1, 0, 0);

// Every surface: finite, unit normal, non-degenerate polygon with few vertices, cloud on its plane.
void checkMapIsSane(const GlassSurfaceMap& map, std::size_t max_vertices = 64) {
  const auto& st = map.stats();
  CHECK(st.created + st.updated == st.integrated);
  CHECK(st.created == map.size());
  for (const auto& s : map.surfaces()) {
    INFO("surface " << s.id);
    CHECK(s.centroid.allFinite());
    CHECK(std::abs(s.normal.norm() - 1.0) < 1e-9);
    CHECK_FALSE(isDegenerate(s.polygon));
    CHECK(s.polygon.size() <= max_vertices);
    CHECK(s.cloud.size() <= 200000 + s.polygon.size());
    CHECK((s.frame.origin - s.centroid).norm() < 1e-9);
    for (const auto& q : s.polygon) CHECK(q.allFinite());
  }
}

}  // namespace

TEST_CASE("map faults: 50 noisy detections of one pane per frame fuse into one bounded surface") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 0.01);
  GlassSurfaceMap map;
  for (int frame = 0; frame < 20; ++frame) {
    std::vector<GlassSurface> dets;
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d n = (kFaultNormal + Eigen::Vector3d(0, noise(rng), noise(rng))).normalized();
      const Eigen::Vector3d c = kFaultPoint + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      dets.push_back(detection(c, n,
                               rectangle(-0.5 + noise(rng), -0.6 + noise(rng), 0.5 + noise(rng), 0.6 + noise(rng))));
    }
    map.integrate(dets);
  }
  REQUIRE(map.size() == 1);
  checkMapIsSane(map, 32);
  const auto& s = map.surface(0);
  CHECK(s.observations == 1000);
  CHECK((s.centroid - kFaultPoint).norm() < 0.03);
  CHECK(unsignedAngle(s.normal, kFaultNormal) < 0.02);
  // The union of 1000 noisy views grows only by the noise: 1.2 m² plus a few centimetres around.
  CHECK(s.area() > 1.2);
  CHECK(s.area() < 1.45);
}

TEST_CASE("map faults: a flood of random detections keeps the map bounded and consistent") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  GlassSurfaceMap map;
  std::size_t rejected = 0;
  for (int frame = 0; frame < 10; ++frame)
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d n = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
      const Eigen::Vector3d c(5 * U(rng), 5 * U(rng), 1.5 + U(rng));
      const double w = 0.05 + std::abs(U(rng)), h = 0.05 + std::abs(U(rng));
      GlassSurface d = detection(c, n, rectangle(-w, -h, w, h), U(rng) > 0.5);
      if (k % 10 == 9) d.polygon = {{0, 0}, {w, 0}};  // every tenth degenerate: rejected, not stored
      try {
        map.integrate(d);
      } catch (const Error&) {
        ++rejected;
      }
    }
  CHECK(rejected == 50);
  CHECK(map.stats().integrated == 450);
  CHECK(map.size() <= 450);
  CHECK(map.size() >= 50);  // random poses in a 10 m square rarely associate
  checkMapIsSane(map);
}

TEST_CASE("map faults: a pose jump makes one displaced surface and leaves the true one intact") {
  GlassSurfaceMap map;
  const Polygon2 pane = rectangle(-0.5, -0.6, 0.5, 0.6);
  for (int frame = 0; frame < 30; ++frame) {
    // Frames 10 and 20: the pose jumped, so the detection lands 2 m along the wall and 0.3 rad rotated.
    if (frame == 10 || frame == 20) {
      const Eigen::Vector3d n(-std::cos(0.3), std::sin(0.3), 0);
      map.integrate(detection(kFaultPoint + Eigen::Vector3d(0, 2, 0), n, pane));
    } else {
      map.integrate(detection(kFaultPoint, kFaultNormal, pane));
    }
  }
  REQUIRE(map.size() == 2);  // both jumps landed on the same spot: one spurious surface, fused
  checkMapIsSane(map);
  const auto& truth = map.surface(0);
  CHECK(truth.observations == 28);
  CHECK((truth.centroid - kFaultPoint).norm() < 1e-9);
  CHECK(truth.area() == Approx(1.2));
  CHECK(map.surface(1).observations == 2);
}

TEST_CASE("map faults: panes stacked along their normal keep a sane plane") {
  // Two parallel 0.3 m squares 0.3 m apart along the normal (double glazing, a vestibule): the gates
  // pass (same normal, centroids 0.3 m apart) and the outlines coincide, so the map unites them. A
  // least-squares refit through both outlines would put the plane *across* the panes (their spread along
  // the normal exceeds their width), where both project to segments.
  for (double gap : {0.05, 0.3, 0.9}) {
    INFO("gap " << gap << " m");
    GlassSurfaceMap map;
    const Polygon2 sq = rectangle(-0.15, -0.15, 0.15, 0.15);
    map.integrate(detection(kFaultPoint, kFaultNormal, sq));
    const auto r = map.integrate(detection(kFaultPoint - gap * kFaultNormal, kFaultNormal, sq));
    REQUIRE(map.size() == 1);
    CHECK(r.kind == AssociationKind::Updated);
    const auto& s = map.surface(0);
    CHECK(unsignedAngle(s.normal, kFaultNormal) < 1e-6);
    CHECK(s.area() == Approx(0.09).epsilon(1e-6));
    checkMapIsSane(map);
    // ... and the surface keeps working afterwards.
    map.integrate(detection(kFaultPoint, kFaultNormal, sq));
    CHECK(map.size() == 1);
    CHECK(map.surface(0).observations == 3);
    checkMapIsSane(map);
  }
}

TEST_CASE("map faults: coincident centroids") {
  SECTION("perpendicular normals: two surfaces") {
    GlassSurfaceMap map;
    map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
    const auto r = map.integrate(detection(kFaultPoint, Eigen::Vector3d(0, 1, 0), rectangle(-0.5, -0.6, 0.5, 0.6)));
    CHECK(r.kind == AssociationKind::Created);
    CHECK(r.candidates == 0);
    CHECK(map.size() == 2);
    checkMapIsSane(map);
  }
  SECTION("a wide and a tall outline on one plane unite into the cross") {
    GlassSurfaceMap map;
    map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-1, -0.5, 1, 0.5)));
    const auto r = map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-0.5, -1, 0.5, 1)));
    CHECK(r.kind == AssociationKind::Updated);
    CHECK(r.iou == Approx(1.0 / 3.0));
    REQUIRE(map.size() == 1);
    CHECK(map.surface(0).area() == Approx(3.0));
    CHECK((map.surface(0).centroid - kFaultPoint).norm() < 1e-9);
    checkMapIsSane(map);
  }
  SECTION("a small outline inside a large one with the same centre: IoU below τ_i, a new surface") {
    GlassSurfaceMap map;
    map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-1, -1, 1, 1)));
    const auto r = map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-0.2, -0.2, 0.2, 0.2)));
    CHECK(r.iou == 0.0);
    CHECK(r.kind == AssociationKind::Created);
    checkMapIsSane(map);
  }
}

TEST_CASE("map faults: flipped normals are the same surface, the first sign is kept") {
  std::mt19937_64 rng(9);
  GlassSurfaceMap map;
  map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  for (int k = 0; k < 20; ++k) {
    const bool flip = rng() % 2 == 0;
    const auto r = map.integrate(detection(kFaultPoint, flip ? -kFaultNormal : kFaultNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
    CHECK(r.id == 0);
    CHECK(r.iou == Approx(1.0));
  }
  REQUIRE(map.size() == 1);
  CHECK(map.surface(0).normal.dot(kFaultNormal) == Approx(1.0));
  CHECK(map.surface(0).area() == Approx(1.2));
  CHECK((map.surface(0).centroid - kFaultPoint).norm() < 1e-9);
}

TEST_CASE("map faults: a detection seen edge-on to a surface is a different surface") {
  GlassSurfaceMap map;
  map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  // Normal exactly in the first surface's plane: on its plane, the detection is a segment.
  const auto r = map.integrate(detection(kFaultPoint, Eigen::Vector3d(0, 0, 1), rectangle(-0.5, -0.5, 0.5, 0.5)));
  CHECK(r.kind == AssociationKind::Created);
  // Just inside the normal gate (0.64 rad), the projection is a valid, foreshortened polygon.
  const Eigen::Vector3d n(-std::cos(0.64), std::sin(0.64), 0);
  GlassSurfaceMap tilted;
  tilted.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  const auto t = tilted.integrate(detection(kFaultPoint, n, rectangle(-0.5, -0.6, 0.5, 0.6)));
  CHECK(t.kind == AssociationKind::Updated);
  CHECK(t.iou == Approx(std::cos(0.64)).epsilon(0.02));
  checkMapIsSane(map);
  checkMapIsSane(tilted);
}

TEST_CASE("map faults: thin and tiny detections stay finite, non-finite ones change nothing") {
  GlassSurfaceMap map;
  map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(-0.5, -0.6, 0.5, 0.6)));
  // A 1 mm strip (truncated) inside the pane, and a 1 mm² speck.
  map.integrate(detection(kFaultPoint, kFaultNormal, rectangle(0.499, -0.6, 0.5, 0.6), true));
  map.integrate(detection(kFaultPoint + Eigen::Vector3d(0, 3, 0), kFaultNormal, rectangle(0, 0, 1e-3, 1e-3)));
  checkMapIsSane(map);
  CHECK(map.size() == 2);
  const std::size_t before = map.stats().integrated;
  for (int field = 0; field < 4; ++field) {
    GlassSurface bad = detection(kFaultPoint, kFaultNormal, rectangle(-0.5, -0.6, 0.5, 0.6));
    if (field == 0) bad.normal = Eigen::Vector3d::Zero();
    if (field == 1) bad.frame.u.x() = INFINITY;
    if (field == 2) bad.polygon[1].y() = NAN;
    if (field == 3) bad.centroid.z() = -INFINITY;
    INFO("field " << field);
    CHECK_THROWS_AS(map.integrate(bad), Error);
  }
  CHECK(map.stats().integrated == before);
  CHECK(map.size() == 2);
  checkMapIsSane(map);
}
