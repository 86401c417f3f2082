#pragma once
// Outputs of glassnav-sim: the run JSON, results.json, the tab:sim markdown table and the top-down plot.

#include "glassnav/sim/benchmark.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace glassnav::sim_tool {

/// v rounded to 1 mm (and 1 ms, 0.001 of anything): what the JSON outputs keep.
double round3(double v);
/// [x, y, z] rounded by round3 [m].
nlohmann::json vec(const Eigen::Vector3d& v);
/// Clearances to 0.1 mm, so that a graze (a small negative value) never rounds to 0; null when +∞ [m].
nlohmann::json clearanceJson(double v);

/// The one-run object of docs/SIMULATION.md.
nlohmann::json runToJson(const RunResult& run);
/// RunResult::timing as {"render": s, "depth_insertion": s, ...} [s].
nlohmann::json timingToJson(const RunTiming& timing);
/// The stages of every run added up (worker-thread seconds, so they exceed the wall time with threads) [s].
RunTiming totalTiming(const std::vector<RunResult>& runs);
/// results.json: {"scene", "cases", "runs", "summary", "ratios"} plus timing; without the runs
/// (`with_runs` false): summary.json, small enough to commit (docs/results/).
nlohmann::json benchmarkToJson(const BenchmarkResult& result, bool with_runs = true);
/// tab:sim as a markdown table (duration, path length, contacts avg/std, impacts, collisions, ratios).
std::string markdownTable(const std::vector<MethodSummary>& summary);
/// The 95 % intervals of the means and the goals reached per method, as a markdown table.
std::string intervalTable(const std::vector<MethodSummary>& summary);
/// The paired ratios beside the paper's (tab:sim), as a markdown table.
std::string ratioTable(const std::vector<PairedRatio>& ratios);
/// A short human-readable summary of one run.
std::string runSummary(const RunResult& run);
/// Writes `text` to `path`; throws glassnav::Error naming the path on failure.
void writeText(const std::string& path, const std::string& text);

/// Top-down PNG of a run like fig:sim: walls, panes (glass, openings), the final glass map by state,
/// the track coloured by navigator mode, touch and contact points, goals. Throws glassnav::Error if
/// the image cannot be written.
void plotRun(const Scene& scene, const RunResult& run, const std::string& path);

}  // namespace glassnav::sim_tool
