#include "output.hpp"

#include <unistd.h>

#include <cstdio>
#include <sstream>

namespace glassnav::contact_tool {

std::string jsonLine(const ContactEvent& e) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "{\"t\": %.6f, \"event\": \"%s\", \"module\": %d, \"value\": %.6f, \"threshold\": %.6f}", e.t,
                std::string(toString(e.type)).c_str(), e.module, e.value, e.threshold);
  return buf;
}

std::string humanLine(const ContactEvent& e) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%10.3f s  module %d  %-9s  value %.3f V  threshold %.3f V", e.t, e.module,
                std::string(toString(e.type)).c_str(), e.value, e.threshold);
  std::string s = buf;
  if (e.type == ContactEventType::Fault) s += "  (" + std::string(toString(e.reason)) + ")";
  return s;
}

LiveView::LiveView(std::FILE* out, bool json)
    : out_(out), json_(json), tty_(!json && ::isatty(::fileno(out))) {}

bool LiveView::events(const std::vector<ContactEvent>& events) {
  for (const auto& e : events) {
    if (drawn_) std::fputs("\r\033[K", out_);
    drawn_ = false;
    const std::string line = (json_ ? jsonLine(e) : humanLine(e)) + "\n";
    // Flushed per line: a process reading the pipe sees each event at once.
    if (std::fputs(line.c_str(), out_) < 0 || std::fflush(out_) != 0) return false;
  }
  return true;
}

void LiveView::status(const FlexContactDetector& detector, double t) {
  if (!tty_ || t - last_draw_ < 0.05) return;
  last_draw_ = t;
  std::ostringstream os;
  char head[32];
  std::snprintf(head, sizeof(head), "\r\033[K%9.2f s", t);
  os << head;
  for (int m = 0; m < detector.modules(); ++m) {
    const ModuleState& s = detector.state(m);
    char buf[96];
    const char* state = s.faulted ? "FAULT" : !s.calibrated ? "calib" : s.in_contact ? "CONTACT" : "-";
    std::snprintf(buf, sizeof(buf), "  m%d %6.3f V %-7s", m, s.last_value, state);
    os << buf;
  }
  std::fputs(os.str().c_str(), out_);
  std::fflush(out_);
  drawn_ = true;
}

void LiveView::finish() {
  if (drawn_) std::fputs("\r\033[K", out_);
  std::fflush(out_);
  drawn_ = false;
}

std::string calibrationSummary(const FlexContactDetector& detector) {
  std::ostringstream os;
  for (int m = 0; m < detector.modules(); ++m) {
    const ModuleState& s = detector.state(m);
    char buf[200];
    std::snprintf(buf, sizeof(buf),
                  "glassnav-contact: calibrated module %d: baseline %.4f V, sigma %.5f V, onset at +/-%.4f V "
                  "(%.4f / %.4f V), polarity %s\n",
                  m, s.baseline, s.sigma, s.delta, s.lowerThreshold(), s.upperThreshold(),
                  std::string(toString(detector.config().polarity)).c_str());
    os << buf;
  }
  return os.str();
}

std::string runSummary(const SensorStats& st, const FlexContactDetector& detector) {
  const DetectorStats& d = detector.stats();
  std::ostringstream os;
  os << "glassnav-contact: " << st.samples << " samples";
  if (st.lines > 0) os << " from " << st.lines << " lines";
  os << "; skipped lines: " << st.skipped.total() << " (bad token " << st.skipped.bad_token
     << ", wrong field count " << st.skipped.wrong_field_count << ", out of range " << st.skipped.out_of_range
     << ", overlong " << st.skipped.overlong << ", empty " << st.skipped.empty << ", partial after open "
     << st.skipped.partial << "); disconnects " << st.disconnects << ", reconnects " << st.reconnects << "\n";
  os << "glassnav-contact: events: " << d.contacts << " contact, " << d.releases << " release, " << d.faults
     << " fault, " << d.recoveries << " recovered; samples skipped by the detector: " << d.skipped_non_finite
     << " non-finite, " << d.skipped_out_of_order << " out of order\n";
  if (!detector.calibrated())
    os << "glassnav-contact: warning: the stream ended before calibration completed\n";
  return os.str();
}

}  // namespace glassnav::contact_tool
