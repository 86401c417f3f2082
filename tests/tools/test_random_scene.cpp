// The soak's scene generator: seeded, valid, and fair (frames, confidences, a way through, a pane on
// the way to the first goal).
#include "glassnav/error.hpp"
#include "glassnav/sim/random_scene.hpp"
#include "glassnav/sim/scene_truth.hpp"
#include "glassnav/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

using namespace glassnav;

namespace {

std::string slurpFile(const std::string& path) {
  std::ifstream f(path);
  REQUIRE(f.good());
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

}  // namespace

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

// The paper policy's configuration with `seed`, and the soak's `enclosure` scene of a seed.
SimulatorConfig paperConfig(std::uint64_t seed) {
  SimulatorConfig c;
  c.method = SimMethod::Proposed;
  c.policy = TouchPolicy::Paper;
  c.seed = seed;
  return c;
}

Scene enclosureScene(std::uint64_t seed) {
  RandomSceneConfig rc;
  rc.family = SceneFamily::Enclosure;
  return randomScene(seed, rc);
}

RunResult runPaper(std::uint64_t seed, bool committed_safe = NavigatorConfig{}.safety.enabled,
                   bool conservative_clearing = VolumetricMapConfig{}.conservative_clearing) {
  SimulatorConfig c = paperConfig(seed);
  c.navigator.safety.enabled = committed_safe;
  c.navigator.volumetric.conservative_clearing = conservative_clearing;
  return Simulator(randomScene(seed), c).run();
}

}  // namespace

// Two soak findings (docs/RELIABILITY.md), kept as regressions: the paper policy missed a goal the
// oracle reached.
TEST_CASE("soak seed 164: an opening judged unreachable from a partial view is judged again", "[soak]") {
  // From the ready pose of the glass beside it, the opening was seen in part; its touch segment then met
  // the frame and it became an obstacle; seen whole, it was touched, invalidated and flown through. Since
  // issue 15's detector changes (the ring strips at the image border) that partial view no longer gives
  // the unreachable verdict here; the judging again itself is tested in test_navigator_touch.cpp ("an
  // opening judged unreachable from a partial view is judged again once it is seen whole"). The run's
  // outcome stays the regression: every goal, no collision, the opening invalidated.
  const RunResult r = runPaper(164);
  CHECK(r.reached_all);
  CHECK(r.collisions == 0);
  bool invalidated = false;
  for (const TouchRecord& t : r.touches) invalidated = invalidated || t.outcome == TouchOutcome::Invalidated;
  CHECK(invalidated);
}

TEST_CASE("soak seed 175: a doorway post seen late, with and without the committed-safe rule", "[soak]") {
  // A doorway post seen late: without the committed-safe rule the vehicle stopped 0.32 m from it, inside
  // the map's 0.35 m clearance but clear of its own 0.25 m sphere, and stepped out (with the rule it slows
  // before the post instead). That history was recorded with OctoMap's carving (rays to voxel centres,
  // no conservative clearing); since rays end at the mean of their readings (stop 45) this run no longer
  // comes to rest there, and the step out is tested on its own (test_navigator_touch.cpp, "at rest within
  // the map's clearance of a post seen late: the vehicle steps out").
  const RunResult r = runPaper(175, false, false);
  CHECK(r.reached_all);
  CHECK(r.collisions == 0);
  const RunResult safe = runPaper(175, true);
  CHECK(safe.reached_all);
  CHECK(safe.collisions == 0);
  CHECK(safe.last_resort_stops == 0);
}

TEST_CASE("soak enclosure seed 5057: under unobserved space above the take-off, the vehicle looks",
          "[soak]") {
  // Issue 14's held-out soak (docs/RELIABILITY.md, stop 40): the approach to the first pane climbed
  // from take-off and stopped, again and again, each time a little higher, until the body's sphere
  // reached the unobserved space above the take-off point; every level move to look at it then reached
  // into it too, and the vehicle went back and forth under it for the whole run (both goals lost).
  const RunResult r = Simulator(enclosureScene(5057), paperConfig(5057)).run();
  CHECK(r.reached_all);
  CHECK(r.collisions == 0);
  CHECK(r.impacts == 0);
  // It looks: backing off down from under the column (stop 40), or, since stop 44, refusing from rest
  // the plan that would creep up into the column the camera cannot see on the way (blind entry).
  bool looked = false;
  for (const ModeChange& m : r.log)
    looked = looked || m.reason.find(" m down to look at") != std::string::npos ||
             m.reason.find("outside the camera's view on the way") != std::string::npos;
  CHECK(looked);
}

TEST_CASE("soak enclosure seed 5010: a tip that struck a corner post is kept off it", "[soak]") {
  // Issue 14's held-out soak (docs/RELIABILITY.md, stop 46): flying on sideways past the enclosure's
  // corner post at 0.74 m/s, the body 0.08 m clear of it, a module's tip struck the post; the unexpected
  // contact then put glass past the post onto the way to goal 1 (a last-resort stop, goal 1 lost). The
  // simulator did not count it (it logged contacts with glass only).
  const SimulatorConfig c = paperConfig(5010);
  SimulatorConfig without = c;
  without.navigator.safety.tip_obstacle_clearance = 0.0;
  const RunResult struck = Simulator(enclosureScene(5010), without).run();
  CHECK(struck.solid_tip_strikes >= 1);
  REQUIRE(!struck.solid_contact_log.empty());
  const auto strike = std::find_if(struck.solid_contact_log.begin(), struck.solid_contact_log.end(),
                                   [](const ContactRecord& x) { return x.impact; });
  REQUIRE(strike != struck.solid_contact_log.end());
  CHECK(strike->speed > 1.5 * c.navigator.planning.touch.touch_velocity);
  const RunResult r = Simulator(enclosureScene(5010), c).run();
  CHECK(r.solid_tip_strikes == 0);
  CHECK(r.collisions == 0);
  CHECK(r.impacts == 0);
  CHECK(r.reached_all);
}

// ---- Scene families (issue 14) ----

namespace {

const double kHalfFov = [] {
  const PinholeIntrinsics K = simulatorCameraDefaults().intrinsics;
  return std::atan(std::max(K.cy, K.height - 1 - K.cy) / K.fy);
}();

RandomSceneConfig familyConfig(SceneFamily f) {
  RandomSceneConfig c;
  c.family = f;
  return c;
}

}  // namespace

TEST_CASE("randomScene room: the original generator's scenes, byte for byte", "[soak]") {
  // Written by the generator before the families existed (commit 407301a): `soak --scene SEED`.
  for (const char* seed : {"1", "7", "164", "519"}) {
    INFO("seed " << seed);
    const std::string golden =
        slurpFile(std::string(GLASSNAV_SOURCE_DIR) + "/tests/tools/data/room_" + seed + ".json");
    CHECK(sceneToJson(randomScene(std::stoull(seed))) == golden);
    CHECK(sceneToJson(randomScene(std::stoull(seed), familyConfig(SceneFamily::Room))) == golden);
  }
}

TEST_CASE("scene families: names, parsing and errors", "[soak]") {
  CHECK(sceneFamilies().size() == 6);
  for (SceneFamily f : sceneFamilies()) CHECK(sceneFamilyFromString(toString(f)) == f);
  CHECK(std::string(toString(SceneFamily::GlassCorridor)) == "glass-corridor");
  CHECK_THROWS_WITH(sceneFamilyFromString("attic"),
                    Catch::Contains("unknown scene family 'attic'") && Catch::Contains("high-goal"));
  RandomSceneConfig c;
  c.clearance = 0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("RandomSceneConfig.clearance"));
  c = {};
  c.tall_height = 2.0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("RandomSceneConfig.tall_height"));
}

TEST_CASE("reachableGoals: glass and walls block, openings do not, goals need their clearance", "[soak]") {
  // A 6 × 4 × 3 m room (floor, ceiling, walls at y = 0 and 4) split at x = 3 by a wall with a 1.4 × 1.4 m
  // hole holding a pane.
  Scene s;
  s.name = "split";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(6, 4, 3));
  const Eigen::Vector3d grey = Eigen::Vector3d::Constant(0.5);
  s.boxes = {{{-0.1, -0.1, -0.1}, {6.1, 4.1, 0}, grey},  // floor
             {{-0.1, -0.1, 3}, {6.1, 4.1, 3.1}, grey},   // ceiling
             {{-0.1, -0.1, 0}, {6.1, 0, 3}, grey},       // south and north walls
             {{-0.1, 4, 0}, {6.1, 4.1, 3}, grey},       {{2.95, 0, 0}, {3.05, 1.3, 3}, grey},
             {{2.95, 2.7, 0}, {3.05, 4, 3}, grey},      {{2.95, 1.3, 0}, {3.05, 2.7, 0.8}, grey},
             {{2.95, 1.3, 2.2}, {3.05, 2.7, 3}, grey}};
  ScenePane p;
  p.corners = {{3, 1.3, 0.8}, {3, 2.7, 0.8}, {3, 2.7, 2.2}, {3, 1.3, 2.2}};
  p.frame = 0.0;
  s.panes = {p};
  s.start = {1, 2, 1.5};
  s.goals = {{5, 2, 1.5}, {1.5, 3, 1.5}, {1, 3.8, 1.5}};  // beyond the pane, this side, 0.2 m from a wall
  CHECK(reachableGoals(s, 0.45) == std::vector<bool>{false, true, false});
  s.panes[0].glass = false;  // an opening: 1.4 m wide, so 0.45 m clear on every side of its middle
  CHECK(reachableGoals(s, 0.45) == std::vector<bool>{true, true, false});
  CHECK(reachableGoals(s, 0.75) == std::vector<bool>{false, true, false});  // too narrow for 0.75 m
  s.start = {1, 0.1, 1.5};  // the start itself too close to the wall: nothing is reachable
  CHECK(reachableGoals(s, 0.45) == std::vector<bool>{false, false, false});
  CHECK_THROWS_WITH(reachableGoals(s, -1), Catch::Contains("clearance"));
}

TEST_CASE("randomScene families: seeded, valid, fair, and of their shape", "[soak]") {
  for (SceneFamily f : sceneFamilies()) {
    if (f == SceneFamily::Room) continue;
    const RandomSceneConfig c = familyConfig(f);
    CHECK(sceneToJson(randomScene(5, c)) == sceneToJson(randomScene(5, c)));
    CHECK(sceneToJson(randomScene(5, c)) != sceneToJson(randomScene(6, c)));
    int inside = 0, beyond = 0, glass_hidden = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      INFO(toString(f) << " seed " << seed);
      const Scene s = randomScene(seed, c);
      REQUIRE_NOTHROW(s.validate());
      CHECK(parseScene(sceneToJson(s)).name == s.name);  // the Scene loader takes it
      CHECK(s.name == std::string(toString(f)) + "_" + std::to_string(seed));
      REQUIRE(s.goals.size() == static_cast<std::size_t>(c.goals));
      // Fair: start and goals clear of geometry, every goal reachable in the ground truth.
      const SceneTruth truth(s);
      CHECK_FALSE(truth.nearestObstacle(s.start, c.clearance).hit());
      for (const auto& g : s.goals) CHECK_FALSE(truth.nearestObstacle(g, c.clearance).hit());
      for (bool r : reachableGoals(s, c.clearance)) CHECK(r);
      for (const ScenePane& p : s.panes) {
        CHECK(p.frame >= c.min_frame);
        CHECK(p.confidence >= c.min_confidence);
      }
      switch (f) {
        case SceneFamily::Enclosure: {
          REQUIRE((s.panes.size() == 4 || s.panes.size() == 5));
          Eigen::Vector3d centre = Eigen::Vector3d::Zero();
          for (const auto& g : s.paneGeometries()) centre += g.centroid / static_cast<double>(s.panes.size());
          double inradius = 1e9;
          for (const auto& g : s.paneGeometries())
            inradius = std::min(inradius, (g.centroid - centre).head<2>().norm());
          bool any_inside = false, opening = false;
          for (const auto& g : s.goals) any_inside = any_inside || (g - centre).head<2>().norm() < inradius;
          for (const ScenePane& p : s.panes) opening = opening || !p.glass;
          ++(any_inside ? inside : beyond);
          if (any_inside) CHECK(opening);  // the way in
          break;
        }
        case SceneFamily::GlassCorridor: {
          REQUIRE(s.panes.size() >= 4);
          // Every pane is a corridor wall (normal along y), seen from the start at a grazing angle.
          for (const auto& g : s.paneGeometries()) {
            CHECK(std::abs(g.normal.y()) == Approx(1.0));
            const Eigen::Vector3d ray = g.centroid - s.start;
            CHECK(std::asin(std::abs(g.normal.dot(ray)) / ray.norm()) < 40 * M_PI / 180);
          }
          break;
        }
        case SceneFamily::LCorner: {
          // The partition behind the corner (the last box, or the pane) is hidden from the start.
          const Eigen::Vector3d target =
              s.panes.empty() ? Eigen::Vector3d(0.5 * (s.boxes.back().min + s.boxes.back().max))
                              : s.paneGeometries().front().centroid;
          glass_hidden += s.panes.empty() ? 0 : 1;
          const OpaqueHit hit = truth.raycaster().castOpaque(s.start, target - s.start, 0.0, 1.0);
          REQUIRE(hit.hit());
          CHECK(hit.t < 0.95);
          break;
        }
        case SceneFamily::Overhang: {
          CHECK(s.bounds.max().z() == Approx(c.tall_height));
          // Something hangs above the flight level: a box starting above 1.8 m below the ceiling.
          bool above = false;
          for (const SceneBox& b : s.boxes)
            above = above || (b.min.z() >= 1.8 && b.max.z() < c.tall_height - 0.05);
          CHECK(above);
          break;
        }
        case SceneFamily::HighGoal: {
          const Eigen::Vector3d d = s.goals[0] - s.start;
          CHECK(std::atan2(d.z(), d.head<2>().norm()) > kHalfFov);  // out of the camera's view: a climb
          break;
        }
        case SceneFamily::Room:
          break;
      }
    }
    if (f == SceneFamily::Enclosure) {
      CHECK(inside > 0);
      CHECK(beyond > 0);
    }
    if (f == SceneFamily::LCorner) CHECK(glass_hidden > 0);
  }
}
