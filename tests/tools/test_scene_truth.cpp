// SceneTruth: closest points, sphere proximity, module penetration and pane crossings against geometry
// whose answers are known in closed form.
#include "sim_test_support.hpp"

#include "glassnav/error.hpp"
#include "glassnav/sim/scene_truth.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace glassnav;

TEST_CASE("closestPointOnSolid: box, and a rotated prism against brute-force sampling", "[truth]") {
  const ConvexSolid box = makeBoxSolid({0, 0, 0}, {1, 2, 3});
  CHECK((closestPointOnSolid(box, {0.5, 1, 1}) - Eigen::Vector3d(0.5, 1, 1)).norm() == Approx(0.0));
  CHECK((closestPointOnSolid(box, {2, 1, 1}) - Eigen::Vector3d(1, 1, 1)).norm() == Approx(0.0).margin(1e-12));
  CHECK((closestPointOnSolid(box, {2, 3, 4}) - Eigen::Vector3d(1, 2, 3)).norm() == Approx(0.0).margin(1e-12));

  // A frame piece of a pane rotated 30° about z: not axis-aligned, so the face path is exercised.
  const double a = M_PI / 6;
  const Eigen::Vector3d u(std::cos(a), std::sin(a), 0), n(-std::sin(a), std::cos(a), 0);
  const std::array<Eigen::Vector3d, 4> quad{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(u),
                                            Eigen::Vector3d(u + Eigen::Vector3d(0, 0, 0.5)),
                                            Eigen::Vector3d(0, 0, 0.5)};
  const ConvexSolid prism = makeQuadPrism(quad, n, 0.02);
  REQUIRE_FALSE(prism.axis_aligned);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 2);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(U(rng), U(rng), U(rng));
    const double d = (closestPointOnSolid(prism, p) - p).norm();
    // Brute force: the prism is the set q0 + s·u + h·z + w·n, s ∈ [0,1], h ∈ [0,0.5], w ∈ [-0.02, 0.02].
    double best = 1e9;
    for (int is = 0; is <= 40; ++is)
      for (int ih = 0; ih <= 20; ++ih)
        for (int iw = 0; iw <= 2; ++iw) {
          const Eigen::Vector3d q =
              is / 40.0 * u + ih / 40.0 * Eigen::Vector3d::UnitZ() + (iw - 1) * 0.02 * n;
          best = std::min(best, (q - p).norm());
        }
    CHECK(d <= best + 1e-9);
    CHECK(d >= best - 0.02);  // the grid is 2.5 cm coarse
  }
}

TEST_CASE("nearestObstacle: glass counts, openings do not, frames are solid", "[truth]") {
  const SceneTruth truth(test::paneRoom());
  const Proximity glass = truth.nearestObstacle({2.8, 0, 1.5}, 0.25);
  CHECK(glass.kind == TruthKind::Glass);
  CHECK(glass.index == 0);
  CHECK(glass.distance == Approx(0.2));
  CHECK((glass.point - Eigen::Vector3d(3, 0, 1.5)).norm() == Approx(0.0).margin(1e-12));
  // In the middle of the opening (half a metre from its frame), nothing within 0.25 m.
  CHECK_FALSE(truth.nearestObstacle({3, 1.5, 1.5}, 0.25).hit());
  // Next to the opening's frame band (y ∈ [0.95, 1]): a frame.
  const Proximity frame = truth.nearestObstacle({3, 1.1, 1.5}, 0.25);
  CHECK(frame.kind == TruthKind::Frame);
  CHECK(frame.index == 1);
  CHECK(frame.distance == Approx(0.1));
  // The floor is a box.
  const Proximity floor = truth.nearestObstacle({5, 0, 0.2}, 0.25);
  CHECK(floor.kind == TruthKind::Box);
  CHECK(floor.distance == Approx(0.2));
  CHECK_THROWS_AS(truth.nearestObstacle({NAN, 0, 0}, 0.25), Error);
}

TEST_CASE("penetration: the part of a module beyond the first surface", "[truth]") {
  const SceneTruth truth(test::paneRoom());
  const Penetration free = truth.penetration({2.5, 0, 1.5}, {2.9, 0, 1.5});
  CHECK(free.kind == TruthKind::None);
  CHECK(free.depth == 0.0);
  const Penetration in = truth.penetration({2.9, 0.1, 1.5}, {3.03, 0.1, 1.5});
  CHECK(in.kind == TruthKind::Glass);
  CHECK(in.index == 0);
  CHECK(in.depth == Approx(0.03));
  CHECK(in.point.x() == Approx(3.0));
  // Through the opening a module meets nothing.
  CHECK(truth.penetration({2.9, 1.5, 1.5}, {3.1, 1.5, 1.5}).kind == TruthKind::None);
  // Into the frame band of the opening: opaque frame, entered at its near face x = 2.98.
  const Penetration frame = truth.penetration({2.9, 0.975, 1.5}, {3.0, 0.975, 1.5});
  CHECK(frame.kind == TruthKind::Frame);
  CHECK(frame.depth == Approx(0.02));
}

TEST_CASE("panesCrossed: glass and openings in order, each crossing once", "[truth]") {
  const SceneTruth truth(test::paneRoom());
  CHECK(truth.panesCrossed({2, 1.5, 1.5}, {4, 1.5, 1.5}) == std::vector<int>{1});
  CHECK(truth.panesCrossed({4, 0, 1.5}, {2, 0, 1.5}) == std::vector<int>{0});
  CHECK(truth.panesCrossed({2, 0, 0.5}, {4, 0, 0.5}).empty());  // below the pane
  // A path ending exactly on the plane crosses once, not again on the next segment.
  const auto a = truth.panesCrossed({2.5, 1.5, 1.5}, {3, 1.5, 1.5});
  const auto b = truth.panesCrossed({3, 1.5, 1.5}, {3.5, 1.5, 1.5});
  CHECK(a.size() + b.size() == 1);
}

TEST_CASE("matchPane: nearest pane with a compatible normal", "[truth]") {
  const SceneTruth truth(test::paneRoom());
  CHECK(truth.matchPane({3.02, 0.1, 1.4}, {-1, 0, 0}) == 0);
  CHECK(truth.matchPane({3.0, 1.4, 1.5}, {1, 0.05, 0}) == 1);
  CHECK(truth.matchPane({3.0, 0, 1.5}, {0, 1, 0}) == -1);  // normal 90° off
  CHECK(truth.matchPane({0.5, 0, 1.5}, {1, 0, 0}) == -1);  // too far
}

TEST_CASE("nearestObstacle without a radius: the exact distance to boxes, frames and glass", "[truth]") {
  const double inf = std::numeric_limits<double>::infinity();
  const SceneTruth truth(test::paneRoom());
  // Far from the pane the floor (top face z = 0) is nearest: 1.5 m below.
  const Proximity floor = truth.nearestObstacle({1, 0, 1.5}, inf);
  CHECK(floor.kind == TruthKind::Box);
  CHECK(floor.distance == Approx(1.5));
  // In front of the glass (x = 3): 0.5 m; on it and inside a frame band: 0.
  const Proximity glass = truth.nearestObstacle({2.5, 0, 1.5}, inf);
  CHECK(glass.kind == TruthKind::Glass);
  CHECK(glass.distance == Approx(0.5));
  CHECK(truth.nearestObstacle({3, 0, 1.5}, inf).distance == Approx(0.0).margin(1e-12));
  CHECK(truth.nearestObstacle({3, 0.52, 1.5}, inf).distance == Approx(0.0).margin(1e-12));
  // Without the pane's glass its frame is nearest: the inner edge y = 0.5 of the band's near face x = 2.98
  // (the top band's inner edge z = 2 is as near: 0.5 away in z).
  const Proximity frame = truth.nearestObstacle({2.5, 0, 1.5}, inf, 0);
  CHECK(frame.kind == TruthKind::Frame);
  CHECK(frame.index == 0);
  CHECK(frame.distance == Approx(std::hypot(0.48, 0.5)));
  // Skipping another pane's glass changes nothing; the opening's middle is 0.5 m from its frame's inner edge.
  CHECK(truth.nearestObstacle({2.5, 0, 1.5}, inf, 1).distance == Approx(0.5));
  const Proximity opening = truth.nearestObstacle({3, 1.5, 1.5}, inf);
  CHECK(opening.kind == TruthKind::Frame);
  CHECK(opening.distance == Approx(0.5));
  // A bounded search that holds nothing reports no hit.
  CHECK_FALSE(truth.nearestObstacle({1, 0, 1.5}, 1.0).hit());
}

TEST_CASE("nearestObstacle: a pane rotated 45 degrees, in front of its face and beyond its edge", "[truth]") {
  // A 1 × 1 m glass pane without frame in the vertical plane through the origin along u = (1, 1, 0)/√2,
  // centred at c = (0, 0, 5) (z ∈ [4.5, 5.5]); the floor is far below.
  Scene s = test::paneRoom();
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-3, -3, 0), Eigen::Vector3d(6, 3, 7));
  const Eigen::Vector3d u = Eigen::Vector3d(1, 1, 0).normalized(), z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d n = u.cross(z), c(0, 0, 5);
  ScenePane p;
  p.corners = {c - 0.5 * u - 0.5 * z, c + 0.5 * u - 0.5 * z, c + 0.5 * u + 0.5 * z, c - 0.5 * u + 0.5 * z};
  p.frame = 0.0;
  s.panes = {p};
  const SceneTruth truth(s);
  const double inf = std::numeric_limits<double>::infinity();
  const Proximity face = truth.nearestObstacle(c + 0.7 * n + 0.2 * u, inf);
  CHECK(face.kind == TruthKind::Glass);
  CHECK(face.distance == Approx(0.7));
  CHECK((face.point - (c + 0.2 * u)).norm() == Approx(0.0).margin(1e-12));
  // 0.3 m beyond the edge along u and 0.4 m off the plane: 0.5 m to the edge (3-4-5).
  const Proximity edge = truth.nearestObstacle(c + 0.8 * u - 0.4 * n + 0.1 * z, inf);
  CHECK(edge.distance == Approx(0.5));
  CHECK((edge.point - (c + 0.5 * u + 0.1 * z)).norm() == Approx(0.0).margin(1e-12));
  // Beyond a corner in all three directions: the corner itself.
  const Eigen::Vector3d corner = c + 0.5 * u + 0.5 * z;
  CHECK(truth.nearestObstacle(corner + 0.2 * u + 0.2 * z + 0.1 * n, inf).distance == Approx(std::sqrt(0.09)));
}

TEST_CASE("paneNear: the pane whose polygon is nearest to a point", "[truth]") {
  const SceneTruth truth(test::paneRoom());
  CHECK(truth.paneNear({3.01, 0.2, 1.5}, {1, 0, 0}) == 0);
  // 0.2 m past the glass's edge, in its plane: the glass (the opening is 0.3 m away).
  CHECK(truth.paneNear({3.0, 0.7, 1.5}, {-1, 0, 0}) == 0);
  CHECK(truth.paneNear({3.0, 1.6, 1.5}, {1, 0, 0}) == 1);
  CHECK(truth.paneNear({3.0, 0, 1.5}, {0, 1, 0}) == -1);  // normal 90° off
  CHECK(truth.paneNear({2.0, 0, 1.5}, {1, 0, 0}) == -1);  // 1 m from it
  CHECK_THROWS_AS(truth.paneNear({NAN, 0, 0}, {1, 0, 0}), Error);
}
