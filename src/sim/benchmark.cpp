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

MeanStd meanStd(const std::vector<double>& values) {
  MeanStd out;
  if (values.empty()) return out;
  for (double v : values) out.avg += v;
  out.avg /= static_cast<double>(values.size());
  if (values.size() > 1) {
    double ss = 0;
    for (double v : values) ss += (v - out.avg) * (v - out.avg);
    out.std = std::sqrt(ss / static_cast<double>(values.size() - 1));
  }
  return out;
}

std::vector<MethodSummary> summarize(const std::vector<RunResult>& runs,
                                     const std::vector<BenchmarkMethod>& methods) {
  std::vector<MethodSummary> out;
  const MethodSummary* oracle = nullptr;
  for (const auto& m : methods) {
    MethodSummary s;
    s.method = m;
    std::vector<double> duration, length, contacts;
    for (const RunResult& r : runs) {
      if (r.method != m.method || r.policy != m.policy) continue;
      ++s.runs;
      s.reached_all += r.reached_all ? 1 : 0;
      duration.push_back(r.duration_s);
      length.push_back(r.path_length_m);
      contacts.push_back(r.contacts);
      s.impacts += r.impacts;
      s.collisions += r.collisions;
      s.last_resort_stops += r.last_resort_stops;
      if (r.min_clearance_m < s.min_clearance_m) {
        s.min_clearance_m = r.min_clearance_m;
        s.speed_at_min_clearance_mps = r.speed_at_min_clearance_mps;
      }
    }
    s.duration_s = meanStd(duration);
    s.path_length_m = meanStd(length);
    s.contacts = meanStd(contacts);
    out.push_back(s);
  }
  for (const auto& s : out)
    if (s.method.method == SimMethod::Oracle && s.runs > 0) oracle = &s;
  if (oracle) {
    for (auto& s : out) {
      if (s.runs == 0) continue;
      if (oracle->duration_s.avg > 0) s.duration_vs_oracle = s.duration_s.avg / oracle->duration_s.avg;
      if (oracle->path_length_m.avg > 0) s.path_vs_oracle = s.path_length_m.avg / oracle->path_length_m.avg;
    }
  }
  return out;
}

BenchmarkResult runBenchmark(const Scene& scene, const BenchmarkConfig& config,
                             const BenchmarkProgressFn& progress) {
  config.validate();
  const auto wall_start = std::chrono::steady_clock::now();
  struct Job {
    BenchmarkMethod method;
    int run = 0;
  };
  std::vector<Job> jobs;
  for (const auto& m : config.methods)
    for (int i = 0; i < config.runs; ++i) jobs.push_back({m, i});
  // Every simulator is built (and so validated) up front: an invalid scene fails before any thread starts.
  std::vector<Simulator> sims;
  sims.reserve(jobs.size());
  for (const Job& j : jobs) {
    SimulatorConfig c = config.simulator;
    c.method = j.method.method;
    if (j.method.policy) c.policy = *j.method.policy;
    c.seed = config.seed + static_cast<std::uint64_t>(j.run);
    sims.emplace_back(scene, c);
  }

  BenchmarkResult result;
  result.scene = scene.name;
  result.runs.resize(jobs.size());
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
      sims[i] = Simulator(scene, sims[i].config());
    }
  };
  const int n = std::min<int>(config.threads, static_cast<int>(jobs.size()));
  std::vector<std::thread> threads;
  for (int k = 0; k < n; ++k) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  result.summary = summarize(result.runs, config.methods);
  for (const auto& r : result.runs) result.sim_time_s += r.sim_time_s;
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace glassnav
