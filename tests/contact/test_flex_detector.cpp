#include "glassnav/contact/flex_detector.hpp"
#include "glassnav/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace glassnav;

namespace {
constexpr double kDt = 1e-3;  // 1 kHz [s]

ContactSample at(int i, double v0, double v1) {
  return {i * kDt, {v0, v1}};
}

/// Runs the detector over `v0` (module 0; module 1 held at 1.0 V) starting at sample index `i0`.
std::vector<ContactEvent> run(FlexContactDetector& d, const std::vector<double>& v0, int i0 = 0) {
  std::vector<ContactEvent> ev;
  for (std::size_t i = 0; i < v0.size(); ++i) d.process(at(i0 + static_cast<int>(i), v0[i], 1.0), ev);
  return ev;
}

FlexContactDetector calibratedAt(double baseline, FlexDetectorConfig c = {}) {
  FlexContactDetector d(2, c);
  d.setCalibration(0, baseline, 0.0);
  d.setCalibration(1, 1.0, 0.0);
  return d;
}
}  // namespace

TEST_CASE("calibration: baseline is the rest mean, sigma its population deviation", "[contact][detector]") {
  FlexContactDetector d(2);
  std::vector<ContactEvent> ev;
  int i = 0;
  for (; i < 1000; ++i) d.process(at(i, (i % 2) ? 1.2 : 1.0, 2.0), ev);
  CHECK_FALSE(d.calibrated());  // 999 ms of samples so far
  d.process(at(i++, 1.1, 2.0), ev);
  REQUIRE(d.calibrated());
  CHECK(d.state(0).baseline == Approx(1.1).epsilon(1e-12));
  CHECK(d.state(0).sigma == Approx(0.1).epsilon(1e-3));
  CHECK(d.state(0).delta == Approx(5 * d.state(0).sigma));  // k·σ = 0.5 V > min_delta
  CHECK(d.state(1).sigma == 0.0);
  CHECK(d.state(1).delta == 0.05);  // quantised rest: min_delta
  CHECK(ev.empty());
}

TEST_CASE("onset after M samples beyond the threshold, release after M inside the hysteresis band",
          "[contact][detector]") {
  auto d = calibratedAt(1.0);
  std::vector<double> v(100, 1.0);
  for (int i = 20; i < 60; ++i) v[static_cast<std::size_t>(i)] = 1.2;
  const auto ev = run(d, v);
  REQUIRE(ev.size() == 2);
  CHECK(ev[0].type == ContactEventType::Contact);
  CHECK(ev[0].module == 0);
  CHECK(ev[0].t == Approx((20 + 2) * kDt));  // third sample beyond (M = 3)
  CHECK(ev[0].value == 1.2);
  CHECK(ev[0].threshold == Approx(1.05));
  CHECK(ev[1].type == ContactEventType::Release);
  CHECK(ev[1].t == Approx((60 + 2) * kDt));
  CHECK(ev[1].threshold == Approx(1.025));  // baseline + release_ratio · δ
}

TEST_CASE("polarity: either direction by default, rising or falling when configured", "[contact][detector]") {
  std::vector<double> v(200, 1.0);
  for (int i = 20; i < 40; ++i) v[static_cast<std::size_t>(i)] = 1.3;    // bump
  for (int i = 100; i < 120; ++i) v[static_cast<std::size_t>(i)] = 0.7;  // dip
  auto either = calibratedAt(1.0);
  const auto e = run(either, v);
  REQUIRE(e.size() == 4);
  CHECK(e[0].threshold == Approx(1.05));
  CHECK(e[2].type == ContactEventType::Contact);
  CHECK(e[2].threshold == Approx(0.95));
  CHECK(e[3].threshold == Approx(0.975));

  FlexDetectorConfig c;
  c.polarity = Polarity::Rising;
  auto rising = calibratedAt(1.0, c);
  const auto r = run(rising, v);
  REQUIRE(r.size() == 2);
  CHECK(r[0].t == Approx(22 * kDt));
  c.polarity = Polarity::Falling;
  auto falling = calibratedAt(1.0, c);
  const auto f = run(falling, v);
  REQUIRE(f.size() == 2);
  CHECK(f[0].t == Approx(102 * kDt));
  CHECK(parsePolarity("falling") == Polarity::Falling);
  CHECK_THROWS_WITH(parsePolarity("up"), "polarity must be either, rising or falling (got 'up')");
}

TEST_CASE("debounce: M−1 samples beyond the threshold are not a contact", "[contact][detector]") {
  for (int M = 1; M <= 6; ++M) {
    FlexDetectorConfig c;
    c.debounce_samples = M;
    auto d = calibratedAt(1.0, c);
    std::vector<double> v(400, 1.0);
    for (int k = 0; k < M - 1; ++k) v[static_cast<std::size_t>(50 + k)] = 2.0;  // short spike
    for (int k = 0; k < M; ++k) v[static_cast<std::size_t>(200 + k)] = 2.0;     // just long enough
    const auto ev = run(d, v);
    INFO("M = " << M);
    REQUIRE(ev.size() == 2);
    CHECK(ev[0].type == ContactEventType::Contact);
    CHECK(ev[0].t == Approx((200 + M - 1) * kDt));
  }
}

TEST_CASE("hysteresis: values between release and onset thresholds keep the contact", "[contact][detector]") {
  auto d = calibratedAt(1.0);
  std::vector<double> v(300, 1.0);
  for (int i = 10; i < 200; ++i) v[static_cast<std::size_t>(i)] = (i < 20) ? 1.2 : ((i % 2) ? 1.03 : 1.07);
  const auto ev = run(d, v);
  REQUIRE(ev.size() == 2);
  CHECK(ev[1].type == ContactEventType::Release);
  CHECK(ev[1].t == Approx(202 * kDt));
}

TEST_CASE("property: no event while the signal stays inside its thresholds", "[contact][detector]") {
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    const double baseline = std::uniform_real_distribution<double>(0.3, 3.0)(rng);
    const double sigma = std::uniform_real_distribution<double>(0.0, 0.03)(rng);
    FlexDetectorConfig c;
    c.polarity = static_cast<Polarity>(seed % 3);
    FlexContactDetector d(2, c);
    d.setCalibration(0, baseline, sigma);
    d.setCalibration(1, baseline, sigma);
    const double delta = d.state(0).delta;
    std::uniform_real_distribution<double> inside(-delta * 0.999, delta * 0.999);
    std::vector<ContactEvent> ev;
    for (int i = 0; i < 3000; ++i) d.process(at(i, baseline + inside(rng), baseline + inside(rng)), ev);
    INFO("seed " << seed << " baseline " << baseline << " delta " << delta);
    CHECK(ev.empty());
  }
}

TEST_CASE("property: exactly one onset and one release per bump, onset within the debounce window",
          "[contact][detector]") {
  const double pi = std::acos(-1.0);
  for (std::uint32_t seed = 100; seed < 140; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    FlexDetectorConfig c;
    c.debounce_samples = 1 + static_cast<int>(seed % 5);
    const int M = c.debounce_samples;
    FlexContactDetector d(2, c);
    const double baseline = 0.5 + 2.0 * u(rng);
    d.setCalibration(0, baseline, 0.0);
    d.setCalibration(1, 1.0, 0.0);
    const double delta = d.state(0).delta;
    std::vector<double> v;
    std::vector<std::pair<int, int>> bumps;  // [begin, end) sample indices
    const int n_bumps = 1 + static_cast<int>(seed % 7);
    const auto noise = [&] { return (u(rng) * 2.0 - 1.0) * 0.1 * delta; };
    for (int b = 0; b < n_bumps; ++b) {
      for (int k = 20 + static_cast<int>(u(rng) * 100); k > 0; --k) v.push_back(baseline + noise());
      const int len = 20 + static_cast<int>(u(rng) * 100);
      const double amp = (1.5 + 3.5 * u(rng)) * delta * (u(rng) < 0.5 ? -1.0 : 1.0);
      bumps.emplace_back(static_cast<int>(v.size()), static_cast<int>(v.size()) + len);
      for (int k = 0; k < len; ++k) v.push_back(baseline + amp * std::sin(pi * (k + 0.5) / len) + noise());
    }
    for (int k = 0; k < 50; ++k) v.push_back(baseline + noise());
    const auto ev = run(d, v);
    INFO("seed " << seed << " M " << M);
    REQUIRE(ev.size() == 2 * bumps.size());
    for (std::size_t b = 0; b < bumps.size(); ++b) {
      const ContactEvent& on = ev[2 * b];
      CHECK(on.type == ContactEventType::Contact);
      CHECK(ev[2 * b + 1].type == ContactEventType::Release);
      // The first index at which the last M samples are all beyond the threshold on one side.
      const double thr = on.threshold;
      const bool above = thr > baseline;
      int expect = -1;
      for (int i = bumps[b].first; i < bumps[b].second && expect < 0; ++i) {
        bool all = i - M + 1 >= bumps[b].first;
        for (int k = i - M + 1; all && k <= i; ++k)
          all = above ? v[static_cast<std::size_t>(k)] > thr : v[static_cast<std::size_t>(k)] < thr;
        if (all) expect = i;
      }
      CHECK(on.t == Approx(expect * kDt));
      CHECK(on.t <= (bumps[b].second - 1) * kDt);
      CHECK(ev[2 * b + 1].t > on.t);
    }
  }
}

TEST_CASE("stall: a gap faults every module at last t + timeout, live and replayed alike",
          "[contact][detector]") {
  auto live = calibratedAt(1.0);
  auto replay = calibratedAt(1.0);
  std::vector<ContactEvent> ev_live, ev_replay;
  for (int i = 0; i < 100; ++i) {
    live.process(at(i, 1.0, 1.0), ev_live);
    replay.process(at(i, 1.0, 1.0), ev_replay);
  }
  live.checkStall(99 * kDt + 0.1, ev_live);  // not yet
  CHECK(ev_live.empty());
  live.checkStall(99 * kDt + 0.35, ev_live);  // live: time passes without samples
  REQUIRE(ev_live.size() == 2);
  for (int i = 500; i < 510; ++i) {
    live.process(at(i, 1.0, 1.0), ev_live);
    replay.process(at(i, 1.0, 1.0), ev_replay);
  }
  REQUIRE(ev_live.size() == 4);
  CHECK(ev_live[0].type == ContactEventType::Fault);
  CHECK(ev_live[0].reason == FaultReason::Stall);
  CHECK(ev_live[0].t == Approx(99 * kDt + 0.2));
  CHECK(ev_live[1].module == 1);
  CHECK(ev_live[2].type == ContactEventType::Recovered);
  CHECK(ev_live[2].t == Approx(502 * kDt));
  REQUIRE(ev_replay.size() == ev_live.size());
  for (std::size_t k = 0; k < ev_live.size(); ++k) {
    CHECK(ev_replay[k].t == ev_live[k].t);
    CHECK(ev_replay[k].type == ev_live[k].type);
    CHECK(ev_replay[k].module == ev_live[k].module);
  }
}

TEST_CASE("rail: a module stuck at 0 V or at the reference faults, and recovers off the rail",
          "[contact][detector]") {
  auto d = calibratedAt(1.0);
  std::vector<ContactEvent> ev;
  int i = 0;
  for (; i < 100; ++i) d.process(at(i, 1.0, 1.0), ev);
  for (; i < 400; ++i) d.process(at(i, 1.0, 0.0), ev);  // module 1: wire off, pulled to ground
  for (; i < 500; ++i) d.process(at(i, 1.0, 1.0), ev);
  for (; i < 800; ++i) d.process(at(i, 3.3, 1.0), ev);  // module 0: shorted to the reference
  REQUIRE(ev.size() >= 3);
  CHECK(ev[0].type == ContactEventType::Fault);
  CHECK(ev[0].module == 1);
  CHECK(ev[0].reason == FaultReason::Rail);
  CHECK(ev[0].t >= 0.2 - 1e-9);  // 100 ms after the first rail sample (up to one sample of rounding)
  CHECK(ev[0].t <= 0.2 + kDt + 1e-9);
  CHECK(ev[0].threshold == Approx(0.01));
  CHECK(ev[1].type == ContactEventType::Recovered);
  CHECK(ev[1].module == 1);
  CHECK(ev[1].t == Approx(402 * kDt));
  // Module 0 at the upper rail: beyond its threshold, yet no contact (a rail never starts one), a fault.
  REQUIRE(ev.size() == 3);
  CHECK(ev[2].type == ContactEventType::Fault);
  CHECK(ev[2].module == 0);
  CHECK(ev[2].threshold == Approx(3.29));
  CHECK_FALSE(d.state(0).in_contact);
  CHECK(d.state(0).faulted);
}

TEST_CASE("link lost: every module faults at once; good samples recover them, released",
          "[contact][detector]") {
  auto d = calibratedAt(1.0);
  std::vector<ContactEvent> ev;
  int i = 0;
  for (; i < 10; ++i) d.process(at(i, 1.5, 1.0), ev);
  REQUIRE(ev.size() == 1);
  CHECK(d.state(0).in_contact);
  d.linkLost(0.02, ev);
  REQUIRE(ev.size() == 3);
  CHECK(ev[1].reason == FaultReason::LinkLost);
  CHECK(ev[1].t == 0.02);
  CHECK_FALSE(d.state(0).in_contact);
  d.linkLost(0.03, ev);  // already faulted: nothing new
  CHECK(ev.size() == 3);
  for (i = 1000; i < 1010; ++i) d.process(at(i, 1.5, 1.0), ev);
  REQUIRE(ev.size() == 6);
  CHECK(ev[3].type == ContactEventType::Recovered);
  CHECK(ev[4].type == ContactEventType::Recovered);
  CHECK(ev[5].type == ContactEventType::Contact);  // the module is still bent: a fresh onset
  CHECK(ev[5].t == Approx(1005 * kDt));
}

TEST_CASE("calibration ignores rail samples; recalibrate starts over", "[contact][detector]") {
  FlexDetectorConfig c;
  c.calibration_duration = 0.05;
  FlexContactDetector d(2, c);
  std::vector<ContactEvent> ev;
  for (int i = 0; i < 100; ++i) d.process(at(i, (i % 10 == 0) ? 0.0 : 2.0, 1.0), ev);
  REQUIRE(d.calibrated());
  CHECK(d.state(0).baseline == 2.0);
  d.recalibrate();
  CHECK_FALSE(d.calibrated());
}

TEST_CASE("invalid samples are counted, not used; a wrong module count is an error", "[contact][detector]") {
  auto d = calibratedAt(1.0);
  std::vector<ContactEvent> ev;
  d.process(at(10, 1.0, 1.0), ev);
  d.process(at(11, std::nan(""), 1.0), ev);
  d.process(at(5, 1.0, 1.0), ev);
  CHECK(d.stats().samples == 1);
  CHECK(d.stats().skipped_non_finite == 1);
  CHECK(d.stats().skipped_out_of_order == 1);
  CHECK_THROWS_WITH(d.process({0.1, {1.0}}, ev),
                    "FlexContactDetector::process: sample at t=0.1 s has 1 values, expected 2");
}

TEST_CASE("FlexDetectorConfig validation names the field and value", "[contact][detector]") {
  FlexDetectorConfig c;
  c.min_delta = 0.0;
  CHECK_THROWS_WITH(FlexContactDetector(2, c), "FlexDetectorConfig.min_delta must be > 0 V (got 0)");
  c = {};
  c.debounce_samples = 0;
  CHECK_THROWS_WITH(c.validate(), "FlexDetectorConfig.debounce_samples must be >= 1 (got 0)");
  c = {};
  c.release_ratio = 1.0;
  CHECK_THROWS_WITH(c.validate(), "FlexDetectorConfig.release_ratio must be in [0, 1) (got 1)");
  c = {};
  c.stall_timeout = -1;
  CHECK_THROWS_WITH(c.validate(), "FlexDetectorConfig.stall_timeout must be > 0 s (got -1)");
  CHECK_THROWS_WITH(FlexContactDetector(0), "FlexContactDetector modules must be in [1, 16] (got 0)");
}
