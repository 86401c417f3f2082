// results.json, summary.json and the markdown tables of glassnav-sim --benchmark (docs/SIMULATION.md).
#include "output.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace glassnav::sim_tool {

namespace {

nlohmann::json meanStdJson(const MeanStd& m) {
  return {{"avg", m.avg}, {"std", m.std}};
}

nlohmann::json intervalJson(const Interval& i) {
  return {i.lo, i.hi};
}

nlohmann::json methodJson(const BenchmarkMethod& m) {
  return m.policy ? nlohmann::json(toString(*m.policy)) : nlohmann::json(nullptr);
}

nlohmann::json summaryRow(const MethodSummary& s) {
  nlohmann::json row = {{"method", toString(s.method.method)},
                        {"policy", methodJson(s.method)},
                        {"runs", s.runs},
                        {"reached_all", s.reached_all},
                        {"goals", s.goals},
                        {"goals_reached", s.goals_reached},
                        {"duration_s", meanStdJson(s.duration_s)},
                        {"path_length_m", meanStdJson(s.path_length_m)},
                        {"contacts", meanStdJson(s.contacts)},
                        {"duration_s_ci95", intervalJson(s.duration_ci)},
                        {"path_length_m_ci95", intervalJson(s.path_length_ci)},
                        {"contacts_ci95", intervalJson(s.contacts_ci)},
                        {"impacts", s.impacts},
                        {"collisions", s.collisions},
                        {"min_clearance_m", clearanceJson(s.min_clearance_m)},
                        {"speed_at_min_clearance_mps", round3(s.speed_at_min_clearance_mps)},
                        {"last_resort_stops", s.last_resort_stops}};
  row["duration_vs_oracle"] = s.duration_vs_oracle ? nlohmann::json(*s.duration_vs_oracle) : nlohmann::json(nullptr);
  row["path_vs_oracle"] = s.path_vs_oracle ? nlohmann::json(*s.path_vs_oracle) : nlohmann::json(nullptr);
  return row;
}

nlohmann::json ratioJson(const PairedRatio& r) {
  return {{"method", toString(r.method.method)},
          {"policy", methodJson(r.method)},
          {"baseline", toString(r.baseline.method)},
          {"quantity", r.quantity},
          {"goals", r.goals},
          {"cases", r.cases},
          {"ratio", r.ratio ? nlohmann::json(*r.ratio) : nlohmann::json(nullptr)},
          {"ci95", r.ci ? intervalJson(*r.ci) : nlohmann::json(nullptr)}};
}

// The scalar outcome of a run (what summary.json keeps of each run).
nlohmann::json runScalars(const RunResult& r, int case_index) {
  int reached = 0;
  nlohmann::json per_goal = {{"reached", nlohmann::json::array()},
                             {"duration_s", nlohmann::json::array()},
                             {"path_length_m", nlohmann::json::array()},
                             {"contacts", nlohmann::json::array()}};
  for (const GoalResult& g : r.goals) {
    reached += g.reached ? 1 : 0;
    per_goal["reached"].push_back(g.reached);
    per_goal["duration_s"].push_back(round3(g.duration));
    per_goal["path_length_m"].push_back(round3(g.path_length));
    per_goal["contacts"].push_back(g.contacts);
  }
  // The scalars as the run object has them (one place for their names and rounding).
  const nlohmann::json full = runToJson(r);
  nlohmann::json out = {{"case", case_index}, {"per_goal", per_goal}, {"goals", r.goals.size()},
                        {"goals_reached", reached}};
  for (const char* key : {"scene", "method", "policy", "seed", "duration_s", "path_length_m", "contacts", "impacts",
                          "collisions", "min_clearance_m", "error"})
    out[key] = full.at(key);
  return out;
}

}  // namespace

nlohmann::json benchmarkToJson(const BenchmarkResult& b, bool with_runs) {
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t i = 0; i < b.runs.size(); ++i) {
    const int c = i < b.case_of_run.size() ? b.case_of_run[i] : 0;
    nlohmann::json run = with_runs ? runToJson(b.runs[i]) : runScalars(b.runs[i], c);
    if (with_runs) run["case"] = c;
    runs.push_back(std::move(run));
  }
  nlohmann::json cases = nlohmann::json::array();
  for (const BenchmarkCase& c : b.cases) {
    nlohmann::json goals = nlohmann::json::array();
    for (const auto& g : c.scene.goals) goals.push_back(vec(g));
    cases.push_back({{"scene", c.scene.name},
                     {"scene_index", c.scene_index},
                     {"seed", c.seed},
                     {"start", vec(c.scene.start)},
                     {"goals", goals}});
  }
  nlohmann::json summary = nlohmann::json::array();
  for (const MethodSummary& s : b.summary) summary.push_back(summaryRow(s));
  nlohmann::json ratios = nlohmann::json::array();
  for (const PairedRatio& r : b.ratios) ratios.push_back(ratioJson(r));
  return {{"scene", b.scene},
          {"cases", cases},
          {"runs", runs},
          {"summary", summary},
          {"ratios", ratios},
          {"wall_time_s", b.wall_time_s},
          {"sim_time_s", b.sim_time_s},
          {"sim_seconds_per_wall_second", b.wall_time_s > 0 ? b.sim_time_s / b.wall_time_s : 0.0},
          {"timing", timingToJson(totalTiming(b.runs))}};
}

std::string markdownTable(const std::vector<MethodSummary>& summary) {
  std::ostringstream os;
  char line[512];
  os << "| Method | Duration avg (s) | Duration std (s) | Path length avg (m) | Path length std (m) | "
        "#Contact avg | #Contact std | Impacts | Collisions | Reached all | Path / oracle | Duration / "
        "oracle | Min clearance (m) | Speed at min clearance (m/s) | Last-resort stops |\n";
  os << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  const auto ratio = [](const std::optional<double>& v) {
    char b[32];
    if (!v) return std::string("-");
    std::snprintf(b, sizeof b, "%.2f", *v);
    return std::string(b);
  };
  const auto clearance = [](double v) {
    char b[32];
    if (!std::isfinite(v)) return std::string("-");
    std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  for (const MethodSummary& s : summary) {
    std::snprintf(
        line, sizeof line,
        "| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %d | %d | %d/%d | %s | %s | %s | %.2f | %d |\n",
        s.method.label().c_str(), s.duration_s.avg, s.duration_s.std, s.path_length_m.avg,
        s.path_length_m.std, s.contacts.avg, s.contacts.std, s.impacts, s.collisions, s.reached_all, s.runs,
        ratio(s.path_vs_oracle).c_str(), ratio(s.duration_vs_oracle).c_str(),
        clearance(s.min_clearance_m).c_str(), s.speed_at_min_clearance_mps, s.last_resort_stops);
    os << line;
  }
  return os.str();
}

std::string intervalTable(const std::vector<MethodSummary>& summary) {
  std::ostringstream os;
  char line[512];
  os << "| Method | Goals reached | Duration avg [95 % CI] (s) | Path length avg [95 % CI] (m) | "
        "#Contact avg [95 % CI] |\n|---|---:|---:|---:|---:|\n";
  for (const MethodSummary& s : summary) {
    std::snprintf(line, sizeof line, "| %s | %d/%d | %.1f [%.1f, %.1f] | %.1f [%.1f, %.1f] | %.2f [%.2f, %.2f] |\n",
                  s.method.label().c_str(), s.goals_reached, s.goals, s.duration_s.avg, s.duration_ci.lo,
                  s.duration_ci.hi, s.path_length_m.avg, s.path_length_ci.lo, s.path_length_ci.hi, s.contacts.avg,
                  s.contacts_ci.lo, s.contacts_ci.hi);
    os << line;
  }
  return os.str();
}

std::string ratioTable(const std::vector<PairedRatio>& ratios) {
  // tab:sim of the paper, proposed / baseline of the averages.
  const auto paper = [](const std::string& q, SimMethod baseline) -> std::string {
    const bool nc = baseline == SimMethod::NonContact;
    if (q == "duration") return nc ? "0.79" : "0.84";
    if (q == "path_length") return nc ? "0.55" : "0.64";
    return nc ? "-" : "0.15";
  };
  std::ostringstream os;
  os << "| Ratio | Paper (tab:sim) | Proposed (paper) [95 % CI] | Goals | Proposed (smart) [95 % CI] | Goals |\n"
        "|---|---:|---:|---:|---:|---:|\n";
  const auto cell = [](const PairedRatio* r) {
    char b[96];
    if (!r || !r->ratio) return std::string("- | 0");
    if (r->ci)
      std::snprintf(b, sizeof b, "%.2f [%.2f, %.2f] | %d", *r->ratio, r->ci->lo, r->ci->hi, r->goals);
    else
      std::snprintf(b, sizeof b, "%.2f | %d", *r->ratio, r->goals);
    return std::string(b);
  };
  for (const SimMethod baseline : {SimMethod::NonContact, SimMethod::ContactBased})
    for (const std::string q : {"duration", "path_length", "contacts"}) {
      const PairedRatio *p = nullptr, *s = nullptr;
      for (const PairedRatio& r : ratios) {
        if (r.baseline.method != baseline || r.quantity != q || !r.method.policy) continue;
        (*r.method.policy == TouchPolicy::Paper ? p : s) = &r;
      }
      if (!p && !s) continue;
      os << "| " << (q == "path_length" ? "path" : q) << " / " << toString(baseline) << " | " << paper(q, baseline)
         << " | " << cell(p) << " | " << cell(s) << " |\n";
    }
  return os.str();
}

}  // namespace glassnav::sim_tool
