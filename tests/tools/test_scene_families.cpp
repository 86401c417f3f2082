// The bundled scene of each hard family (data/scenes/families/<family>.json, written by the generator with
// `soak --family NAME --scene SEED OUT.json`; docs/RELIABILITY.md "Scene families"): every navigator-based
// method flies it without a collision, reaches every goal the ground truth can reach, and where it has
// no path ends at rest hovering (issue 14). Today's navigator fails some of these: they are the targets
// of its committed-safe rule, and stay registered so that they run.
#include "glassnav/sim/benchmark.hpp"
#include "glassnav/sim/random_scene.hpp"
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>

#include <sstream>
#include <string>

using namespace glassnav;

namespace {

// Each collision and the navigator's last two log lines before it, for the failure message.
std::string collisionReport(const RunResult& r) {
  std::ostringstream os;
  for (const CollisionRecord& c : r.collision_log) {
    os << "collision at t = " << c.time << " s, (" << c.position.transpose() << "), " << toString(c.kind)
       << " " << c.index << ", " << c.speed << " m/s\n";
    std::size_t end = 0;
    while (end < r.log.size() && r.log[end].t <= c.time) ++end;
    for (std::size_t i = end >= 2 ? end - 2 : 0; i < end; ++i)
      os << "  log: [" << r.log[i].t << ", " << toString(r.log[i].mode) << ", " << r.log[i].reason << "]\n";
  }
  return os.str();
}

// Each bundled family scene (seed 42), every navigator-based method, with the committed-safe rule on (the
// default; docs/RELIABILITY.md "Scene families").
void checkFamilyScene(const std::string& family) {
  const Scene scene = loadScene(std::filesystem::path(GLASSNAV_SOURCE_DIR) / "data" / "scenes" / "families" /
                                (family + ".json"));
  const std::vector<bool> reachable = reachableGoals(scene, RandomSceneConfig{}.clearance);
  // Non-contact never passes what its detector made a surface of (openings are reported as glass), and
  // with depth through glass bounded it cannot verify a stop beyond one it could not resolve either: it
  // must reach the goals reachable with every pane glass. A goal reachable only through openings it may
  // still reach through one whose masks never gave a surface (the bundled enclosure's north opening,
  // seen only edge-on and through the near panes): it reaches it, or hovers (no_path), never more.
  Scene all_glass = scene;
  for (ScenePane& p : all_glass.panes) p.glass = true;
  const std::vector<bool> reachable_by_vision = reachableGoals(all_glass, RandomSceneConfig{}.clearance);
  BenchmarkConfig bc;
  bc.runs = 1;
  bc.threads = 2;
  bc.methods = {{SimMethod::Proposed, TouchPolicy::Paper},
                {SimMethod::Proposed, TouchPolicy::Smart},
                {SimMethod::Oracle, std::nullopt},
                {SimMethod::NonContact, std::nullopt}};
  const BenchmarkResult b = runBenchmark(scene, bc);
  REQUIRE(b.runs.size() == bc.methods.size());
  for (std::size_t i = 0; i < b.runs.size(); ++i) {
    const RunResult& r = b.runs[i];
    INFO(family << ", " << bc.methods[i].label() << ", seed " << r.seed << "\n" << collisionReport(r));
    CHECK(r.error.empty());
    CHECK(r.collisions == 0);
    CHECK(r.solid_tip_strikes == 0);
    const bool vision_only = bc.methods[i].method == SimMethod::NonContact;
    const std::vector<bool>& goals = vision_only ? reachable_by_vision : reachable;
    REQUIRE(r.goals.size() == goals.size());
    for (std::size_t k = 0; k < goals.size(); ++k) {
      INFO("goal " << k << " (" << (goals[k] ? "reachable" : "no path")
                   << " in the ground truth): " << toString(r.goals[k].status));
      if (goals[k])
        CHECK(r.goals[k].reached);
      else if (vision_only && reachable[k])
        CHECK((r.goals[k].reached || r.goals[k].status == GoalStatus::NoPath));
      else
        CHECK(r.goals[k].status == GoalStatus::NoPath);  // hovered for no_path_hover_time
    }
    if (!r.goals.back().reached) CHECK(r.terminated_safely);  // at rest, collision-free
  }
}

}  // namespace

TEST_CASE("scene family enclosure: navigator methods fly the bundled scene safely", "[family]") {
  checkFamilyScene("enclosure");
}
TEST_CASE("scene family glass-corridor: navigator methods fly the bundled scene safely", "[family]") {
  checkFamilyScene("glass-corridor");
}
TEST_CASE("scene family l-corner: navigator methods fly the bundled scene safely", "[family]") {
  checkFamilyScene("l-corner");
}
TEST_CASE("scene family overhang: navigator methods fly the bundled scene safely", "[family]") {
  checkFamilyScene("overhang");
}
TEST_CASE("scene family high-goal: navigator methods fly the bundled scene safely", "[family]") {
  checkFamilyScene("high-goal");
}
