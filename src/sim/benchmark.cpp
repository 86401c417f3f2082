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

namespace {

// One run of the benchmark: a method on a case.
struct Job {
  BenchmarkMethod method;
  int case_index = 0;
};

std::vector<Job> makeJobs(const BenchmarkConfig& config, const std::vector<BenchmarkCase>& cases) {
  std::vector<Job> jobs;
  for (const auto& m : config.methods)
    for (std::size_t i = 0; i < cases.size(); ++i) jobs.push_back({m, static_cast<int>(i)});
  return jobs;
}

// Every simulator is built (and so validated) up front: an invalid scene fails before any thread starts.
std::vector<Simulator> makeSimulators(const std::vector<Job>& jobs, const std::vector<BenchmarkCase>& cases,
                                      const BenchmarkConfig& config) {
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
  return sims;
}

// Runs sims[i] into result.runs[i] on up to `threads` workers; rethrows the first exception of a run.
void runJobs(const std::vector<Job>& jobs, std::vector<Simulator>& sims,
             const std::vector<BenchmarkCase>& cases, int threads, const BenchmarkProgressFn& progress,
             BenchmarkResult& result) {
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
  const int n = std::min<int>(threads, static_cast<int>(jobs.size()));
  std::vector<std::thread> pool;
  for (int k = 0; k < n; ++k) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

BenchmarkResult runBenchmark(const std::vector<BenchmarkCase>& cases, const BenchmarkConfig& config,
                             const BenchmarkProgressFn& progress) {
  config.validate();
  if (cases.empty()) fail("runBenchmark: no cases");
  const auto wall_start = std::chrono::steady_clock::now();
  const std::vector<Job> jobs = makeJobs(config, cases);
  std::vector<Simulator> sims = makeSimulators(jobs, cases, config);

  BenchmarkResult result;
  result.scene = cases.front().scene.name;
  result.cases = cases;
  result.runs.resize(jobs.size());
  for (const Job& j : jobs) result.case_of_run.push_back(j.case_index);
  runJobs(jobs, sims, cases, config.threads, progress, result);

  result.summary = summarize(result.runs, config.methods);
  result.ratios = pairedRatios(result.runs, result.case_of_run, config.methods);
  for (const auto& r : result.runs) result.sim_time_s += r.sim_time_s;
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace glassnav
