#pragma once
// Definitions of flex_detector.hpp, included at its end (header-only: glassnav::contact_core).

#include "glassnav/contact/flex_detector.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace glassnav {

inline std::string_view toString(Polarity polarity) {
  switch (polarity) {
    case Polarity::Either:
      return "either";
    case Polarity::Rising:
      return "rising";
    case Polarity::Falling:
      return "falling";
  }
  return "unknown";
}

inline Polarity parsePolarity(std::string_view name) {
  if (name == "either") return Polarity::Either;
  if (name == "rising") return Polarity::Rising;
  if (name == "falling") return Polarity::Falling;
  fail("polarity must be either, rising or falling (got '", std::string(name), "')");
}

inline void FlexDetectorConfig::validate() const {
  const auto finite = [](double v) { return std::isfinite(v); };
  require(finite(calibration_duration) && calibration_duration >= 0.0,
          "FlexDetectorConfig.calibration_duration", calibration_duration, "must be >= 0 s");
  require(min_calibration_samples >= 2, "FlexDetectorConfig.min_calibration_samples", min_calibration_samples,
          "must be >= 2");
  require(finite(k_sigma) && k_sigma >= 0.0, "FlexDetectorConfig.k_sigma", k_sigma, "must be >= 0");
  require(finite(min_delta) && min_delta > 0.0, "FlexDetectorConfig.min_delta", min_delta, "must be > 0 V");
  require(finite(release_ratio) && release_ratio >= 0.0 && release_ratio < 1.0,
          "FlexDetectorConfig.release_ratio", release_ratio, "must be in [0, 1)");
  require(debounce_samples >= 1, "FlexDetectorConfig.debounce_samples", debounce_samples, "must be >= 1");
  require(finite(stall_timeout) && stall_timeout > 0.0, "FlexDetectorConfig.stall_timeout", stall_timeout,
          "must be > 0 s");
  require(finite(reference_voltage) && reference_voltage > 0.0, "FlexDetectorConfig.reference_voltage",
          reference_voltage, "must be > 0 V");
  require(finite(rail_margin) && rail_margin >= 0.0 && rail_margin < 0.5 * reference_voltage,
          "FlexDetectorConfig.rail_margin", rail_margin, "must be in [0, reference_voltage / 2) V");
  require(finite(rail_duration) && rail_duration >= 0.0, "FlexDetectorConfig.rail_duration", rail_duration,
          "must be >= 0 s");
}

inline FlexContactDetector::FlexContactDetector(int modules, FlexDetectorConfig config) : config_(config) {
  config_.validate();
  require(modules >= 1 && modules <= kMaxContactModules, "FlexContactDetector modules", modules,
          "must be in [1, 16]");
  modules_.resize(static_cast<std::size_t>(modules));
}

inline bool FlexContactDetector::calibrated() const {
  return std::all_of(modules_.begin(), modules_.end(), [](const Track& t) { return t.s.calibrated; });
}

inline const ModuleState& FlexContactDetector::state(int module) const {
  require(module >= 0 && module < modules(), "FlexContactDetector module", module, "is out of range");
  return modules_[static_cast<std::size_t>(module)].s;
}

inline void FlexContactDetector::recalibrate() {
  for (auto& tr : modules_) {
    const double last = tr.s.last_value;
    const bool faulted = tr.s.faulted;
    const FaultReason reason = tr.s.fault_reason;
    tr = Track{};
    tr.s.last_value = last;
    tr.s.faulted = faulted;  // a fault still needs its recovery
    tr.s.fault_reason = reason;
  }
}

inline void FlexContactDetector::setCalibration(int module, double baseline, double sigma) {
  require(module >= 0 && module < modules(), "FlexContactDetector::setCalibration module", module,
          "is out of range");
  require(std::isfinite(baseline), "FlexContactDetector::setCalibration baseline", baseline,
          "must be finite");
  require(std::isfinite(sigma) && sigma >= 0.0, "FlexContactDetector::setCalibration sigma", sigma,
          "must be >= 0 V");
  ModuleState& s = modules_[static_cast<std::size_t>(module)].s;
  s.calibrated = true;
  s.baseline = baseline;
  s.sigma = sigma;
  s.delta = std::max(config_.k_sigma * sigma, config_.min_delta);
}

inline double FlexContactDetector::onsetThreshold(const ModuleState& s) const {
  if (!s.calibrated) return 0.0;
  return config_.polarity == Polarity::Falling ? s.lowerThreshold() : s.upperThreshold();
}

inline void FlexContactDetector::emit(std::vector<ContactEvent>& events, const ContactEvent& e) {
  switch (e.type) {
    case ContactEventType::Contact:
      ++stats_.contacts;
      break;
    case ContactEventType::Release:
      ++stats_.releases;
      break;
    case ContactEventType::Fault:
      ++stats_.faults;
      break;
    case ContactEventType::Recovered:
      ++stats_.recoveries;
      break;
  }
  events.push_back(e);
}

inline void FlexContactDetector::fault(int m, double t, FaultReason reason, double threshold,
                                       std::vector<ContactEvent>& events) {
  Track& tr = modules_[static_cast<std::size_t>(m)];
  // A fault ends a contact without a release: the signal that would release it is not trustworthy.
  tr.s.faulted = true;
  tr.s.fault_reason = reason;
  tr.s.in_contact = false;
  tr.run = 0;
  tr.good_run = 0;
  emit(events, {t, ContactEventType::Fault, m, tr.s.last_value, threshold, reason});
}

inline void FlexContactDetector::checkStall(double now, std::vector<ContactEvent>& events) {
  if (!have_last_ || !(now - last_t_ > config_.stall_timeout)) return;
  const double t = last_t_ + config_.stall_timeout;
  for (int m = 0; m < modules(); ++m) {
    const ModuleState& s = modules_[static_cast<std::size_t>(m)].s;
    if (!s.faulted) fault(m, t, FaultReason::Stall, onsetThreshold(s), events);
  }
}

inline void FlexContactDetector::linkLost(double t, std::vector<ContactEvent>& events) {
  const double when = have_last_ ? std::max(t, last_t_) : t;
  for (int m = 0; m < modules(); ++m) {
    const ModuleState& s = modules_[static_cast<std::size_t>(m)].s;
    if (!s.faulted) fault(m, when, FaultReason::LinkLost, onsetThreshold(s), events);
  }
}

inline void FlexContactDetector::process(const ContactSample& sample, std::vector<ContactEvent>& events) {
  if (sample.values.size() != modules_.size())
    fail("FlexContactDetector::process: sample at t=", sample.t, " s has ", sample.values.size(),
         " values, expected ", modules_.size());
  const bool finite = std::isfinite(sample.t) && std::all_of(sample.values.begin(), sample.values.end(),
                                                             [](double v) { return std::isfinite(v); });
  if (!finite) {
    ++stats_.skipped_non_finite;
    return;
  }
  if (have_last_ && sample.t < last_t_) {
    ++stats_.skipped_out_of_order;
    return;
  }
  // The same rule as checkStall, so that a replay (no waiting) reproduces the faults of the live run.
  checkStall(sample.t, events);
  have_last_ = true;
  last_t_ = sample.t;
  ++stats_.samples;
  for (int m = 0; m < modules(); ++m)
    processModule(m, sample.t, sample.values[static_cast<std::size_t>(m)], events);
}

inline void FlexContactDetector::processModule(int m, double t, double v, std::vector<ContactEvent>& events) {
  Track& tr = modules_[static_cast<std::size_t>(m)];
  ModuleState& s = tr.s;
  const int M = config_.debounce_samples;
  s.last_value = v;
  const bool at_low = v <= config_.rail_margin;
  const bool at_high = v >= config_.reference_voltage - config_.rail_margin;
  const bool at_rail = at_low || at_high;
  if (at_rail) {
    if (tr.rail_run == 0) tr.rail_since = t;
    ++tr.rail_run;
  } else {
    tr.rail_run = 0;
  }

  if (s.faulted) {
    stepFaulted(m, t, v, at_rail, events);
    return;
  }
  if (at_rail && tr.rail_run >= M && t - tr.rail_since >= config_.rail_duration) {
    fault(m, t, FaultReason::Rail,
          at_low ? config_.rail_margin : config_.reference_voltage - config_.rail_margin, events);
    return;
  }
  if (!s.calibrated) {
    stepCalibrating(m, t, v, at_rail);
  } else if (!s.in_contact) {
    stepIdle(m, t, v, at_rail, events);
  } else {
    stepInContact(m, t, v, at_rail, events);
  }
}

inline void FlexContactDetector::stepFaulted(int m, double t, double v, bool at_rail,
                                             std::vector<ContactEvent>& events) {
  Track& tr = modules_[static_cast<std::size_t>(m)];
  ModuleState& s = tr.s;
  tr.good_run = at_rail ? 0 : tr.good_run + 1;
  if (tr.good_run >= config_.debounce_samples) {
    s.faulted = false;
    s.fault_reason = FaultReason::None;
    s.in_contact = false;
    tr.run = 0;
    tr.good_run = 0;
    emit(events, {t, ContactEventType::Recovered, m, v, onsetThreshold(s), FaultReason::None});
  }
}

inline void FlexContactDetector::stepCalibrating(int m, double t, double v, bool at_rail) {
  Track& tr = modules_[static_cast<std::size_t>(m)];
  if (at_rail) return;  // a rail is not the rest level
  if (tr.n == 0) tr.t_first = t;
  ++tr.n;
  const double d = v - tr.mean;
  tr.mean += d / static_cast<double>(tr.n);
  tr.m2 += d * (v - tr.mean);
  if (tr.n >= static_cast<std::uint64_t>(config_.min_calibration_samples) &&
      t - tr.t_first >= config_.calibration_duration) {
    const double sigma = std::sqrt(std::max(0.0, tr.m2 / static_cast<double>(tr.n)));
    setCalibration(m, tr.mean, sigma);
  }
}

inline void FlexContactDetector::stepIdle(int m, double t, double v, bool at_rail,
                                          std::vector<ContactEvent>& events) {
  Track& tr = modules_[static_cast<std::size_t>(m)];
  ModuleState& s = tr.s;
  // A rail is a wiring fault until proven otherwise, never the start of a contact: a false contact would
  // confirm glass that is not there.
  if (at_rail) {
    tr.run = 0;
    return;
  }
  const bool above = v > s.upperThreshold() && config_.polarity != Polarity::Falling;
  const bool below = v < s.lowerThreshold() && config_.polarity != Polarity::Rising;
  if (!above && !below) {
    tr.run = 0;
    return;
  }
  if (tr.run > 0 && tr.run_above != above) tr.run = 0;  // crossing to the other side restarts the count
  tr.run_above = above;
  if (++tr.run >= config_.debounce_samples) {
    tr.run = 0;
    s.in_contact = true;
    s.contact_above = above;
    emit(events, {t, ContactEventType::Contact, m, v, above ? s.upperThreshold() : s.lowerThreshold(),
                  FaultReason::None});
  }
}

inline void FlexContactDetector::stepInContact(int m, double t, double v, bool at_rail,
                                               std::vector<ContactEvent>& events) {
  Track& tr = modules_[static_cast<std::size_t>(m)];
  ModuleState& s = tr.s;
  const double release = s.releaseThreshold(config_.release_ratio);
  const bool inside = !at_rail && (s.contact_above ? v < release : v > release);
  if (!inside) {
    tr.run = 0;
    return;
  }
  if (++tr.run >= config_.debounce_samples) {
    tr.run = 0;
    s.in_contact = false;
    emit(events, {t, ContactEventType::Release, m, v, release, FaultReason::None});
  }
}

}  // namespace glassnav
