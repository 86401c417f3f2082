// The benchmark of tab:sim: methods × runs on worker threads, then the statistics.
#include "glassnav/sim/benchmark.hpp"

#include "glassnav/error.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

namespace glassnav {

std::string BenchmarkMethod::label() const {
  std::string s = toString(method);
  if (policy) s += std::string(" (") + toString(*policy) + ")";
  return s;
}

std::vector<BenchmarkMethod> benchmarkMethods() {
  return {{SimMethod::NonContact, std::nullopt},
          {SimMethod::ContactBased, std::nullopt},
          {SimMethod::Proposed, TouchPolicy::Paper},
          {SimMethod::Proposed, TouchPolicy::Smart},
          {SimMethod::Oracle, std::nullopt}};
}

void BenchmarkConfig::validate() const {
  require(runs >= 1 && runs <= 1000, "BenchmarkConfig.runs", runs, "must be in [1, 1000]");
  require(threads >= 1 && threads <= 256, "BenchmarkConfig.threads", threads, "must be in [1, 256]");
  require(!methods.empty(), "BenchmarkConfig.methods", methods.size(), "must not be empty");
  for (const auto& m : methods)
    require(m.policy.has_value() == hasPolicy(m.method), "BenchmarkConfig.methods", m.label(),
            "needs a policy exactly for the proposed method");
  simulator.validate();
}

BenchmarkResult runBenchmark(const Scene& scene, const BenchmarkConfig& config,
                             const BenchmarkProgressFn& progress) {
  config.validate();
  std::vector<BenchmarkCase> cases;
  for (int i = 0; i < config.runs; ++i) cases.push_back({scene, config.seed + static_cast<std::uint64_t>(i), 0});
  return runBenchmark(cases, config, progress);
}

BenchmarkResult runBenchmark(const std::vector<BenchmarkCase>& cases, const BenchmarkConfig& config,
                             const BenchmarkProgressFn& progress) {
  config.validate();
  if (cases.empty()) fail("runBenchmark: no cases");
  const auto wall_start = std::chrono::steady_clock::now();
  struct Job {
    BenchmarkMethod method;
    int case_index = 0;
  };
  std::vector<Job> jobs;
  for (const auto& m : config.methods)
    for (std::size_t i = 0; i < cases.size(); ++i) jobs.push_back({m, static_cast<int>(i)});
  // Every simulator is built (and so validated) up front: an invalid scene fails before any thread starts.
  std::vector<Simulator> sims;
  sims.reserve(jobs.size());
  for (const Job& j : jobs) {
    SimulatorConfig c = config.simulator;
    c.method = j.method.method;
    if (j.method.policy) c.policy = *j.method.policy;
    const BenchmarkCase& k = cases[static_cast<std::size_t>(j.case_index)];
    c.seed = k.seed;
    sims.emplace_back(k.scene, c);
  }

  BenchmarkResult result;
  result.scene = cases.front().scene.name;
  result.cases = cases;
  result.runs.resize(jobs.size());
  for (const Job& j : jobs) result.case_of_run.push_back(j.case_index);
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  int finished = 0;
  std::exception_ptr error;
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      try {
        RunResult r = sims[i].run();
        std::lock_guard<std::mutex> lock(mutex);
        result.runs[i] = std::move(r);
        ++finished;
        if (progress) progress(finished, static_cast<int>(jobs.size()), result.runs[i]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = jobs.size();  // stop handing out work
        return;
      }
      // The maps of a finished run are no longer needed: release them so memory stays flat.
      sims[i] = Simulator(cases[static_cast<std::size_t>(jobs[i].case_index)].scene, sims[i].config());
    }
  };
  const int n = std::min<int>(config.threads, static_cast<int>(jobs.size()));
  std::vector<std::thread> threads;
  for (int k = 0; k < n; ++k) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  result.summary = summarize(result.runs, config.methods);
  result.ratios = pairedRatios(result.runs, result.case_of_run, config.methods);
  for (const auto& r : result.runs) result.sim_time_s += r.sim_time_s;
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace glassnav
