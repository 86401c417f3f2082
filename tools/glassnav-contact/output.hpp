#pragma once
// Output of glassnav-contact: JSON event lines, the human-readable live view, the summary and the plot.

#include "glassnav/contact/contact_event.hpp"
#include "glassnav/contact/contact_sensor.hpp"
#include "glassnav/contact/flex_detector.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace glassnav::contact_tool {

/// `{"t": <s>, "event": "...", "module": <i>, "value": <V>, "threshold": <V>}` — the tool's public contract.
std::string jsonLine(const ContactEvent& e);

/// One event for people, e.g. "   12.345 s  module 0  contact    value 1.532 V  threshold 1.400 V".
std::string humanLine(const ContactEvent& e);

/// The live view: event lines and, on a terminal, one status line redrawn in place.
class LiveView {
 public:
  LiveView(std::FILE* out, bool json);
  /// Prints events; returns false if the output is gone (a closed pipe), so the tool can stop cleanly.
  bool events(const std::vector<ContactEvent>& events);
  /// Redraws the status line (terminal only, at most ~20 times per second).
  void status(const FlexContactDetector& detector, double t);
  /// Clears the status line before the tool exits.
  void finish();

 private:
  std::FILE* out_;
  bool json_;
  bool tty_;
  bool drawn_ = false;
  double last_draw_ = -1e9;
};

/// "calibrated: module 0 baseline 1.209 V σ 0.0016 V onset ±0.050 V (1.159 / 1.259 V)" per module.
std::string calibrationSummary(const FlexContactDetector& detector);

/// Samples, skipped input and faults of the run, one paragraph for stderr.
std::string runSummary(const SensorStats& sensor, const FlexContactDetector& detector);

/// What --plot draws: the signals, the thresholds after calibration, the events.
struct PlotData {
  std::vector<double> t;                    ///< [s]
  std::vector<std::vector<double>> values;  ///< [module][sample] [V]
  std::vector<ContactEvent> events;
  std::vector<ModuleState> modules;  ///< final detector state per module
  FlexDetectorConfig config;
  double calibrated_at = -1.0;  ///< time calibration completed, < 0 if never [s]
};

/// Renders `data` to a PNG at `path`; throws glassnav::Error if it cannot be written.
void writePlot(const PlotData& data, const std::string& path);

}  // namespace glassnav::contact_tool
