// glassnav-contact: stream the contact-sensing modules (a serial ADC, or a recording), calibrate, and print
// contact / release / fault / recovered events; record, replay and plot. See docs/CONTACT.md.
#include "output.hpp"

#include "glassnav/contact/contact_monitor.hpp"
#include "glassnav/contact/replay.hpp"
#include "glassnav/contact/serial_adc.hpp"
#include "glassnav/error.hpp"

#include <CLI/CLI.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void onSignal(int) {
  g_stop = 1;
}

void installSignals() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a signal interrupts poll() so the loop ends at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a closed stdout is noticed as a failed write, then we stop cleanly
}

struct Args {
  std::string port, replay, record, plot;
  int baud = 115200, modules = 2, adc_bits = 12;
  double vref = 3.3, duration = 0.0, backoff = 0.05, backoff_max = 1.0;
  bool json = false;
  glassnav::FlexDetectorConfig detector;
  std::string polarity = "either";
};

void progressBar(double fraction) {
  const int width = 40, filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\rreplay [%.*s%*s] %3d%%", filled,
               "========================================", width - filled, "",
               static_cast<int>(fraction * 100.0));
}

using namespace glassnav;
using namespace glassnav::contact_tool;

// The replayed recording (replay set) or the serial ADC of the arguments.
std::unique_ptr<ContactSensor> openSensor(const Args& a, bool modules_given,
                                          std::chrono::steady_clock::time_point start,
                                          ReplayContactSensor*& replay) {
  if (!a.replay.empty()) {
    auto r = std::make_unique<ReplayContactSensor>(a.replay);
    if (modules_given && r->modules() != a.modules)
      fail("--modules ", a.modules, " but ", a.replay, " has ", r->modules(), " modules");
    replay = r.get();
    return r;
  }
  SerialAdcConfig sc;
  sc.port = a.port;
  sc.baud = a.baud;
  sc.protocol.modules = a.modules;
  sc.protocol.adc_bits = a.adc_bits;
  sc.protocol.reference_voltage = a.vref;
  sc.reconnect_initial_backoff = a.backoff;
  sc.reconnect_max_backoff = a.backoff_max;
  return std::make_unique<SerialAdcContactSensor>(sc, start);
}

// What the read loop has to hand: the sensor chain and the outputs of the run.
struct Session {
  const Args& a;
  ContactSensor& sensor;
  ReplayContactSensor* replay;  // null for a device
  FlexContactDetector& detector;
  ContactMonitor& monitor;
  std::optional<ContactCsvWriter>& recorder;
  PlotData& plot;
  bool show_progress;
};

// Samples to the recording and the plot.
void keepSamples(const Session& s, const std::vector<ContactSample>& samples) {
  for (const auto& sample : samples) {
    if (s.recorder) s.recorder->write(sample);
    if (!s.a.plot.empty()) {
      s.plot.t.push_back(sample.t);
      for (std::size_t m = 0; m < sample.values.size(); ++m) s.plot.values[m].push_back(sample.values[m]);
    }
  }
}

// Polls until a signal, the end of the recording, --duration or a closed stdout.
void readLoop(const Session& s) {
  const Args& a = s.a;
  LiveView view(stdout, a.json);
  std::vector<ContactSample> samples;
  std::vector<ContactEvent> events;
  bool calibrated = false, warned_silent = false, any_sample = false;
  double first_t = 0.0, last_flush = 0.0;
  std::uint64_t reconnects_seen = 0;
  while (!g_stop) {
    samples.clear();
    events.clear();
    const ReadStatus status = s.monitor.poll(0.05, samples, events);
    keepSamples(s, samples);
    if (!samples.empty() && !any_sample) any_sample = true, first_t = samples.front().t;
    if (!a.plot.empty()) s.plot.events.insert(s.plot.events.end(), events.begin(), events.end());
    if (!calibrated && s.detector.calibrated()) {
      calibrated = true;
      s.plot.calibrated_at = s.sensor.now();
      view.finish();
      std::fputs(calibrationSummary(s.detector).c_str(), stderr);
    }
    if (!view.events(events)) break;
    const double t = s.sensor.now();
    if (!s.replay) view.status(s.detector, t);
    if (status == ReadStatus::LinkLost) {
      view.finish();
      std::fprintf(stderr, "glassnav-contact: %s lost, retrying\n", a.port.c_str());
    }
    if (const auto reconnects = s.sensor.stats().reconnects; reconnects != reconnects_seen) {
      reconnects_seen = reconnects;
      view.finish();
      std::fprintf(stderr, "glassnav-contact: %s open again\n", a.port.c_str());
    }
    if (!s.replay && !any_sample && !warned_silent && t > 2.0) {
      warned_silent = true;
      std::fprintf(stderr, "glassnav-contact: no sample from %s yet (check wiring, baud, protocol)\n",
                   a.port.c_str());
    }
    if (s.show_progress) progressBar(s.replay->progress());
    if (s.recorder && t - last_flush > 1.0) s.recorder->flush(), last_flush = t;
    if (status == ReadStatus::EndOfStream) break;
    if (a.duration > 0.0 && (s.replay ? any_sample && t - first_t >= a.duration : t >= a.duration)) break;
  }
  view.finish();
}

// The summary on stderr, the recording flushed, the plot written.
void finishRun(const Session& s) {
  const Args& a = s.a;
  if (s.show_progress) std::fputs("\n", stderr);
  if (s.recorder) s.recorder->flush();
  if (g_stop) std::fputs("glassnav-contact: stopped by signal\n", stderr);
  std::fputs(runSummary(s.sensor.stats(), s.detector).c_str(), stderr);
  if (s.recorder)
    std::fprintf(stderr, "glassnav-contact: recorded %llu samples to %s\n",
                 static_cast<unsigned long long>(s.recorder->rows()), a.record.c_str());
  if (!a.plot.empty()) {
    for (int m = 0; m < s.detector.modules(); ++m) s.plot.modules.push_back(s.detector.state(m));
    writePlot(s.plot, a.plot);
    std::fprintf(stderr, "glassnav-contact: wrote %s\n", a.plot.c_str());
  }
}

int run(const Args& a, bool modules_given) {
  const auto start = std::chrono::steady_clock::now();
  FlexDetectorConfig dc = a.detector;
  dc.polarity = parsePolarity(a.polarity);
  dc.reference_voltage = a.vref;

  ReplayContactSensor* replay = nullptr;
  std::unique_ptr<ContactSensor> sensor = openSensor(a, modules_given, start, replay);
  FlexContactDetector detector(sensor->modules(), dc);
  ContactMonitor monitor(*sensor, detector);
  std::optional<ContactCsvWriter> recorder;
  if (!a.record.empty()) recorder.emplace(a.record, sensor->modules());
  PlotData plot;
  plot.values.resize(static_cast<std::size_t>(sensor->modules()));
  plot.config = dc;

  std::fprintf(stderr,
               "glassnav-contact: %s %s, %d modules; calibrating for %g s: keep the modules at rest\n",
               replay ? "replaying" : "reading", replay ? a.replay.c_str() : a.port.c_str(),
               sensor->modules(), dc.calibration_duration);
  installSignals();
  const Session session{a,       *sensor,  replay, detector,
                        monitor, recorder, plot,   replay && ::isatty(STDERR_FILENO)};
  readLoop(session);
  finishRun(session);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "glassnav-contact: read the flex contact-sensing modules from a serial ADC (or replay a recording),\n"
      "calibrate at rest, then print contact / release / fault / recovered events. See docs/CONTACT.md."};
  Args a;
  auto* port = app.add_option("--port", a.port, "Serial device of the ADC, e.g. /dev/ttyUSB0, /dev/ttyACM0");
  auto* replay =
      app.add_option("--replay", a.replay, "Replay a CSV recording (t,v0,v1,...) instead of a device")
          ->check(CLI::ExistingFile);
  port->excludes(replay);
  replay->excludes(port);
  app.add_option("--baud", a.baud, "Line speed [bit/s]")->capture_default_str();
  auto* modules =
      app.add_option("--modules", a.modules, "Number of modules (fields per line)")->capture_default_str();
  app.add_option("--adc-bits", a.adc_bits, "ADC resolution [bit]")->capture_default_str();
  app.add_option("--vref", a.vref, "ADC reference voltage, the full-scale count [V]")->capture_default_str();
  app.add_flag("--json", a.json, "One JSON object per event on stdout, flushed per line");
  app.add_option("--record", a.record, "Write the samples to this CSV (what --replay reads)");
  app.add_option("--plot", a.plot, "Draw signals, thresholds and events to this PNG at the end");
  app.add_option("--duration", a.duration,
                 "Stop after this long (live: since start; replay: CSV time) [s]; 0: no limit")
      ->capture_default_str();
  auto& dc = a.detector;
  app.add_option("--calibration", dc.calibration_duration, "Rest samples spanning this long calibrate [s]")
      ->capture_default_str();
  app.add_option("--k", dc.k_sigma, "Onset margin is max(k*sigma, min-delta)")->capture_default_str();
  app.add_option("--min-delta", dc.min_delta, "Floor of the onset margin [V]")->capture_default_str();
  app.add_option("--polarity", a.polarity, "Contact moves the voltage: either, rising, falling")
      ->check(CLI::IsMember({"either", "rising", "falling"}))
      ->capture_default_str();
  app.add_option("--release-ratio", dc.release_ratio, "Release inside this fraction of the onset margin")
      ->capture_default_str();
  app.add_option("--debounce", dc.debounce_samples, "Consecutive samples for onset, release, recovery")
      ->capture_default_str();
  app.add_option("--stall-timeout", dc.stall_timeout, "No sample for this long is a fault [s]")
      ->capture_default_str();
  app.add_option("--rail-margin", dc.rail_margin, "Within this of 0 V or --vref is at a rail [V]")
      ->capture_default_str();
  app.add_option("--rail-duration", dc.rail_duration, "At a rail this long is a fault [s]")
      ->capture_default_str();
  app.add_option("--reconnect-backoff", a.backoff, "First wait before reopening a lost device [s]")
      ->capture_default_str();
  app.add_option("--reconnect-max", a.backoff_max, "Longest wait between reopen tries [s]")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (a.port.empty() && a.replay.empty()) {
    std::cerr << "glassnav-contact: give --port PATH or --replay IN.csv (see --help)\n";
    return 2;
  }
  try {
    return run(a, modules->count() > 0);
  } catch (const glassnav::Error& e) {
    std::cerr << "\nglassnav-contact: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "\nglassnav-contact: " << e.what() << "\n";
    return 1;
  }
}
