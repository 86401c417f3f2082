#pragma once
/// @file
/// The simulation benchmark of subsec:exp_planning (tab:sim): every method (the proposed one with both
/// touch policies) × cases (a scene with its goals and a seed), in parallel worker threads, and the
/// table's statistics: mean, std and 95 % confidence intervals per method, and ratios between methods
/// paired per goal (docs/SIMULATION.md, "Protocol").

#include "glassnav/sim/simulator.hpp"

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// Scene seeds of the generator (randomScene) from this one on are held out: no parameter of any method
/// was tuned on them. Development used the soak's seeds 1–1010 and the held-out safety check of issue 14
/// seeds 5001–5200 (docs/SIMULATION.md, "Protocol"; docs/RELIABILITY.md).
inline constexpr std::uint64_t kHeldOutSceneSeed = 7001;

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

/// A two-sided 95 % interval [lo, hi].
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};
/// Student's t quantile t_{0.975, dof} (dof ≥ 1; the table to 30, then the Cornish–Fisher expansion).
double studentT975(int dof);
/// The 95 % confidence interval of the mean of `values` (t interval; [avg, avg] for fewer than 2 values).
Interval meanInterval(const std::vector<double>& values);

/// One scene, with the goals it is flown to, and a seed: every method flies each case once.
struct BenchmarkCase {
  Scene scene;
  std::uint64_t seed = 1;  ///< the simulator's seed for every method on this case
  int scene_index = 0;     ///< which scene of the benchmark (several cases may share one) [-]
}; 
/// The statistics of one method over its runs (a row of tab:sim plus safety counters).
struct MethodSummary {
  BenchmarkMethod method;
  int runs = 0;           ///< runs summarised [-]
  int reached_all = 0;    ///< runs that reached every goal [-]
  MeanStd duration_s;     ///< [s]
  MeanStd path_length_m;  ///< [m]
  MeanStd contacts;       ///< ground-truth contacts with glass [-]
  /// 95 % confidence intervals of the means above (t interval over the runs).
  Interval duration_ci, path_length_ci, contacts_ci;
  int goals = 0;          ///< goals flown over the runs [-]
  int goals_reached = 0;  ///< of which reached [-]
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

/// proposed / baseline of one quantity, paired per goal: Σ method / Σ baseline over the goals that both
/// reached on the same case (scene, goals and seed), with a 95 % percentile bootstrap interval that
/// resamples whole cases (goals of one case are not independent).
struct PairedRatio {
  BenchmarkMethod method, baseline;
  std::string quantity;  ///< "duration", "path_length" or "contacts"
  int goals = 0;         ///< goal pairs summed [-]
  int cases = 0;         ///< cases with at least one pair [-]
  std::optional<double> ratio;  ///< nothing without pairs or with a zero baseline sum [-]
  std::optional<Interval> ci;   ///< nothing with fewer than 2 such cases [-]
};

/// The paired ratios of every proposed row (method) against the non-contact and contact-based rows
/// (baseline) of `methods`: duration and path length for both, contacts against contact-based (the ratios
/// of tab:sim). `case_of_run[i]` is the case of runs[i]; `bootstrap_seed` makes the intervals repeatable.
std::vector<PairedRatio> pairedRatios(const std::vector<RunResult>& runs, const std::vector<int>& case_of_run,
                                      const std::vector<BenchmarkMethod>& methods,
                                      std::uint64_t bootstrap_seed = 1, int resamples = 2000);

/// Everything a benchmark produced.
struct BenchmarkResult {
  std::string scene;                   ///< the scene's name (of the first case when there are several)
  std::vector<BenchmarkCase> cases;    ///< in order
  std::vector<RunResult> runs;         ///< method-major, then case
  std::vector<int> case_of_run;        ///< the index into `cases` of each run
  std::vector<MethodSummary> summary;  ///< one per method, in the order of BenchmarkConfig::methods
  std::vector<PairedRatio> ratios;     ///< pairedRatios of the runs
  double wall_time_s = 0.0;            ///< whole benchmark [s]
  double sim_time_s = 0.0;             ///< simulated time over all runs [s]
};

/// Summaries of `runs` grouped by method and policy, in the order of `methods`.
std::vector<MethodSummary> summarize(const std::vector<RunResult>& runs,
                                     const std::vector<BenchmarkMethod>& methods);

/// Called after each finished run with (finished, total) from the thread that finished it (serialised).
using BenchmarkProgressFn = std::function<void(int finished, int total, const RunResult& last)>;

/// Runs every method × runs on `scene` with `config.threads` workers: case i is the scene with seed
/// `config.seed + i`. Deterministic: the results do not depend on the thread count or order (only wall
/// times and peak_rss_mb do).
BenchmarkResult runBenchmark(const Scene& scene, const BenchmarkConfig& config,
                             const BenchmarkProgressFn& progress = {});
/// Runs every method on every case (config.runs and config.seed are not used: the cases carry the
/// seeds). Throws glassnav::Error for no cases or an invalid case.
BenchmarkResult runBenchmark(const std::vector<BenchmarkCase>& cases, const BenchmarkConfig& config,
                             const BenchmarkProgressFn& progress = {});

}  // namespace glassnav
