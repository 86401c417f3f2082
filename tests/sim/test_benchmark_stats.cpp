#include "glassnav/sim/benchmark.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace glassnav;

namespace {

RunResult run(SimMethod method, std::optional<TouchPolicy> policy, const std::vector<double>& durations,
              const std::vector<bool>& reached, int contacts_per_goal = 0) {
  RunResult r;
  r.method = method;
  r.policy = policy;
  for (std::size_t i = 0; i < durations.size(); ++i) {
    GoalResult g;
    g.reached = reached[i];
    g.duration = durations[i];
    g.path_length = 2.0 * durations[i];
    g.contacts = contacts_per_goal;
    r.goals.push_back(g);
    r.duration_s += g.duration;
    r.path_length_m += g.path_length;
    r.contacts += g.contacts;
  }
  return r;
}

const PairedRatio& find(const std::vector<PairedRatio>& ratios, TouchPolicy p, SimMethod baseline,
                        const std::string& q) {
  for (const PairedRatio& r : ratios)
    if (r.method.policy == p && r.baseline.method == baseline && r.quantity == q) return r;
  FAIL("no ratio " << q);
  return ratios.front();
}

}  // namespace

TEST_CASE("studentT975 and meanInterval: tabulated values and the normal limit") {
  CHECK(studentT975(1) == Approx(12.706));
  CHECK(studentT975(30) == Approx(2.042));
  CHECK(studentT975(40) == Approx(2.0211).margin(2e-4));
  CHECK(studentT975(120) == Approx(1.9799).margin(2e-4));
  CHECK(studentT975(100000) == Approx(1.95996).margin(1e-4));
  const Interval i = meanInterval({1.0, 2.0, 3.0});  // mean 2, sample std 1
  CHECK(i.lo == Approx(2.0 - 4.303 / std::sqrt(3.0)));
  CHECK(i.hi == Approx(2.0 + 4.303 / std::sqrt(3.0)));
  const Interval one = meanInterval({5.0});
  CHECK(one.lo == 5.0);
  CHECK(one.hi == 5.0);
}

TEST_CASE("pairedRatios: sums over the goals both reached, per case, with a bootstrap interval") {
  const std::vector<BenchmarkMethod> methods = benchmarkMethods();
  std::vector<RunResult> runs;
  std::vector<int> cases;
  // Case 0: the baseline misses goal 1, so only goals 0 and 2 pair. Case 1: all pair.
  runs.push_back(run(SimMethod::NonContact, std::nullopt, {10, 50, 20}, {true, false, true}));
  cases.push_back(0);
  runs.push_back(run(SimMethod::NonContact, std::nullopt, {10, 10}, {true, true}));
  cases.push_back(1);
  runs.push_back(run(SimMethod::ContactBased, std::nullopt, {10, 10, 10}, {true, true, true}, 2));
  cases.push_back(0);
  runs.push_back(run(SimMethod::ContactBased, std::nullopt, {10, 10}, {true, true}, 2));
  cases.push_back(1);
  for (const TouchPolicy p : {TouchPolicy::Paper, TouchPolicy::Smart}) {
    runs.push_back(run(SimMethod::Proposed, p, {5, 5, 10}, {true, true, true}, 1));
    cases.push_back(0);
    runs.push_back(run(SimMethod::Proposed, p, {5, 10}, {true, true}, 1));
    cases.push_back(1);
  }
  const auto ratios = pairedRatios(runs, cases, methods, 7);
  // 2 proposed rows × (duration, path vs non-contact; duration, path, contacts vs contact-based).
  CHECK(ratios.size() == 10);
  const PairedRatio& d = find(ratios, TouchPolicy::Paper, SimMethod::NonContact, "duration");
  CHECK(d.goals == 4);
  CHECK(d.cases == 2);
  REQUIRE(d.ratio);
  CHECK(*d.ratio == Approx((5.0 + 10 + 5 + 10) / (10.0 + 20 + 10 + 10)));
  REQUIRE(d.ci);
  CHECK(d.ci->lo <= *d.ratio);
  CHECK(d.ci->hi >= *d.ratio);
  // Case 0 alone: 15/30 = 0.5; case 1 alone: 15/20 = 0.75. Every resample lies between them.
  CHECK(d.ci->lo >= 0.5 - 1e-12);
  CHECK(d.ci->hi <= 0.75 + 1e-12);
  const PairedRatio& path = find(ratios, TouchPolicy::Paper, SimMethod::NonContact, "path_length");
  CHECK(*path.ratio == Approx(*d.ratio));  // path is 2 × duration in both
  const PairedRatio& c = find(ratios, TouchPolicy::Smart, SimMethod::ContactBased, "contacts");
  CHECK(c.goals == 5);
  CHECK(*c.ratio == Approx(0.5));
  // Repeatable with the seed.
  const auto again = pairedRatios(runs, cases, methods, 7);
  const PairedRatio& d2 = find(again, TouchPolicy::Paper, SimMethod::NonContact, "duration");
  CHECK(d2.ci->lo == d.ci->lo);
  CHECK(d2.ci->hi == d.ci->hi);
}

TEST_CASE("pairedRatios: no interval from one case, no ratio without pairs") {
  const std::vector<BenchmarkMethod> methods = benchmarkMethods();
  std::vector<RunResult> runs{run(SimMethod::NonContact, std::nullopt, {10}, {false}),
                              run(SimMethod::ContactBased, std::nullopt, {10}, {true}),
                              run(SimMethod::Proposed, TouchPolicy::Paper, {5}, {true})};
  const auto ratios = pairedRatios(runs, {0, 0, 0}, methods);
  const PairedRatio& nc = find(ratios, TouchPolicy::Paper, SimMethod::NonContact, "duration");
  CHECK(nc.goals == 0);
  CHECK_FALSE(nc.ratio);
  const PairedRatio& cb = find(ratios, TouchPolicy::Paper, SimMethod::ContactBased, "duration");
  CHECK(*cb.ratio == Approx(0.5));
  CHECK_FALSE(cb.ci);
  const PairedRatio& contacts = find(ratios, TouchPolicy::Paper, SimMethod::ContactBased, "contacts");
  CHECK_FALSE(contacts.ratio);  // a zero baseline sum
}

TEST_CASE("summarize: goals reached and intervals per method") {
  std::vector<RunResult> runs{run(SimMethod::Oracle, std::nullopt, {1, 2}, {true, false}),
                              run(SimMethod::Oracle, std::nullopt, {3, 4}, {true, true})};
  const auto s = summarize(runs, {{SimMethod::Oracle, std::nullopt}});
  REQUIRE(s.size() == 1);
  CHECK(s[0].goals == 4);
  CHECK(s[0].goals_reached == 3);
  CHECK(s[0].duration_s.avg == Approx(5.0));
  CHECK(s[0].duration_ci.lo == Approx(5.0 - 12.706 * std::sqrt(8.0) / std::sqrt(2.0)));
}
