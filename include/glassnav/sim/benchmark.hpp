#pragma once
/// @file
/// The simulation benchmark of subsec:exp_planning (tab:sim): every method (the proposed one with both
/// touch policies) × runs over one scene, in parallel worker threads, and the table's statistics.

#include "glassnav/sim/simulator.hpp"

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// One row of the benchmark: a method and, for the proposed one, its touch policy.
struct BenchmarkMethod {
  SimMethod method = SimMethod::Proposed;
  std::optional<TouchPolicy> policy;  ///< set exactly when hasPolicy(method)
  /// "proposed (paper)", "non-contact", ...
  std::string label() const;
};

/// The rows of tab:sim in order: non-contact, contact-based, proposed (paper), proposed (smart), oracle.
std::vector<BenchmarkMethod> benchmarkMethods();

/// Parameters of a benchmark.
struct BenchmarkConfig {
  int runs = 5;               ///< runs per method; run i of every method uses seed `seed + i` [-]
  int threads = 2;            ///< worker threads (runs are independent) [-]
  std::uint64_t seed = 1;     ///< first seed
  SimulatorConfig simulator;  ///< everything but method, policy and seed
  std::vector<BenchmarkMethod> methods = benchmarkMethods();

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Average and sample standard deviation (0 for a single value).
struct MeanStd {
  double avg = 0.0;
  double std = 0.0;
};
MeanStd meanStd(const std::vector<double>& values);

/// The statistics of one method over its runs (a row of tab:sim plus safety counters).
struct MethodSummary {
  BenchmarkMethod method;
  int runs = 0;           ///< runs summarised [-]
  int reached_all = 0;    ///< runs that reached every goal [-]
  MeanStd duration_s;     ///< [s]
  MeanStd path_length_m;  ///< [m]
  MeanStd contacts;       ///< ground-truth contacts with glass [-]
  int impacts = 0;        ///< total over the runs [-]
  int collisions = 0;     ///< total over the runs [-]
  /// Smallest RunResult::min_clearance_m over the runs (+∞ without geometry) and the speed of that run
  /// at that moment [m], [m/s].
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double speed_at_min_clearance_mps = 0.0;
  int last_resort_stops = 0;  ///< total over the runs [-]
  /// avg duration / avg path length relative to the oracle's row (nothing without an oracle row) [-].
  std::optional<double> duration_vs_oracle, path_vs_oracle;
};

/// Everything a benchmark produced.
struct BenchmarkResult {
  std::string scene;
  std::vector<RunResult> runs;         ///< method-major, then run index
  std::vector<MethodSummary> summary;  ///< one per method, in the order of BenchmarkConfig::methods
  double wall_time_s = 0.0;            ///< whole benchmark [s]
  double sim_time_s = 0.0;             ///< simulated time over all runs [s]
};

/// Summaries of `runs` grouped by method and policy, in the order of `methods`.
std::vector<MethodSummary> summarize(const std::vector<RunResult>& runs,
                                     const std::vector<BenchmarkMethod>& methods);

/// Called after each finished run with (finished, total) from the thread that finished it (serialised).
using BenchmarkProgressFn = std::function<void(int finished, int total, const RunResult& last)>;

/// Runs every method × runs on `scene` with `config.threads` workers. Deterministic: the results do not
/// depend on the thread count or order (only wall times and peak_rss_mb do).
BenchmarkResult runBenchmark(const Scene& scene, const BenchmarkConfig& config,
                             const BenchmarkProgressFn& progress = {});

}  // namespace glassnav
