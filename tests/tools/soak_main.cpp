// Randomized soak (issue: reliability): every method on N seeded random glass scenes. Fails (exit 1)
// when the proposed method collides or impacts, a navigator-based method's module tip strikes a box or
// frame, the proposed method misses a goal that the oracle reached, or a run ends with an error or past
// its bound in simulated time. Prints the counts as JSON on stdout.
//
//   soak N [first_seed] [threads] [--family NAME] [--segmenter-noise] [--wall-touch-limit X]
//        [--no-committed-safe] [--strict-glass]
//     --strict-glass: the committed-safe rule with its unresolved-glass layer (CommittedSafetyConfig::
//     strict_glass, off by default; docs/RELIABILITY.md)
//     --no-committed-safe: the navigator without the committed-safe rule (NavigatorConfig::safety.enabled,
//     on by default, docs/NAVIGATION.md), for comparison; --committed-safe (the default) is still accepted
//     e.g. soak 10 (CI), soak 200 (docs/RELIABILITY.md)
//     --family NAME: scenes of that family (random_scene.hpp; default room, the original generator).
//     Outside room, a collision of any navigator-based method (proposed, oracle, non-contact) fails too
//     (issue 14's target), and every goal of the scene is reachable in the ground truth (fair);
//     --segmenter-noise: a real segmenter's errors on the masks (SegmenterNoiseConfig defaults); goals the
//     oracle reached but proposed missed are then reported without failing (safety still fails);
//     --wall-touch-limit X: also fails when proposed touches walls (a touch aimed at no pane) more than X
//     times per run on average (issue 15's target is 0.2; wall touches are always counted)
//   soak --scene SEED OUT.json [--family NAME]   writes one random scene, to replay it with glassnav-sim
#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/sim/benchmark.hpp"
#include "glassnav/sim/random_scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <string>

using namespace glassnav;

namespace {

struct Counts {
  int runs = 0, goals = 0, reached = 0, collisions = 0, impacts = 0, contacts = 0, errors = 0, overtime = 0;
  int wall_touches = 0, last_resort_stops = 0, solid_tip_strikes = 0;
  double sim_time = 0.0;
  double min_clearance = std::numeric_limits<double>::infinity();  // over the runs [m]
  double speed_at_min_clearance = 0.0;                             // [m/s]
};

// A touch aimed at no pane (glass or opening) of the scene: at a false positive on a wall or a box.
// Its point is the contact point or the aim point; a pane within 0.3 m of it, frame included, owns it.
// " (first at t = …, (x, y, z), box or frame i, v m/s)" of a run's first solid tip strike.
std::string firstStrike(const RunResult& r) {
  for (const ContactRecord& c : r.solid_contact_log)
    if (c.impact) {
      char b[160];
      std::snprintf(b, sizeof b, " (first at t = %.2f s, (%.2f, %.2f, %.2f), solid %d, %.2f m/s)", c.time,
                    c.point.x(), c.point.y(), c.point.z(), c.pane, c.speed);
      return b;
    }
  return {};
}

int wallTouches(const Scene& scene, const RunResult& r) {
  int n = 0;
  for (const TouchRecord& t : r.touches) {
    bool on_pane = false;
    for (const ScenePane& pane : scene.panes) {
      const PaneGeometry g = paneGeometry(pane);
      const Eigen::Vector2d q = g.plane_frame.to2d(t.point);
      const bool near_plane = std::abs(g.plane().signedDistance(t.point)) < 0.3;
      if (near_plane && (contains(g.frame_outline, q) || distanceToPolygon(g.frame_outline, q) < 0.3))
        on_pane = true;
    }
    n += on_pane ? 0 : 1;
  }
  return n;
}

nlohmann::json toJson(const Counts& c) {
  return {{"runs", c.runs},
          {"goals", c.goals},
          {"reached", c.reached},
          {"collisions", c.collisions},
          {"impacts", c.impacts},
          {"contacts", c.contacts},
          {"errors", c.errors},
          {"overtime", c.overtime},
          {"sim_time_s", c.sim_time},
          {"wall_touches", c.wall_touches},
          {"last_resort_stops", c.last_resort_stops},
          {"solid_tip_strikes", c.solid_tip_strikes},
          {"min_clearance_m",
           std::isfinite(c.min_clearance) ? nlohmann::json(c.min_clearance) : nlohmann::json(nullptr)},
          {"speed_at_min_clearance_mps", c.speed_at_min_clearance}};
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::cerr
        << "usage: soak N [first_seed] [threads] [--family NAME] [--segmenter-noise] [--wall-touch-limit X] "
           "[--no-committed-safe] [--strict-glass] "
           "| soak --scene SEED OUT.json [--family NAME]\n";
    return argc < 2 ? 1 : 0;
  }
  RandomSceneConfig scene_config;
  std::vector<std::string> pos;
  bool noise = false;
  bool committed_safe = NavigatorConfig{}.safety.enabled;
  bool strict_glass = NavigatorConfig{}.safety.strict_glass;
  double wall_touch_limit = -1.0;  // none
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--family") {
      if (i + 1 >= argc) fail("soak --family: expected a family name");
      scene_config.family = sceneFamilyFromString(argv[++i]);
    } else if (arg == "--segmenter-noise")
      noise = true;
    else if (arg == "--committed-safe")
      committed_safe = true;
    else if (arg == "--no-committed-safe")
      committed_safe = false;
    else if (arg == "--strict-glass")
      strict_glass = true;
    else if (arg == "--wall-touch-limit" && i + 1 < argc)
      wall_touch_limit = std::stod(argv[++i]);
    else
      pos.push_back(arg);
  }
  if (pos.at(0) == "--scene") {
    if (pos.size() != 3) fail("soak --scene: expected SEED OUT.json [--family NAME]");
    saveScene(randomScene(std::stoull(pos[1]), scene_config), pos[2]);
    return 0;
  }
  const bool room = scene_config.family == SceneFamily::Room;
  const int n = std::stoi(pos.at(0));
  const std::uint64_t first = pos.size() > 1 ? std::stoull(pos[1]) : 1;
  BenchmarkConfig bc;
  bc.runs = 1;
  bc.threads = pos.size() > 2 ? std::stoi(pos[2]) : 2;
  bc.simulator.segmenter_noise.enabled = noise;
  bc.simulator.navigator.safety.enabled = committed_safe;
  bc.simulator.navigator.safety.strict_glass = strict_glass;
  bc.validate();
  const double bound_per_goal = bc.simulator.goal_timeout + 10.0;  // a goal never runs past its timeout

  std::map<std::string, Counts> per_method;
  int violations = 0, oracle_goals = 0, oracle_reached = 0, proposed_missed = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
    const Scene scene = randomScene(seed, scene_config);
    bc.seed = seed;
    const BenchmarkResult b = runBenchmark(scene, bc);
    const RunResult* oracle = nullptr;
    for (const RunResult& r : b.runs)
      if (r.method == SimMethod::Oracle) oracle = &r;
    for (const RunResult& r : b.runs) {
      std::string label = toString(r.method);
      if (r.policy) label += std::string("/") + toString(*r.policy);
      Counts& c = per_method[label];
      ++c.runs;
      c.goals += static_cast<int>(r.goals.size());
      for (const GoalResult& g : r.goals) c.reached += g.reached ? 1 : 0;
      c.collisions += r.collisions;
      c.impacts += r.impacts;
      c.contacts += r.contacts;
      c.wall_touches += wallTouches(scene, r);
      c.sim_time += r.sim_time_s;
      c.last_resort_stops += r.last_resort_stops;
      c.solid_tip_strikes += r.solid_tip_strikes;
      if (r.min_clearance_m < c.min_clearance)
        c.min_clearance = r.min_clearance_m, c.speed_at_min_clearance = r.speed_at_min_clearance_mps;
      const auto fail_run = [&](const std::string& why) {
        ++violations;
        std::cerr << "soak: seed " << seed << ", " << label << ": " << why << "\n";
      };
      if (!r.error.empty()) ++c.errors, fail_run("ended early: " + r.error);
      if (r.sim_time_s > bound_per_goal * static_cast<double>(r.goals.size()) + bc.simulator.calibration_time)
        ++c.overtime, fail_run("ran " + std::to_string(r.sim_time_s) + " simulated s");
      const auto first_collision = [&] {
        const CollisionRecord& x = r.collision_log.front();
        char b[160];
        std::snprintf(b, sizeof b, " (first at t = %.2f s, (%.2f, %.2f, %.2f), %s %d, %.2f m/s)", x.time,
                      x.position.x(), x.position.y(), x.position.z(), toString(x.kind), x.index, x.speed);
        return std::string(b);
      };
      // Outside the room family every navigator-based method must be collision-free (issue 14).
      if (!room && r.method != SimMethod::Proposed && r.method != SimMethod::ContactBased && r.collisions > 0)
        fail_run(std::to_string(r.collisions) + " collision(s)" + first_collision());
      // A module's tip striking a box or frame is a collision of the vehicle too (the tips reach past
      // the safety sphere), for every navigator-based method in every family.
      if (r.method != SimMethod::ContactBased && r.solid_tip_strikes > 0)
        fail_run(std::to_string(r.solid_tip_strikes) + " solid tip strike(s)" + firstStrike(r));
      if (r.method != SimMethod::Proposed) continue;
      if (r.collisions > 0)
        fail_run(std::to_string(r.collisions) + " collision(s)" + (r.collision_log.empty() ? "" : first_collision()));
      if (r.impacts > 0) fail_run(std::to_string(r.impacts) + " impact(s)");
      for (size_t k = 0; oracle && k < r.goals.size() && k < oracle->goals.size(); ++k)
        if (oracle->goals[k].reached && !r.goals[k].reached) {
          ++proposed_missed;
          const std::string why = "goal " + std::to_string(k) + " reached by the oracle but not here (" +
                                  toString(r.goals[k].status) + ")";
          // With segmenter noise the oracle keeps its knowledge of which panes are glass while missed
          // frames and false positives cost proposed goals: reported, not a violation (safety still is).
          if (noise)
            std::cerr << "soak: seed " << seed << ", " << label << ": " << why << " [noise: reported]\n";
          else
            fail_run(why);
        }
    }
    for (size_t k = 0; oracle && k < oracle->goals.size(); ++k) {
      ++oracle_goals;
      oracle_reached += oracle->goals[k].reached ? 1 : 0;
    }
    std::fprintf(stderr, "\rsoak: %d/%d scenes, %d violation(s)", i + 1, n, violations);
  }
  std::fputs("\n", stderr);
  for (const auto& [label, c] : per_method)
    if (wall_touch_limit >= 0 && label.rfind("proposed", 0) == 0 && c.wall_touches > wall_touch_limit * c.runs) {
      ++violations;
      std::cerr << "soak: " << label << ": " << c.wall_touches << " wall touches in " << c.runs << " runs (> "
                << wall_touch_limit << " per run)\n";
    }
  nlohmann::json out;
  out["family"] = toString(scene_config.family);
  out["scenes"] = n;
  out["first_seed"] = first;
  out["segmenter_noise"] = noise;
  out["committed_safe"] = committed_safe;
  out["strict_glass"] = strict_glass;
  out["violations"] = violations;
  out["oracle_goals"] = oracle_goals;
  out["oracle_reached"] = oracle_reached;
  out["proposed_missed_oracle_goals"] = proposed_missed;
  for (const auto& [label, c] : per_method) out["methods"][label] = toJson(c);
  std::cout << out.dump(1) << "\n";
  return violations == 0 ? 0 : 1;
} catch (const Error& e) {
  std::cerr << "soak: " << e.what() << "\n";
  return 2;
}
