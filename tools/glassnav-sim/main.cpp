// glassnav-sim: closed-loop simulation of one method over a scene, or the benchmark of tab:sim (every
// method × runs). See docs/SIMULATION.md. Exit code 0; 1 on invalid input; 2 when any run collided; 3 when
// a run ended early because the navigator or a planner failed (its "error" field says why).
#include "../common/progress.hpp"
#include "output.hpp"

#include "glassnav/error.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/sim/goal_sampler.hpp"
#include "glassnav/sim/random_scene.hpp"

#include <CLI/CLI.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

namespace {

using namespace glassnav;

struct Args {
  std::string scene, method = "proposed", policy = "paper", json, plot, octomap, out = ".";
  std::string goals = "0", scenes, families;
  std::uint64_t seed = 1, scene_seed = kHeldOutSceneSeed;
  bool benchmark = false, quiet = false, no_committed_safe = false, strict_glass = false;
  int runs = 5, threads = 2;
  double camera_rate = 0.0;
  double max_memory_mb = 2048.0;
};

// A planner that runs away with memory fails this process quickly instead of swapping the machine.
void limitMemory(double mb) {
  if (!(mb > 0)) return;
  const rlim_t bytes = static_cast<rlim_t>(mb * 1024.0 * 1024.0);
  rlimit lim{bytes, bytes};
  setrlimit(RLIMIT_AS, &lim);
}

int exitCode(const std::vector<RunResult>& runs) {
  bool collided = false, failed = false;
  for (const RunResult& r : runs) {
    collided = collided || r.collisions > 0;
    failed = failed || !r.error.empty();
  }
  return collided ? 2 : failed ? 3 : 0;
}

// User + system CPU time of this process so far [s].
double cpuSeconds() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  const auto sec = [](const timeval& v) {
    return static_cast<double>(v.tv_sec) + 1e-6 * static_cast<double>(v.tv_usec);
  };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

std::string runLabel(const RunResult& r) {
  std::string s = toString(r.method);
  if (r.policy) s += std::string("/") + toString(*r.policy);
  return s;
}

// "random:N" → N (≥ 1); anything else → nullopt. Throws glassnav::Error for a malformed count.
std::optional<int> randomCount(const std::string& spec, const char* option) {
  const std::string prefix = "random:";
  if (spec.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string n = spec.substr(prefix.size());
  if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos || n.size() > 6 || std::stoi(n) < 1)
    fail(option, " '", spec, "': expected random:N with N >= 1");
  return std::stoi(n);
}

// The scene's goals as --goals says: the first N (0: all), or N sampled with `seed` (random:N).
Scene withGoals(Scene scene, const std::string& spec, std::uint64_t seed) {
  if (const auto n = randomCount(spec, "--goals")) {
    GoalSamplerConfig g;
    g.goals = *n;
    scene.goals = sampleGoals(scene, seed, g);
    return scene;
  }
  if (spec.empty() || spec.find_first_not_of("0123456789") != std::string::npos || spec.size() > 6)
    fail("--goals '", spec, "': expected N (the first N goals; 0: all) or random:N");
  const std::size_t n = static_cast<std::size_t>(std::stoi(spec));
  if (n > 0 && n < scene.goals.size()) scene.goals.resize(n);
  return scene;
}

// The scenes of the benchmark: the positional file, or --scenes random:K drawn from the soak's families
// in turn, scene k with seed scene_seed + k.
std::vector<Scene> benchmarkScenes(const Args& a, std::vector<std::uint64_t>& seeds) {
  const std::optional<int> k = a.scenes.empty() ? std::nullopt : randomCount(a.scenes, "--scenes");
  if (!a.scenes.empty() && !k) fail("--scenes '", a.scenes, "': expected random:K");
  if (!k) {
    if (a.scene.empty()) fail("a scene file or --scenes random:K is required");
    seeds.push_back(0);
    return {loadScene(a.scene)};
  }
  if (!a.scene.empty()) fail("give a scene file or --scenes random:K, not both");
  std::vector<SceneFamily> families;
  std::string rest = a.families;
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    families.push_back(sceneFamilyFromString(rest.substr(0, comma)));
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  if (families.empty()) families = sceneFamilies();
  std::vector<Scene> scenes;
  for (int i = 0; i < *k; ++i) {
    RandomSceneConfig c;
    c.family = families[static_cast<std::size_t>(i) % families.size()];
    seeds.push_back(a.scene_seed + static_cast<std::uint64_t>(i));
    scenes.push_back(randomScene(seeds.back(), c));
  }
  return scenes;
}

Scene loadWithGoals(const Args& a) {
  if (a.scene.empty()) fail("a scene file is required without --benchmark");
  return withGoals(loadScene(a.scene), a.goals, a.seed);
}

SimulatorConfig baseConfig(const Args& a) {
  SimulatorConfig c;
  if (a.camera_rate > 0) c.camera_rate = a.camera_rate;
  if (a.no_committed_safe) c.navigator.safety.enabled = false;
  if (a.strict_glass) c.navigator.safety.strict_glass = true;
  return c;
}

int single(const Args& a) {
  const Scene scene = loadWithGoals(a);
  SimulatorConfig c = baseConfig(a);
  c.method = simMethodFromString(a.method);
  c.policy = touchPolicyFromString(a.policy);
  c.seed = a.seed;
  Simulator sim(scene, c);
  tools::Progress progress("sim", scene.goals.size(), a.quiet);
  const RunResult r = sim.run([&](const SimProgress& p) {
    char tail[128];
    std::snprintf(tail, sizeof tail, "goal %d/%d, t = %.0f s simulated, %s", std::min(p.goal + 1, p.goals),
                  p.goals, p.t, toString(p.mode));
    progress.update(static_cast<std::size_t>(p.goal), tail);
  });
  const int reached = static_cast<int>(
      std::count_if(r.goals.begin(), r.goals.end(), [](const GoalResult& g) { return g.reached; }));
  progress.update(scene.goals.size(), "done, reached " + std::to_string(reached) + " goals");
  progress.finish();
  std::cout << sim_tool::runSummary(r);
  if (!a.json.empty()) sim_tool::writeText(a.json, sim_tool::runToJson(r).dump(1) + "\n");
  if (!a.plot.empty()) sim_tool::plotRun(scene, r, a.plot);
  if (!a.octomap.empty()) sim.volumetricMap().save(a.octomap);
  if (!r.error.empty()) std::cerr << "glassnav-sim: the run ended early: " << r.error << "\n";
  return exitCode({r});
}

std::string fileLabel(const BenchmarkMethod& m) {
  std::string s = toString(m.method);
  if (m.policy) s += std::string("_") + toString(*m.policy);
  return s;
}

// Which seeds the table comes from, for the reader of benchmark.md (docs/SIMULATION.md, "Protocol").
std::string seedNote(const Args& a, const std::vector<BenchmarkCase>& cases, std::size_t scenes) {
  std::ostringstream os;
  os << "Run seeds " << a.seed << "-" << a.seed + static_cast<std::uint64_t>(a.runs - 1);
  if (!a.scenes.empty()) {
    const std::uint64_t last = a.scene_seed + scenes - 1;
    os << "; " << scenes << " random scenes, scene seeds " << a.scene_seed << "-" << last
       << (a.scene_seed >= kHeldOutSceneSeed ? " (held out: no parameter was tuned on scene seeds >= "
                                             : " (DEVELOPMENT seeds, not held out: held-out scene seeds start at ")
       << kHeldOutSceneSeed << ")";
  } else {
    os << "; scene " << cases.front().scene.name;
  }
  os << "; goals: " << (randomCount(a.goals, "--goals") ? a.goals + " (sampled per scene and run seed)"
                                                        : a.goals == "0" ? std::string("the scene's") : "first " + a.goals)
     << ".\n";
  return os.str();
}

// Goals per scene and run seed, identical for every method.
std::vector<BenchmarkCase> benchmarkCases(const Args& a, const std::vector<Scene>& scenes,
                                          const std::vector<std::uint64_t>& scene_seeds) {
  std::vector<BenchmarkCase> cases;
  for (std::size_t k = 0; k < scenes.size(); ++k)
    for (int i = 0; i < a.runs; ++i) {
      const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(i);
      cases.push_back({withGoals(scenes[k], a.goals, scene_seeds[k] * 1000003ULL + seed), seed, static_cast<int>(k)});
    }
  return cases;
}

// runBenchmark with a progress line per finished run (naming its scene where there are several).
BenchmarkResult runWithProgress(const Args& a, const std::vector<BenchmarkCase>& cases,
                                const BenchmarkConfig& bc, bool many) {
  const std::size_t total = bc.methods.size() * cases.size();
  tools::Progress progress("benchmark", total, a.quiet);
  progress.update(0, "starting");
  const BenchmarkResult b = runBenchmark(cases, bc, [&](int done, int, const RunResult& last) {
    const auto reached =
        std::count_if(last.goals.begin(), last.goals.end(), [](const GoalResult& g) { return g.reached; });
    char line[260];
    std::snprintf(line, sizeof line, "%s%s%s seed %llu: %.1f s simulated, %.1f s wall, reached %lld/%zu",
                  runLabel(last).c_str(), many ? " " : "", many ? last.scene.c_str() : "",
                  static_cast<unsigned long long>(last.seed), last.sim_time_s, last.wall_time_s,
                  static_cast<long long>(reached), last.goals.size());
    progress.update(static_cast<std::size_t>(done), line);
  });
  progress.finish();
  return b;
}

// The texts of benchmark.md, also kept in results.json for docs/SIMULATION.md.
struct BenchmarkText {
  std::string title, table, intervals, ratios, seeds;
  std::string time, stages;  // the wall and CPU time line, the time by stage
};

std::string timeLine(const BenchmarkResult& b, double cpu) {
  char line[200];
  std::snprintf(line, sizeof line,
                "\n%zu runs in %.1f s wall, %.1f s CPU: %.0f simulated s, %.1f simulated s per wall s\n",
                b.runs.size(), b.wall_time_s, cpu, b.sim_time_s,
                b.wall_time_s > 0 ? b.sim_time_s / b.wall_time_s : 0.0);
  return line;
}

std::string stageLine(const BenchmarkResult& b) {
  const RunTiming t = sim_tool::totalTiming(b.runs);
  char stages[300];
  std::snprintf(stages, sizeof stages,
                "time by stage, summed over runs [s]: render %.1f, depth insertion %.1f, detection %.1f, "
                "surface map %.1f, planning %.1f, navigator %.1f, other %.1f\n",
                t.render, t.depth_insertion, t.detection, t.surface_map, t.planning, t.navigator, t.other);
  return stages;
}

// results.json (with the runs), summary.json (without) and benchmark.md under a.out.
void writeBenchmarkFiles(const Args& a, const BenchmarkResult& b, std::size_t n_cases, double cpu,
                         const BenchmarkText& text) {
  std::filesystem::create_directories(a.out);
  const std::filesystem::path dir(a.out);
  const nlohmann::json protocol = {
      {"scenes", a.scenes.empty() ? nlohmann::json(a.scene) : nlohmann::json(a.scenes)},
      {"scene_seed", a.scenes.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.scene_seed)},
      {"held_out_scene_seed", kHeldOutSceneSeed},
      {"goals", a.goals},
      {"runs", a.runs},
      {"seed", a.seed},
      {"committed_safe", !a.no_committed_safe},
      {"strict_glass", a.strict_glass}};
  for (const bool with_runs : {true, false}) {
    nlohmann::json results = sim_tool::benchmarkToJson(b, with_runs);
    results["cpu_time_s"] = cpu;
    results["protocol"] = protocol;
    // The tables as benchmark.md prints them: docs/SIMULATION.md is generated from them
    // (scripts/make_simulation_doc.py).
    results["markdown"] = {{"title", text.title},   {"seeds", text.seeds},
                           {"table", text.table},   {"intervals", text.intervals},
                           {"ratios", text.ratios}, {"time", text.time + text.stages}};
    sim_tool::writeText((dir / (with_runs ? "results.json" : "summary.json")).string(), results.dump(1) + "\n");
  }
  sim_tool::writeText(
      (dir / "benchmark.md").string(),
      "# " + text.title + ": " + std::to_string(n_cases) + " runs per method\n\n" + text.seeds + "\n" +
          text.table + "\nMeans with 95 % confidence intervals (t interval over the runs):\n\n" +
          text.intervals +
          "\nRatios paired per goal (Σ proposed / Σ baseline over the goals both reached on the same "
          "scene, goals and seed; 95 % bootstrap interval over those cases), beside tab:sim:\n\n" +
          text.ratios + text.time + "\n" + text.stages);
}

// fig:sim: the first run of each method (on the first case).
void plotFirstRuns(const Args& a, const BenchmarkConfig& bc, const BenchmarkResult& b,
                   const std::vector<BenchmarkCase>& cases) {
  const std::filesystem::path dir(a.out);
  for (const BenchmarkMethod& m : bc.methods)
    for (std::size_t i = 0; i < b.runs.size(); ++i)
      if (b.runs[i].method == m.method && b.runs[i].policy == m.policy) {
        sim_tool::plotRun(cases[static_cast<std::size_t>(b.case_of_run[i])].scene, b.runs[i],
                          (dir / (fileLabel(m) + ".png")).string());
        break;
      }
}

int benchmark(const Args& a) {
  std::vector<std::uint64_t> scene_seeds;
  const std::vector<Scene> scenes = benchmarkScenes(a, scene_seeds);
  BenchmarkConfig bc;
  bc.runs = a.runs;
  bc.threads = a.threads;
  bc.seed = a.seed;
  bc.simulator = baseConfig(a);
  bc.validate();
  const std::vector<BenchmarkCase> cases = benchmarkCases(a, scenes, scene_seeds);
  const double cpu_start = cpuSeconds();
  const bool many = scenes.size() > 1;
  const BenchmarkResult b = runWithProgress(a, cases, bc, many);
  BenchmarkText text;
  text.table = sim_tool::markdownTable(b.summary);
  text.intervals = sim_tool::intervalTable(b.summary);
  text.ratios = sim_tool::ratioTable(b.ratios);
  text.seeds = seedNote(a, cases, scenes.size());
  std::cout << text.table << "\n" << text.intervals << "\n" << text.ratios << "\n" << text.seeds;
  const double cpu = cpuSeconds() - cpu_start;
  text.time = timeLine(b, cpu);
  text.stages = stageLine(b);
  std::cout << text.time << text.stages;
  text.title = many ? std::to_string(scenes.size()) + " random scenes" : b.scene;
  writeBenchmarkFiles(a, b, cases.size(), cpu, text);
  plotFirstRuns(a, bc, b, cases);
  for (const RunResult& r : b.runs)
    if (!r.error.empty())
      std::cerr << "glassnav-sim: " << toString(r.method) << " seed " << r.seed << " ended early: " << r.error
                << "\n";
  return exitCode(b.runs);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"glassnav-sim: closed-loop simulation of navigation among glass (docs/SIMULATION.md)"};
  app.add_option("scene", a.scene, "Scene file (docs/SCENES.md); omitted with --scenes random:K")
      ->check(CLI::ExistingFile);
  app.add_flag("--benchmark", a.benchmark, "Run every method (both policies) x --runs and print tab:sim");
  app.add_option("--method", a.method, "proposed | non-contact | contact-based | oracle")
      ->capture_default_str();
  app.add_option("--policy", a.policy, "Touch policy of the proposed method: paper | smart")
      ->capture_default_str();
  app.add_option("--seed", a.seed, "Seed (benchmark: of the first run; run i uses seed + i)")
      ->capture_default_str();
  app.add_option("--json", a.json, "Write the run as JSON");
  app.add_option("--plot", a.plot, "Write a top-down PNG of the run");
  app.add_option("--octomap", a.octomap, "Write the final volumetric map (.bt, glass layer merged)");
  app.add_option("--runs", a.runs, "Benchmark: runs per method")->capture_default_str();
  app.add_option("--threads", a.threads, "Benchmark: worker threads")->capture_default_str();
  app.add_option("--out", a.out, "Benchmark: output directory for results.json, benchmark.md, plots")
      ->capture_default_str();
  app.add_option("--goals", a.goals,
                 "N: the first N goals of the scene (0: all); random:N: N goals sampled from the ground-truth free "
                 "space per seed (docs/SIMULATION.md, \"Protocol\")")
      ->capture_default_str();
  app.add_option("--scenes", a.scenes,
                 "Benchmark: random:K scenes of the soak's generator instead of a scene file (families in turn)");
  app.add_option("--scene-seed", a.scene_seed, "Benchmark: seed of the first random scene (scene k: + k)")
      ->capture_default_str();
  app.add_option("--families", a.families,
                 "Benchmark: comma-separated scene families for --scenes (default: all; docs/RELIABILITY.md)");
  app.add_option("--camera-rate", a.camera_rate, "RGB-D frame rate [Hz] (0: the simulator default)");
  app.add_option("--max-memory-mb", a.max_memory_mb, "Address-space limit of the process (0: none) [MB]")
      ->capture_default_str();
  app.add_flag("--no-committed-safe", a.no_committed_safe,
               "Navigator without the committed-safe rule (on by default; docs/NAVIGATION.md, \"Flight safety\"), "
               "for comparison only");
  app.add_flag("--strict-glass", a.strict_glass,
               "Committed-safe rule with the unresolved-glass layer (off by default; docs/NAVIGATION.md, "
               "\"Unresolved glass\")");
  app.add_flag("--quiet", a.quiet,
               "No progress output (a bar on a terminal; otherwise one line per finished run or goal)");
  CLI11_PARSE(app, argc, argv);
  limitMemory(a.max_memory_mb);
  try {
    return a.benchmark ? benchmark(a) : single(a);
  } catch (const glassnav::Error& e) {
    std::cerr << "glassnav-sim: " << e.what() << "\n";
    return 1;
  }
}
