// The soak's scene generator: seeded, valid, and fair (frames, confidences, a way through, a pane on
// the way to the first goal).
#include "glassnav/error.hpp"
#include "glassnav/sim/random_scene.hpp"
#include "glassnav/sim/simulator.hpp"

#include <string>

#include <catch2/catch.hpp>

using namespace glassnav;

TEST_CASE("randomScene: the same seed gives the same scene; scenes differ between seeds", "[soak]") {
  CHECK(sceneToJson(randomScene(3)) == sceneToJson(randomScene(3)));
  CHECK(sceneToJson(randomScene(3)) != sceneToJson(randomScene(4)));
}

TEST_CASE("randomScene: every scene is fair", "[soak]") {
  const RandomSceneConfig c;
  int glass = 0, openings = 0, doorways = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    INFO("seed " << seed);
    const Scene s = randomScene(seed, c);
    REQUIRE_NOTHROW(s.validate());
    REQUIRE(s.goals.size() == static_cast<size_t>(c.goals));
    bool open_way = false;
    bool on_the_way = false;
    for (const ScenePane& p : s.panes) {
      CHECK(p.frame >= c.min_frame);
      CHECK(p.confidence >= c.min_confidence);
      ++(p.glass ? glass : openings);
      open_way = open_way || !p.glass;
      on_the_way = on_the_way || segmentCrossesPane(p, s.start, s.goals[0]);
    }
    // A doorway is a full-height gap from the floor in the dividing wall: no box covers its middle.
    const double xw = 0.5 * c.length;
    for (double y = 0.5; y < c.width - 0.5; y += 0.05) {
      const Eigen::Vector3d p(xw, y, 1.0);
      bool blocked = false;
      for (const SceneBox& b : s.boxes)
        blocked = blocked || ((p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all());
      bool in_pane = false;
      for (const ScenePane& q : s.panes)
        in_pane = in_pane || (y >= q.corners[0].y() - q.frame && y <= q.corners[1].y() + q.frame);
      if (!blocked && !in_pane) {
        open_way = true;
        ++doorways;
        break;
      }
    }
    CHECK(open_way);
    CHECK(on_the_way);
    CHECK(s.start.x() < xw);
    CHECK(s.goals[0].x() > xw);
  }
  CHECK(glass > 100);
  CHECK(openings > 100);
  CHECK(doorways > 50);
}

TEST_CASE("segmentCrossesPane and RandomSceneConfig::validate", "[soak]") {
  ScenePane p;
  p.corners = {{4, 1, 1}, {4, 2, 1}, {4, 2, 2}, {4, 1, 2}};
  CHECK(segmentCrossesPane(p, {3, 1.5, 1.5}, {5, 1.5, 1.5}));
  CHECK_FALSE(segmentCrossesPane(p, {3, 2.5, 1.5}, {5, 2.5, 1.5}));
  CHECK_FALSE(segmentCrossesPane(p, {3, 1.5, 1.5}, {3.9, 1.5, 1.5}));
  RandomSceneConfig c;
  c.min_confidence = 1.5;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("RandomSceneConfig.min_confidence"));
  c = {};
  c.width = 1.0;
  CHECK_THROWS_WITH(randomScene(1, c), Catch::Contains("RandomSceneConfig.width"));
}

namespace {

RunResult runPaper(std::uint64_t seed) {
  SimulatorConfig c;
  c.method = SimMethod::Proposed;
  c.policy = TouchPolicy::Paper;
  c.seed = seed;
  return Simulator(randomScene(seed), c).run();
}

bool logSays(const RunResult& r, const std::string& text) {
  for (const ModeChange& m : r.log)
    if (m.reason.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

// Two soak findings (docs/RELIABILITY.md), kept as regressions: the paper policy missed a goal the
// oracle reached.
TEST_CASE("soak seed 164: an opening judged unreachable from a partial view is judged again", "[soak]") {
  // From the ready pose of the glass beside it, the opening is seen in part; its touch segment then
  // meets the frame and it becomes an obstacle. Seen whole, it is touched, invalidated and flown through.
  const RunResult r = runPaper(164);
  CHECK(r.reached_all);
  CHECK(r.collisions == 0);
  CHECK(logSays(r, "unreachable"));
  bool invalidated = false;
  for (const TouchRecord& t : r.touches) invalidated = invalidated || t.outcome == TouchOutcome::Invalidated;
  CHECK(invalidated);
}

TEST_CASE("soak seed 175: braked to rest within the map's clearance, the vehicle steps out", "[soak]") {
  // A doorway post seen late: the vehicle stops 0.32 m from it, inside the map's 0.35 m clearance but
  // clear of its own 0.25 m sphere; without the step out no plan could start there.
  const RunResult r = runPaper(175);
  CHECK(r.reached_all);
  CHECK(r.collisions == 0);
  CHECK(logSays(r, "stepping out"));
}
