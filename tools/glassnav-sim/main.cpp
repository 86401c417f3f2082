// glassnav-sim: closed-loop simulation of one method over a scene, or the benchmark of tab:sim (every
// method × runs). See docs/SIMULATION.md. Exit code 0; 1 on invalid input; 2 when any run collided; 3 when
// a run ended early because the navigator or a planner failed (its "error" field says why).
#include "../common/progress.hpp"
#include "output.hpp"

#include "glassnav/error.hpp"
#include "glassnav/io/scene.hpp"

#include <CLI/CLI.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

using namespace glassnav;

struct Args {
  std::string scene, method = "proposed", policy = "paper", json, plot, octomap, out = ".";
  std::uint64_t seed = 1;
  bool benchmark = false, quiet = false, no_committed_safe = false;
  int runs = 5, threads = 2, goals = 0;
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

Scene loadWithGoals(const Args& a) {
  Scene scene = loadScene(a.scene);
  if (a.goals > 0 && static_cast<std::size_t>(a.goals) < scene.goals.size()) scene.goals.resize(a.goals);
  return scene;
}

SimulatorConfig baseConfig(const Args& a) {
  SimulatorConfig c;
  if (a.camera_rate > 0) c.camera_rate = a.camera_rate;
  if (a.no_committed_safe) c.navigator.safety.enabled = false;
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

int benchmark(const Args& a) {
  const Scene scene = loadWithGoals(a);
  BenchmarkConfig bc;
  bc.runs = a.runs;
  bc.threads = a.threads;
  bc.seed = a.seed;
  bc.simulator = baseConfig(a);
  const std::size_t total = bc.methods.size() * static_cast<std::size_t>(std::max(0, bc.runs));
  tools::Progress progress("benchmark", total, a.quiet);
  const double cpu_start = cpuSeconds();
  progress.update(0, "starting");
  const BenchmarkResult b = runBenchmark(scene, bc, [&](int done, int, const RunResult& last) {
    const auto reached =
        std::count_if(last.goals.begin(), last.goals.end(), [](const GoalResult& g) { return g.reached; });
    char line[200];
    std::snprintf(line, sizeof line, "%s seed %llu: %.1f s simulated, %.1f s wall, reached %lld/%zu",
                  runLabel(last).c_str(), static_cast<unsigned long long>(last.seed), last.sim_time_s,
                  last.wall_time_s, static_cast<long long>(reached), last.goals.size());
    progress.update(static_cast<std::size_t>(done), line);
  });
  progress.finish();
  const std::string table = sim_tool::markdownTable(b.summary);
  std::cout << table;
  char line[200];
  const double cpu = cpuSeconds() - cpu_start;
  std::snprintf(line, sizeof line,
                "\n%zu runs in %.1f s wall, %.1f s CPU: %.0f simulated s, %.1f simulated s per wall s\n",
                b.runs.size(), b.wall_time_s, cpu, b.sim_time_s,
                b.wall_time_s > 0 ? b.sim_time_s / b.wall_time_s : 0.0);
  const RunTiming t = sim_tool::totalTiming(b.runs);
  char stages[300];
  std::snprintf(stages, sizeof stages,
                "time by stage, summed over runs [s]: render %.1f, depth insertion %.1f, detection %.1f, "
                "surface map %.1f, planning %.1f, navigator %.1f, other %.1f\n",
                t.render, t.depth_insertion, t.detection, t.surface_map, t.planning, t.navigator, t.other);
  std::cout << line << stages;
  std::filesystem::create_directories(a.out);
  const std::filesystem::path dir(a.out);
  nlohmann::json results = sim_tool::benchmarkToJson(b);
  results["cpu_time_s"] = cpu;
  sim_tool::writeText((dir / "results.json").string(), results.dump(1) + "\n");
  sim_tool::writeText((dir / "benchmark.md").string(), "# " + b.scene + ": " + std::to_string(bc.runs) +
                                                           " runs per method\n\n" + table + line + "\n" +
                                                           stages);
  // fig:sim: the first run of each method.
  for (const BenchmarkMethod& m : bc.methods)
    for (const RunResult& r : b.runs)
      if (r.method == m.method && r.policy == m.policy) {
        sim_tool::plotRun(scene, r, (dir / (fileLabel(m) + ".png")).string());
        break;
      }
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
  app.add_option("scene", a.scene, "Scene file (docs/SCENES.md)")->required()->check(CLI::ExistingFile);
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
  app.add_option("--goals", a.goals, "Use only the first N goals of the scene (0: all)")
      ->capture_default_str();
  app.add_option("--camera-rate", a.camera_rate, "RGB-D frame rate [Hz] (0: the simulator default)");
  app.add_option("--max-memory-mb", a.max_memory_mb, "Address-space limit of the process (0: none) [MB]")
      ->capture_default_str();
  app.add_flag("--no-committed-safe", a.no_committed_safe,
               "Navigator without the committed-safe rule (on by default; docs/NAVIGATION.md, \"Flight safety\"), "
               "for comparison only");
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
