// Statistics of the benchmark: per-method means with t intervals, and per-goal paired ratios with a
// case-resampling bootstrap.
#include "glassnav/sim/benchmark.hpp"

#include "splitmix.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

namespace glassnav {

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

double studentT975(int dof) {
  static const std::array<double, 30> table{12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                            2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                            2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return std::numeric_limits<double>::infinity();
  if (dof <= 30) return table[static_cast<std::size_t>(dof - 1)];
  // Cornish–Fisher expansion around the normal quantile: below 1e-4 off from dof 30 on.
  const double z = 1.959964, n = dof;
  return z + (z * z * z + z) / (4 * n) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * n * n);
}

Interval meanInterval(const std::vector<double>& values) {
  const MeanStd m = meanStd(values);
  if (values.size() < 2) return {m.avg, m.avg};
  const double half = studentT975(static_cast<int>(values.size()) - 1) * m.std / std::sqrt(values.size());
  return {m.avg - half, m.avg + half};
}

namespace {

bool sameRow(const RunResult& r, const BenchmarkMethod& m) {
  return r.method == m.method && r.policy == m.policy;
}

}  // namespace

std::vector<MethodSummary> summarize(const std::vector<RunResult>& runs,
                                     const std::vector<BenchmarkMethod>& methods) {
  std::vector<MethodSummary> out;
  for (const auto& m : methods) {
    MethodSummary s;
    s.method = m;
    std::vector<double> duration, length, contacts;
    for (const RunResult& r : runs) {
      if (!sameRow(r, m)) continue;
      ++s.runs;
      s.reached_all += r.reached_all ? 1 : 0;
      duration.push_back(r.duration_s);
      length.push_back(r.path_length_m);
      contacts.push_back(r.contacts);
      s.impacts += r.impacts;
      s.collisions += r.collisions;
      s.last_resort_stops += r.last_resort_stops;
      s.goals += static_cast<int>(r.goals.size());
      s.goals_reached += static_cast<int>(
          std::count_if(r.goals.begin(), r.goals.end(), [](const GoalResult& g) { return g.reached; }));
      if (r.min_clearance_m < s.min_clearance_m) {
        s.min_clearance_m = r.min_clearance_m;
        s.speed_at_min_clearance_mps = r.speed_at_min_clearance_mps;
      }
    }
    s.duration_s = meanStd(duration);
    s.path_length_m = meanStd(length);
    s.contacts = meanStd(contacts);
    s.duration_ci = meanInterval(duration);
    s.path_length_ci = meanInterval(length);
    s.contacts_ci = meanInterval(contacts);
    out.push_back(s);
  }
  const MethodSummary* oracle = nullptr;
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

namespace {

// Sums over the goals both runs reached, per case: [case] → (Σ method, Σ baseline, pairs).
struct CaseSums {
  double method = 0.0, baseline = 0.0;
  int pairs = 0;
};

double quantity(const GoalResult& g, const std::string& q) {
  if (q == "duration") return g.duration;
  if (q == "path_length") return g.path_length;
  return g.contacts;
}

PairedRatio pairOf(const std::vector<RunResult>& runs, const std::vector<int>& case_of_run, const BenchmarkMethod& a,
                   const BenchmarkMethod& b, const std::string& q, std::uint64_t seed, int resamples) {
  PairedRatio out;
  out.method = a;
  out.baseline = b;
  out.quantity = q;
  std::map<int, const RunResult*> ra, rb;
  for (std::size_t i = 0; i < runs.size() && i < case_of_run.size(); ++i) {
    if (sameRow(runs[i], a)) ra[case_of_run[i]] = &runs[i];
    if (sameRow(runs[i], b)) rb[case_of_run[i]] = &runs[i];
  }
  std::vector<CaseSums> sums;
  for (const auto& [c, x] : ra) {
    const auto it = rb.find(c);
    if (it == rb.end()) continue;
    const RunResult& y = *it->second;
    CaseSums s;
    for (std::size_t k = 0; k < x->goals.size() && k < y.goals.size(); ++k) {
      if (!x->goals[k].reached || !y.goals[k].reached) continue;
      s.method += quantity(x->goals[k], q);
      s.baseline += quantity(y.goals[k], q);
      ++s.pairs;
    }
    if (s.pairs == 0) continue;
    sums.push_back(s);
    out.goals += s.pairs;
  }
  out.cases = static_cast<int>(sums.size());
  const auto ratioOf = [](const std::vector<const CaseSums*>& pick) -> std::optional<double> {
    double m = 0, b = 0;
    for (const CaseSums* s : pick) m += s->method, b += s->baseline;
    if (!(b > 0)) return std::nullopt;
    return m / b;
  };
  std::vector<const CaseSums*> all;
  for (const CaseSums& s : sums) all.push_back(&s);
  out.ratio = ratioOf(all);
  if (!out.ratio || sums.size() < 2) return out;
  sim_detail::SplitMix64 next(seed);
  std::vector<double> boot;
  std::vector<const CaseSums*> pick(sums.size());
  for (int r = 0; r < resamples; ++r) {
    for (auto& p : pick) p = &sums[static_cast<std::size_t>(next() % sums.size())];
    if (const auto v = ratioOf(pick)) boot.push_back(*v);
  }
  if (boot.size() < 2) return out;
  std::sort(boot.begin(), boot.end());
  const auto at = [&](double f) {
    return boot[std::min(boot.size() - 1, static_cast<std::size_t>(f * static_cast<double>(boot.size() - 1) + 0.5))];
  };
  out.ci = Interval{at(0.025), at(0.975)};
  return out;
}

}  // namespace

std::vector<PairedRatio> pairedRatios(const std::vector<RunResult>& runs, const std::vector<int>& case_of_run,
                                      const std::vector<BenchmarkMethod>& methods, std::uint64_t bootstrap_seed,
                                      int resamples) {
  std::vector<PairedRatio> out;
  for (const BenchmarkMethod& a : methods) {
    if (a.method != SimMethod::Proposed) continue;
    for (const BenchmarkMethod& b : methods) {
      if (b.method != SimMethod::NonContact && b.method != SimMethod::ContactBased) continue;
      for (const char* q : {"duration", "path_length", "contacts"}) {
        if (std::string(q) == "contacts" && b.method != SimMethod::ContactBased) continue;
        out.push_back(pairOf(runs, case_of_run, a, b, q, bootstrap_seed, resamples));
      }
    }
  }
  return out;
}

}  // namespace glassnav
