#include "glassnav/error.hpp"
#include "glassnav/sim/goal_sampler.hpp"
#include "glassnav/sim/random_scene.hpp"
#include "glassnav/sim/scene_truth.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace glassnav;

namespace {

// A 10 × 4 × 2 m room split at x = 5 by a 0.2 m wall over y ∈ [0, 3]: the way round is the gap y ∈ [3, 4].
Scene wallWithGap(double wall_to_y = 3.0) {
  Scene s;
  s.name = "gap";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 4, 2));
  s.boxes.push_back({Eigen::Vector3d(4.9, -0.5, -0.5), Eigen::Vector3d(5.1, wall_to_y, 2.5), Eigen::Vector3d::Constant(0.5)});
  s.start = Eigen::Vector3d(1.5, 1.0, 1.0);
  s.goals = {Eigen::Vector3d(8.5, 1.0, 1.0)};
  return s;
}

// The same room split by a full wall with one 1.2 × 1.2 m pane in it.
Scene wallWithPane(bool glass) {
  Scene s = wallWithGap(4.5);
  s.boxes.clear();
  s.boxes.push_back({Eigen::Vector3d(4.9, -0.5, -0.5), Eigen::Vector3d(5.1, 1.4, 2.5), Eigen::Vector3d::Constant(0.5)});
  s.boxes.push_back({Eigen::Vector3d(4.9, 2.6, -0.5), Eigen::Vector3d(5.1, 4.5, 2.5), Eigen::Vector3d::Constant(0.5)});
  s.boxes.push_back({Eigen::Vector3d(4.9, 1.4, -0.5), Eigen::Vector3d(5.1, 2.6, 0.4), Eigen::Vector3d::Constant(0.5)});
  s.boxes.push_back({Eigen::Vector3d(4.9, 1.4, 1.6), Eigen::Vector3d(5.1, 2.6, 2.5), Eigen::Vector3d::Constant(0.5)});
  ScenePane p;
  p.corners = {{5, 1.4, 0.4}, {5, 2.6, 0.4}, {5, 2.6, 1.6}, {5, 1.4, 1.6}};
  p.glass = glass;
  p.frame = 0.0;
  s.panes.push_back(p);
  return s;
}

}  // namespace

TEST_CASE("groundTruthPathLength: open space, round a wall end, and a wall with no way through") {
  Scene open = wallWithGap();
  open.boxes.clear();
  const auto straight = groundTruthPathLength(open, open.start, open.goals[0]);
  REQUIRE(straight);
  CHECK(*straight == Approx(7.0).margin(0.05));

  const Scene gap = wallWithGap();
  const auto round = groundTruthPathLength(gap, gap.start, gap.goals[0]);
  REQUIRE(round);
  // The taut string: tangent to the 0.45 m clearance circle round each wall corner, the arc over it to
  // its top, 0.2 m along the wall's end. The grid path through cell centres is a little longer.
  const double r = 0.45, d = (Eigen::Vector2d(4.9, 3.0) - Eigen::Vector2d(1.5, 1.0)).norm();
  const double to_a = std::atan2(1.0 - 3.0, 1.5 - 4.9) + 2 * M_PI;  // direction corner → start [rad]
  const double tangent = to_a - std::acos(r / d);                   // the tangent point's direction [rad]
  const double taut = 2 * (std::sqrt(d * d - r * r) + r * (tangent - M_PI / 2)) + 0.2;
  CHECK(taut == Approx(8.62).margin(0.01));
  CHECK(*round >= taut - 1e-6);
  CHECK(*round <= taut + 0.3);

  const Scene closed = wallWithGap(4.5);
  CHECK_FALSE(groundTruthPathLength(closed, closed.start, closed.goals[0]));
}

TEST_CASE("groundTruthPathLength: an opening lets the path through, glass does not") {
  const Scene opening = wallWithPane(false), glass = wallWithPane(true);
  const auto through = groundTruthPathLength(opening, Eigen::Vector3d(1.5, 2, 1), Eigen::Vector3d(8.5, 2, 1));
  REQUIRE(through);
  CHECK(*through == Approx(7.0).margin(0.1));
  CHECK_FALSE(groundTruthPathLength(glass, Eigen::Vector3d(1.5, 2, 1), Eigen::Vector3d(8.5, 2, 1)));
}

TEST_CASE("sampleGoals: fair goals with something in the way of every leg, repeatable per seed") {
  const Scene gap = wallWithGap();
  GoalSamplerConfig c;
  c.goals = 6;
  const auto goals = sampleGoals(gap, 11, c);
  REQUIRE(goals.size() == 6);
  CHECK(sampleGoals(gap, 11, c) == goals);
  CHECK(sampleGoals(gap, 12, c) != goals);
  const SceneTruth truth(gap);
  Eigen::Vector3d from = gap.start;
  for (const Eigen::Vector3d& g : goals) {
    CHECK((g.array() >= gap.bounds.min().array() + c.bounds_clearance - 1e-9).all());
    CHECK((g.array() <= gap.bounds.max().array() - c.bounds_clearance + 1e-9).all());
    CHECK_FALSE(truth.nearestObstacle(g, c.clearance).hit());
    const double straight = (g - from).norm();
    CHECK(straight >= c.min_separation);
    const auto length = groundTruthPathLength(gap, from, g, c.clearance, c.resolution);
    REQUIRE(length);
    CHECK(*length >= c.min_detour_ratio * straight - 1e-6);
    // Only a leg that crosses the wall's line can be that much longer than its straight line here.
    CHECK((from.x() - 5.0) * (g.x() - 5.0) < 0);
    from = g;
  }
}

TEST_CASE("sampleGoals: open space has no fair leg, and bad configs are rejected") {
  Scene open = wallWithGap();
  open.boxes.clear();
  GoalSamplerConfig c;
  c.goals = 1;
  c.max_draws = 200;
  CHECK_THROWS_AS(sampleGoals(open, 1, c), Error);
  c.min_detour_ratio = 1.0;
  CHECK(sampleGoals(open, 1, c).size() == 1);
  c.min_detour_ratio = 0.9;
  CHECK_THROWS_WITH(sampleGoals(open, 1, c), Catch::Contains("min_detour_ratio"));
  c = {};
  c.resolution = 0.0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("resolution"));
}

TEST_CASE("sampleGoals: every family of the soak's generator gives ten fair goals") {
  for (const SceneFamily f : sceneFamilies()) {
    RandomSceneConfig rc;
    rc.family = f;
    const Scene s = randomScene(7001, rc);
    GoalSamplerConfig c;
    const auto goals = sampleGoals(s, 1, c);
    INFO(toString(f));
    CHECK(goals.size() == 10);
    Scene with = s;
    with.goals = goals;
    CHECK_NOTHROW(with.validate());
  }
}
