#include "glassnav/planning/path_search.hpp"

#include "glassnav/error.hpp"
#include "planning_helpers.hpp"

#include <catch2/catch.hpp>

#include <limits>
#include <random>

using namespace glassnav;
using glassnav::test::wallWorld;

namespace {

double pathLength(const std::vector<Eigen::Vector3d>& p) {
  double l = 0;
  for (size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

// True when every step of `path` is free on samples 5 mm apart (finer than any check_step used here).
bool stepsFree(const BoxWorld& world, const std::vector<Eigen::Vector3d>& path) {
  for (size_t i = 1; i < path.size(); ++i)
    if (!world.isSegmentFree(path[i - 1], path[i], 0.005)) return false;
  return true;
}

// The 0.2 m lattice alone (no coarse pass), with `repairs` step repairs.
PathSearchConfig latticeOnly(int repairs) {
  PathSearchConfig c;
  c.resolution = 0.2;
  c.coarse_factor = 1;
  c.max_step_repairs = repairs;
  return c;
}

PathSearchConfig fastConfig() {
  PathSearchConfig c;
  c.resolution = 0.2;
  c.region_margin = 20;
  return c;
}

}  // namespace

TEST_CASE("CollisionChecker::isSegmentFree samples at most `step` apart; a bad step is an Error naming it") {
  // A 1 cm slab at x = 0.6 and a 1 mm vehicle: samples 0.25 m apart step over it, 1 cm apart do not.
  BoxWorld world({Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(2, 1, 1)}, 0.001);
  world.addBox({0.6, -1, -1}, {0.61, 1, 1});
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0);
  CHECK(world.isSegmentFree(a, b, 0.3));  // ceil(1 / 0.3) = 4 pieces: x = 0, 0.25, 0.5, 0.75, 1
  CHECK_FALSE(world.isSegmentFree(a, b, 0.01));
  CHECK_THROWS_WITH(world.isSegmentFree(a, b, 0.0),
                    "CollisionChecker::isSegmentFree: step must be > 0 m (got 0)");
  CHECK_THROWS_WITH(world.isSegmentFree(a, b, -0.05),
                    "CollisionChecker::isSegmentFree: step must be > 0 m (got -0.05)");
  CHECK_THROWS_AS(world.isSegmentFree(a, b, std::numeric_limits<double>::infinity()), Error);
}

TEST_CASE("PathSearch: finds the way round a wall, every step free") {
  const BoxWorld world = wallWorld();
  PathSearch search(fastConfig());
  const Eigen::Vector3d start(5, 10, 1.5), goal(15, 10, 1.5);
  const auto r = search.search(world, start, goal);
  REQUIRE(r.ok());
  CHECK(r.path.front() == start);
  CHECK(r.path.back() == goal);
  CHECK(pathLength(r.path) > 12.0);  // straight would be 10 m through the wall
  for (size_t i = 1; i < r.path.size(); ++i) CHECK(world.isSegmentFree(r.path[i - 1], r.path[i], 0.02));
  // Round the end of the wall: some point lies beyond y = 18 or below y = 2.
  bool round = false;
  for (const auto& p : r.path) round = round || p.y() > 18.0 || p.y() < 2.0;
  CHECK(round);
  // Reused buffers give the same answer.
  const auto again = search.search(world, start, goal);
  CHECK(again.path == r.path);
}

TEST_CASE("PathSearch: a step that clips an obstacle between two free lattice points is searched round") {
  // A 2 cm plate at x = 0.3 between the lattice points x = 0.2 and 0.4 (0.2 m lattice from x = 0): both
  // points are free, the step between them is not.
  BoxWorld world({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2)}, 0.001);
  world.addBox({0.29, 0.95, 0.95}, {0.31, 1.05, 1.05});
  const Eigen::Vector3d start(0.2, 1.0, 1.0), goal(1.0, 1.0, 1.0);
  PathSearchConfig c = latticeOnly(0);  // lattice points only: the straight path clips the plate
  c.heuristic_weight = 1.0;
  const auto clipped = PathSearch(c).search(world, start, goal);
  REQUIRE(clipped.ok());
  CHECK_FALSE(stepsFree(world, clipped.path));
  c.max_step_repairs = 8;
  const auto r = PathSearch(c).search(world, start, goal);
  REQUIRE(r.ok());
  CHECK(stepsFree(world, r.path));
  CHECK(r.path.front() == start);
  CHECK(r.path.back() == goal);
  c.max_step_repairs = -1;
  CHECK_THROWS_WITH(PathSearch{c}, Catch::Contains("PathSearchConfig.max_step_repairs must be >= 0 (got -1)"));
}

TEST_CASE("PathSearch: taking clipping points out never turns a path found into no path") {
  // A tube four lattice rows wide, closed by an 8 cm plate between two lattice planes: every route clips
  // it. Once its four crossing points are out the lattice has no path; the path as found comes back.
  BoxWorld world({Eigen::Vector3d(0, 0.9, 0.9), Eigen::Vector3d(2, 1.1, 1.1)}, 0.001);
  world.addBox({0.26, 0.8, 0.8}, {0.34, 1.2, 1.2});
  const auto r = PathSearch(latticeOnly(8)).search(world, {0.1, 1.0, 1.0}, {1.9, 1.0, 1.0});
  REQUIRE(r.ok());
  CHECK_FALSE(stepsFree(world, r.path));
  CHECK(r.path.front() == Eigen::Vector3d(0.1, 1.0, 1.0));
  CHECK(r.path.back() == Eigen::Vector3d(1.9, 1.0, 1.0));
}

TEST_CASE("PathSearch: says no path when a wall closes the bounds") {
  BoxWorld world({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20, 20, 3)});
  world.addBox({9.9, -1, -1}, {10.1, 21, 4});
  PathSearch search(fastConfig());
  const auto r = search.search(world, {5, 10, 1.5}, {15, 10, 1.5});
  CHECK(r.status == PlanStatus::NoPath);
  CHECK(r.path.empty());
  CHECK_THAT(r.message, Catch::Contains("no collision-free path"));
  CHECK(r.expansions > 0);
}

TEST_CASE("PathSearch: blocked or out-of-bounds ends are results") {
  const BoxWorld world = wallWorld();
  PathSearch search(fastConfig());
  CHECK(search.search(world, {10, 10, 1.5}, {15, 10, 1.5}).status == PlanStatus::StartBlocked);
  CHECK(search.search(world, {5, 10, 1.5}, {10, 5, 1.5}).status == PlanStatus::GoalBlocked);
  const auto out = search.search(world, {5, 10, 1.5}, {25, 10, 1.5});
  CHECK(out.status == PlanStatus::OutOfBounds);
  CHECK_THAT(out.message, Catch::Contains("goal lies outside"));
  PathSearchConfig tiny = fastConfig();
  tiny.max_expansions = 10;
  const auto budget = PathSearch(tiny).search(world, {5, 10, 1.5}, {15, 10, 1.5});
  CHECK(budget.status == PlanStatus::NoPath);
  CHECK_THAT(budget.message, Catch::Contains("max_expansions = 10"));
  PathSearchConfig bad;
  bad.heuristic_weight = 0.5;
  CHECK_THROWS_WITH(PathSearch{bad},
                    Catch::Contains("PathSearchConfig.heuristic_weight must be finite and >= 1 (got 0.5)"));
  PathSearchConfig huge;
  huge.max_cells = 1L << 32;
  CHECK_THROWS_WITH(PathSearch{huge},
                    Catch::Contains("PathSearchConfig.max_cells must be in [8, 2^31 - 1] (got 4294967296)"));
}

TEST_CASE("PathSearch: optimal weight finds the shortest grid path in open space") {
  const BoxWorld world({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 4, 2)}, 0.1);
  PathSearchConfig c;
  c.resolution = 0.25;
  c.heuristic_weight = 1.0;
  c.coarse_factor = 1;
  const auto r = PathSearch(c).search(world, {0.5, 0.5, 1.0}, {3.5, 2.0, 1.0});
  REQUIRE(r.ok());
  // Octile length: 6 diagonal + 6 straight cells of 0.25 m.
  CHECK(pathLength(r.path) == Approx(0.25 * (6 * std::sqrt(2.0) + 6)).epsilon(1e-9));
}

TEST_CASE("prunePath: keeps few points, each kept segment free") {
  const BoxWorld world = wallWorld();
  PathSearch search(fastConfig());
  const auto r = search.search(world, {5, 10, 1.5}, {15, 10, 1.5});
  REQUIRE(r.ok());
  const auto keep = prunePath(world, r.path, 0.05);
  REQUIRE(keep.size() >= 3);
  CHECK(keep.size() <= 6);
  CHECK(keep.front() == 0);
  CHECK(keep.back() == r.path.size() - 1);
  for (size_t i = 1; i < keep.size(); ++i)
    CHECK(world.isSegmentFree(r.path[keep[i - 1]], r.path[keep[i]], 0.05));
  const std::vector<Eigen::Vector3d> straight{{1, 1, 1}, {2, 1, 1}, {3, 1, 1}, {4, 1, 1}};
  CHECK(prunePath(world, straight, 0.05) == std::vector<size_t>{0, 3});
  CHECK(prunePath(world, {}, 0.05).empty());
}

TEST_CASE("AxisAlignedBox::rayEntry: analytic entries, misses, starts inside, axis-parallel rays") {
  const AxisAlignedBox box{{1, -1, -1}, {2, 1, 1}};
  CHECK(box.rayEntry({0, 0, 0}, {1, 0, 0}).value() == Approx(1.0));
  CHECK(box.rayEntry({0, 0, 0}, {2, 0, 0}).value() == Approx(0.5));     // t scales with the direction
  CHECK(box.rayEntry({0, 0, 0}, {1, 1, 0}).value() == Approx(1.0));     // enters through the x = 1 face
  CHECK_FALSE(box.rayEntry({0, 0, 0}, {1, 2, 0}));                      // leaves y <= 1 before x = 1
  CHECK_FALSE(box.rayEntry({0, 0, 0}, {-1, 0, 0}));                     // points away
  CHECK_FALSE(box.rayEntry({0, 0, 0}, {1, 0, 0}, 0.5));                 // beyond t_max
  CHECK_FALSE(box.rayEntry({0, 2, 0}, {1, 0, 0}));                      // parallel, outside the y slab
  CHECK(box.rayEntry({1.5, 0, 0}, {0, 0, 1}).value() == Approx(0.0));   // starts inside
  CHECK(box.rayEntry({1.5, 0, -3}, {0, 0, 1}).value() == Approx(2.0));  // zero x and y components
  // Every reported entry lies on the boundary (or at the origin inside), seeded random rays.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o(u(rng), u(rng), u(rng)), d(u(rng), u(rng), u(rng));
    const auto t = box.rayEntry(o, d);
    if (!t) continue;
    ++hits;
    const Eigen::Vector3d p = o + *t * d;
    CHECK(box.grown(1e-9).contains(p));
    if (*t > 0) CHECK_FALSE(box.grown(-1e-9).contains(o + (*t - 1e-6) * d));
  }
  CHECK(hits > 100);
}
