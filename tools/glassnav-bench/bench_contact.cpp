// glassnav-bench stages of the contact part: the serial line protocol parser and FlexContactDetector, alone
// and together, in samples per second and the CPU share they imply at the paper's rate (1 kHz × 2 modules);
// and the whole live path (poll, read, parse, detect) over a real pty at 1 kHz, where system calls dominate.
#include "bench.hpp"

#include "glassnav/contact/contact_monitor.hpp"
#include "glassnav/contact/flex_detector.hpp"
#include "glassnav/contact/line_protocol.hpp"
#include "glassnav/contact/serial_adc.hpp"

#include <pty.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <random>
#include <string>
#include <thread>

namespace {

constexpr int kLines = 100000;    // samples per timed repetition
constexpr double kRate = 1000.0;  // the 1 kHz the issue asks to keep up with [samples/s]

/// Two-module protocol lines with seeded noise and a bump every 1000 lines (so detection does work).
std::string makeLines(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::string s;
  s.reserve(kLines * 11);
  for (int i = 0; i < kLines; ++i) {
    const int bump = (i % 1000 >= 600 && i % 1000 < 700) ? 300 : 0;
    s += std::to_string(1500 + bump + static_cast<int>(noise(rng))) + "," +
         std::to_string(1400 + static_cast<int>(noise(rng))) + "\r\n";
  }
  return s;
}

/// samples_per_s from the median repetition, and the share of one core needed at 1 kHz [%].
void addRates(glassnav::bench::StageResult& r) {
  std::vector<double> v = r.samples_us;
  std::sort(v.begin(), v.end());
  const double median_us = v.empty() ? 0.0 : v[v.size() / 2];
  const double per_s = median_us > 0.0 ? kLines / (median_us * 1e-6) : 0.0;
  r.extra.emplace_back("samples_per_s", per_s);
  r.extra.emplace_back("cpu_percent_at_1khz_2_modules", per_s > 0.0 ? 100.0 * kRate / per_s : 0.0);
  r.extra.emplace_back("samples_per_rep", kLines);
}

/// Feeds the bytes in 64-byte reads, about what a USB-serial read returns at 1 kHz.
std::size_t parse(glassnav::LineParser& p, const std::string& bytes,
                  std::vector<glassnav::ContactSample>& out) {
  out.clear();
  std::size_t n = 0;
  double t = 0.0;
  for (std::size_t i = 0; i < bytes.size(); i += 64, t += 1e-3)
    n += p.feed(bytes.data() + i, std::min<std::size_t>(64, bytes.size() - i), t, out);
  return n;
}

glassnav::FlexContactDetector makeDetector() {
  glassnav::FlexDetectorConfig c;
  c.calibration_duration = 0.1;
  return glassnav::FlexContactDetector(2, c);
}

}  // namespace

GLASSNAV_BENCH_STAGE("contact/parse", [](const glassnav::bench::Options& o) {
  const std::string bytes = makeLines(o.seed);
  std::vector<glassnav::ContactSample> out;
  out.reserve(kLines);
  glassnav::bench::StageResult r;
  r.samples_us = glassnav::bench::timeIt(glassnav::bench::count(o, 20, 3), [&] {
    glassnav::LineParser p;
    return parse(p, bytes, out);
  });
  addRates(r);
  return r;
});

GLASSNAV_BENCH_STAGE("contact/detect", [](const glassnav::bench::Options& o) {
  const std::string bytes = makeLines(o.seed);
  std::vector<glassnav::ContactSample> samples;
  glassnav::LineParser p;
  parse(p, bytes, samples);
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i].t = static_cast<double>(i) * 1e-3;
  std::vector<glassnav::ContactEvent> events;
  glassnav::bench::StageResult r;
  r.samples_us = glassnav::bench::timeIt(glassnav::bench::count(o, 20, 3), [&] {
    auto d = makeDetector();
    events.clear();
    for (const auto& s : samples) d.process(s, events);
    return events.size();
  });
  addRates(r);
  r.extra.emplace_back("events_per_rep", static_cast<double>(events.size()));
  return r;
});

GLASSNAV_BENCH_STAGE("contact/parse+detect", [](const glassnav::bench::Options& o) {
  const std::string bytes = makeLines(o.seed);
  std::vector<glassnav::ContactSample> samples;
  samples.reserve(kLines);
  std::vector<glassnav::ContactEvent> events;
  glassnav::bench::StageResult r;
  r.samples_us = glassnav::bench::timeIt(glassnav::bench::count(o, 20, 3), [&] {
    glassnav::LineParser p;
    auto d = makeDetector();
    events.clear();
    parse(p, bytes, samples);
    for (const auto& s : samples) d.process(s, events);
    return events.size();
  });
  addRates(r);
  return r;
});

namespace {
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// One line per millisecond into a pty, read by SerialAdcContactSensor through ContactMonitor. The reader's
/// own CPU time over the wall time is the share of a core the whole live path (poll, read, parse, detect)
/// costs at 1 kHz × 2 modules. `period_ms` 0: the reader wakes for every line (lowest latency); else it
/// polls without waiting every `period_ms`, like a navigator loop, and reads the lines queued meanwhile.
glassnav::bench::StageResult ptyStage(const glassnav::bench::Options& o, int period_ms) {
  const int lines = o.quick ? 200 : 1000;  // 0.2 s or 1 s per repetition
  glassnav::bench::StageResult r;
  double share_sum = 0.0, rate_sum = 0.0;
  const int reps = o.repeat > 0 ? o.repeat : (o.quick ? 1 : 3);
  for (int rep = 0; rep < reps; ++rep) {
    int master = -1, slave = -1;
    char name[256] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) return r;
    glassnav::SerialAdcConfig sc;
    sc.port = name;
    glassnav::SerialAdcContactSensor sensor(sc);
    glassnav::FlexDetectorConfig dc;
    dc.calibration_duration = 0.1;
    glassnav::FlexContactDetector detector(2, dc);
    glassnav::ContactMonitor monitor(sensor, detector);
    std::thread writer([&] {
      const std::string first = "\n";
      (void)!::write(master, first.data(), first.size());
      auto next = std::chrono::steady_clock::now();
      for (int i = 0; i < lines; ++i) {
        const std::string l = std::to_string(1500 + (i % 7)) + "," + std::to_string(1400 - (i % 5)) + "\r\n";
        (void)!::write(master, l.data(), l.size());
        next += std::chrono::microseconds(1000);
        std::this_thread::sleep_until(next);
      }
    });
    std::vector<glassnav::ContactSample> samples;
    std::vector<glassnav::ContactEvent> events;
    const double cpu0 = threadCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    const auto limit = t0 + std::chrono::milliseconds(lines + 5000);  // a stuck writer cannot hang the bench
    while (samples.size() < static_cast<std::size_t>(lines) && std::chrono::steady_clock::now() < limit) {
      if (period_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
      monitor.poll(period_ms > 0 ? 0.0 : 0.05, samples, events);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = threadCpuSeconds() - cpu0;
    writer.join();
    ::close(master);
    ::close(slave);
    r.samples_us.push_back(cpu * 1e6);
    share_sum += 100.0 * cpu / wall;
    rate_sum += static_cast<double>(samples.size()) / wall;
  }
  r.extra.emplace_back("cpu_percent_at_1khz_2_modules", share_sum / reps);
  r.extra.emplace_back("samples_per_s", rate_sum / reps);
  r.extra.emplace_back("samples_per_rep", lines);
  return r;
}
}  // namespace

// median_us of these two: the reader's CPU time per repetition (1 s of 1 kHz lines; 0.2 s with --quick).
GLASSNAV_BENCH_STAGE("contact/serial-pty-1khz",
                     [](const glassnav::bench::Options& o) { return ptyStage(o, 0); });
GLASSNAV_BENCH_STAGE("contact/serial-pty-1khz-poll-100hz",
                     [](const glassnav::bench::Options& o) { return ptyStage(o, 10); });
