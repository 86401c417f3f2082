// The experiments of sec:exp as closed-loop runs of the bundled scenes: their outcomes, determinism,
// and a short benchmark.
#include "sim_test_support.hpp"

#include "glassnav/error.hpp"
#include "glassnav/sim/benchmark.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <sstream>

using namespace glassnav;

namespace {

RunResult runScene(const std::string& name, SimMethod method, TouchPolicy policy = TouchPolicy::Paper,
                   std::uint64_t seed = 1) {
  SimulatorConfig c;
  c.method = method;
  c.policy = policy;
  c.seed = seed;
  Simulator sim(loadScene(test::bundledScene(name)), c);
  return sim.run();
}

// The scene pane a touch aimed at (the surface's matched pane).
int touchedPane(const RunResult& r, const TouchRecord& t) {
  for (const SurfaceRecord& s : r.surfaces)
    if (s.surface.id == t.surface_id) return s.pane;
  return -1;
}

double maxHeight(const RunResult& r) {
  double z = -1e9;
  for (const TrackPoint& p : r.track) z = std::max(z, p.position.z());
  return z;
}

}  // namespace

TEST_CASE("glass_door: one touch confirms the door, the vehicle flies round its frame", "[scenario]") {
  const RunResult r = runScene("glass_door", SimMethod::Proposed);
  INFO(r.goals.front().duration << " s, " << r.path_length_m << " m");
  REQUIRE(r.goals.size() == 1);
  CHECK(r.goals[0].status == GoalStatus::Reached);
  CHECK(r.reached_all);
  REQUIRE(r.touches.size() == 1);
  CHECK(r.touches[0].outcome == TouchOutcome::Confirmed);
  CHECK(touchedPane(r, r.touches[0]) == 0);
  CHECK(std::abs(r.touches[0].point.x() - 4.0) < 0.03);  // the contact point lies on the glass
  CHECK(r.contacts == 1);
  CHECK(r.impacts == 0);
  CHECK(r.collisions == 0);
  CHECK(r.terminated_safely);
  // The partition is 2 m high: round the frame means over it, as in the paper.
  CHECK(maxHeight(r) > 2.0 + 0.25);
  CHECK(r.path_length_m > 5.0);
  CHECK(r.path_length_m < 12.0);
}

TEST_CASE("two_glass_room: two touches confirm both windows, no path, safe hover", "[scenario]") {
  const RunResult r = runScene("two_glass_room", SimMethod::Proposed);
  REQUIRE(r.goals.size() == 1);
  CHECK(r.goals[0].status == GoalStatus::NoPath);
  CHECK_FALSE(r.goals[0].reached);
  REQUIRE(r.touches.size() == 2);
  std::set<int> panes;
  for (const TouchRecord& t : r.touches) {
    CHECK(t.outcome == TouchOutcome::Confirmed);
    panes.insert(touchedPane(r, t));
  }
  CHECK(panes == std::set<int>{0, 1});
  CHECK(r.contacts == 2);
  CHECK(r.impacts == 0);
  CHECK(r.collisions == 0);
  CHECK(r.terminated_safely);
  for (const TrackPoint& p : r.track) CHECK(p.position.x() < 4.0 - 0.25);  // never past the windows
}

TEST_CASE("sliding_window: one touch confirms, one invalidates, through the open half", "[scenario]") {
  const RunResult r = runScene("sliding_window", SimMethod::Proposed);
  CHECK(r.goals[0].status == GoalStatus::Reached);
  REQUIRE(r.touches.size() == 2);
  CHECK(r.touches[0].outcome == TouchOutcome::Confirmed);
  CHECK(touchedPane(r, r.touches[0]) == 0);
  CHECK(r.touches[1].outcome == TouchOutcome::Invalidated);
  CHECK(touchedPane(r, r.touches[1]) == 1);
  CHECK(r.openings_crossed == std::vector<int>{1});
  CHECK(r.contacts == 1);
  CHECK(r.impacts == 0);
  CHECK(r.collisions == 0);
  // Both halves were detected as glass (potential surfaces).
  std::set<int> detected;
  for (const SurfaceRecord& s : r.surfaces) detected.insert(s.pane);
  CHECK(detected.count(0) == 1);
  CHECK(detected.count(1) == 1);
}

TEST_CASE("sliding_window: vision alone fails, the oracle and the smart policy get through", "[scenario]") {
  const RunResult non_contact = runScene("sliding_window", SimMethod::NonContact);
  CHECK(non_contact.goals[0].status == GoalStatus::NoPath);
  CHECK(non_contact.contacts == 0);
  CHECK(non_contact.collisions == 0);
  CHECK(non_contact.terminated_safely);

  const RunResult oracle = runScene("sliding_window", SimMethod::Oracle);
  CHECK(oracle.goals[0].status == GoalStatus::Reached);
  CHECK(oracle.contacts == 0);
  CHECK(oracle.openings_crossed == std::vector<int>{1});

  const RunResult smart = runScene("sliding_window", SimMethod::Proposed, TouchPolicy::Smart);
  CHECK(smart.goals[0].status == GoalStatus::Reached);
  CHECK(smart.collisions == 0);
  CHECK(smart.impacts == 0);
  CHECK(smart.path_length_m >= oracle.path_length_m * 0.95);
}

TEST_CASE("glass_door: the contact-based baseline bumps into the glass at speed", "[scenario]") {
  const RunResult r = runScene("glass_door", SimMethod::ContactBased);
  CHECK(r.contacts >= 1);
  CHECK(r.impacts >= 1);
  CHECK(r.bumper_contacts >= r.contacts);
  CHECK(r.collisions == 0);  // the bumper takes the contacts
  CHECK(r.touches.empty());
  CHECK(r.surfaces.empty());
}

TEST_CASE("Simulator: the same seed gives the same run", "[scenario][determinism]") {
  const RunResult a = runScene("glass_door", SimMethod::Proposed, TouchPolicy::Paper, 7);
  const RunResult b = runScene("glass_door", SimMethod::Proposed, TouchPolicy::Paper, 7);
  CHECK(a.duration_s == b.duration_s);
  CHECK(a.path_length_m == b.path_length_m);
  CHECK(a.frames == b.frames);
  REQUIRE(a.touches.size() == b.touches.size());
  for (std::size_t i = 0; i < a.touches.size(); ++i) CHECK(a.touches[i].point == b.touches[i].point);
  REQUIRE(a.track.size() == b.track.size());
  for (std::size_t i = 0; i < a.track.size(); ++i) CHECK(a.track[i].position == b.track[i].position);
  REQUIRE(a.surfaces.size() == b.surfaces.size());
  for (std::size_t i = 0; i < a.surfaces.size(); ++i)
    CHECK(a.surfaces[i].surface.centroid == b.surfaces[i].surface.centroid);
}

TEST_CASE("runBenchmark: every method on the first goals, independent of threads", "[scenario][benchmark]") {
  Scene scene = loadScene(test::bundledScene("benchmark"));
  scene.goals.resize(2);
  BenchmarkConfig bc;
  bc.runs = 1;
  bc.threads = 2;
  int calls = 0;
  const BenchmarkResult b = runBenchmark(scene, bc, [&](int done, int total, const RunResult&) {
    ++calls;
    CHECK(done == calls);
    CHECK(total == 5);
  });
  CHECK(calls == 5);
  REQUIRE(b.runs.size() == 5);
  REQUIRE(b.summary.size() == 5);
  for (const MethodSummary& s : b.summary) {
    INFO(s.method.label());
    CHECK(s.runs == 1);
    // Non-contact avoids every potential surface, and from (13.3, 11.9) it sees the opening at x = 7
    // beside a pillar that hides most of it: the mask's ring lies on the pillar's edge and the opening's
    // post, 3 m apart, and the plane through both is a surface 0.27 m from goal 1, which it then cannot
    // reach (docs/RELIABILITY.md, stop 45). The methods that touch invalidate such a surface.
    if (s.method.method != SimMethod::NonContact) CHECK(s.reached_all == 1);
    CHECK(s.collisions == 0);
    REQUIRE(s.path_vs_oracle);
  }
  for (const RunResult& r : b.runs) {
    INFO(toString(r.method));
    CHECK(r.terminated_safely);
    CHECK(r.goals.front().reached);
  }
  for (const RunResult& r : b.runs)
    if (r.method == SimMethod::Proposed) CHECK(r.impacts == 0);
  // Threads change nothing: the oracle's run equals a run of its own with the same seed.
  SimulatorConfig c = bc.simulator;
  c.method = SimMethod::Oracle;
  c.seed = bc.seed;
  const RunResult alone = Simulator(scene, c).run();
  const RunResult& in_bench = b.runs.back();
  REQUIRE(in_bench.method == SimMethod::Oracle);
  CHECK(alone.path_length_m == in_bench.path_length_m);
  CHECK(alone.duration_s == in_bench.duration_s);
}

TEST_CASE("Simulator: invalid input is refused with the field named", "[scenario]") {
  Scene scene = test::paneRoom();
  SimulatorConfig c;
  c.time_step = 0;
  CHECK_THROWS_WITH(Simulator(scene, c), Catch::Contains("SimulatorConfig.time_step"));
  c = {};
  c.policy = TouchPolicy::NoContact;
  CHECK_THROWS_WITH(Simulator(scene, c), Catch::Contains("SimulatorConfig.policy"));
  c = {};
  scene.goals.clear();
  CHECK_THROWS_WITH(Simulator(scene, c), Catch::Contains("no goals"));
  CHECK_THROWS_WITH(simMethodFromString("tiercel"), Catch::Contains("tiercel"));
  CHECK(simMethodFromString("contact-based") == SimMethod::ContactBased);
  BenchmarkConfig bc;
  bc.runs = 0;
  CHECK_THROWS_WITH(bc.validate(), Catch::Contains("BenchmarkConfig.runs"));
}

TEST_CASE("meanStd and summarize: sample statistics per method", "[benchmark]") {
  const MeanStd m = meanStd({1.0, 2.0, 3.0, 4.0});
  CHECK(m.avg == Approx(2.5));
  CHECK(m.std == Approx(1.2909944));
  CHECK(meanStd({5.0}).std == 0.0);
  std::vector<RunResult> runs(3);
  runs[0].method = SimMethod::Oracle, runs[0].path_length_m = 10, runs[0].duration_s = 20;
  runs[1].method = SimMethod::NonContact, runs[1].path_length_m = 15, runs[1].duration_s = 30,
  runs[1].collisions = 1;
  runs[2].method = SimMethod::NonContact, runs[2].path_length_m = 25, runs[2].duration_s = 50,
  runs[2].reached_all = true;
  const auto s = summarize(runs, benchmarkMethods());
  REQUIRE(s.size() == 5);
  CHECK(s[0].method.method == SimMethod::NonContact);
  CHECK(s[0].runs == 2);
  CHECK(s[0].reached_all == 1);
  CHECK(s[0].collisions == 1);
  CHECK(s[0].path_length_m.avg == 20.0);
  CHECK(*s[0].path_vs_oracle == 2.0);
  CHECK(*s[0].duration_vs_oracle == 2.0);
  CHECK(s[1].runs == 0);
  CHECK_FALSE(s[1].path_vs_oracle);
}

TEST_CASE("glass_door: the flex wire breaks during the touch: aborted, unresolved, flown round as an obstacle",
          "[scenario][fault]") {
  // Where the touch starts in an undisturbed run.
  const RunResult clean = runScene("glass_door", SimMethod::Proposed);
  double touch_start = -1;
  for (const ModeChange& m : clean.log)
    if (m.mode == NavigatorMode::Touching) {
      touch_start = m.t;
      break;
    }
  REQUIRE(touch_start > 0);
  SimulatorConfig c;
  c.flex.fault_start = touch_start + 0.3;  // both wires read 0 V: a rail fault, the sensor "vanished"
  // Long enough to last the flight round: a stop for unobserved space (the committed-safe rule) must not
  // outlast it, or the recovered sensor touches the door again.
  c.flex.fault_end = touch_start + 60.0;
  Simulator sim(loadScene(test::bundledScene("glass_door")), c);
  const RunResult r = sim.run();
  std::ostringstream log;
  for (const ModeChange& m : r.log) log << m.t << " " << toString(m.mode) << ": " << m.reason << "\n";
  INFO("fault " << c.flex.fault_start << " .. " << c.flex.fault_end << " s\n" << log.str());
  REQUIRE(r.touches.size() >= 1);
  CHECK(r.touches[0].outcome == TouchOutcome::Aborted);
  bool returned = false;
  for (const ModeChange& m : r.log) {
    if (m.t > c.flex.fault_start && m.t < c.flex.fault_end) CHECK(m.mode != NavigatorMode::Touching);
    returned = returned || (m.mode == NavigatorMode::Returning && m.reason.find("fault") != std::string::npos);
  }
  CHECK(returned);
  // The door stays unresolved (an obstacle): the partition leaves a way over it, which is flown.
  REQUIRE(r.surfaces.size() >= 1);
  CHECK(r.surfaces[0].surface.state == SurfaceState::Unresolved);
  CHECK(r.goals[0].status == GoalStatus::Reached);
  CHECK(maxHeight(r) > 2.0 + 0.25);
  CHECK(r.collisions == 0);
  CHECK(r.impacts == 0);
  CHECK(r.contacts == 0);  // aborted before the glass
}

TEST_CASE("benchmark goal 1, smart: a detour blocked by glass seen on the way is given up", "[scenario]") {
  // From room B to room E: smart detours round the B|E opening, the detour meets the B|E window, and the
  // decision is taken again with the window known: touching the opening wins. Kept as an obstacle for the
  // goal instead, the opening sent the vehicle round three rooms (82 s against the oracle's 20 s).
  Scene scene = loadScene(test::bundledScene("benchmark"));
  scene.goals.resize(2);
  SimulatorConfig c;
  c.method = SimMethod::Proposed;
  c.policy = TouchPolicy::Smart;
  c.seed = 1;
  const RunResult r = Simulator(scene, c).run();
  REQUIRE(r.goals.size() == 2);
  CHECK(r.reached_all);
  CHECK(r.collisions == 0);
  CHECK(r.goals[1].duration < 40.0);
  bool lifted = false;
  for (const ModeChange& m : r.log) lifted = lifted || m.reason.find("detour choices lifted") != std::string::npos;
  CHECK(lifted);
  bool opening = false;
  for (const TouchRecord& t : r.touches) opening = opening || t.outcome == TouchOutcome::Invalidated;
  CHECK(opening);
}
