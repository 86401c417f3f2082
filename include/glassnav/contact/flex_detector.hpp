#pragma once
/// @file
/// FlexContactDetector: turns flex-sensor voltages into contact / release / fault / recovered events per
/// module (paper `subsec:flex`; the dashed thresholds of `fig:realworld_combined` (1b)).

#include "glassnav/contact/contact_event.hpp"
#include "glassnav/contact/contact_sensor.hpp"

#include <cstdint>
#include <string_view>
#include <vector>

namespace glassnav {

/// Direction in which a bending module moves its voltage (a flex divider can be wired either way).
enum class Polarity {
  Either,   ///< onset above baseline + δ or below baseline − δ
  Rising,   ///< onset above baseline + δ only
  Falling,  ///< onset below baseline − δ only
};

/// Parameters of FlexContactDetector. δ = max(k_sigma · σ, min_delta) is the onset margin.
struct FlexDetectorConfig {
  double calibration_duration = 1.0;     ///< rest samples spanning this long give baseline and σ [s]
  int min_calibration_samples = 20;      ///< and at least this many of them [samples]
  double k_sigma = 5.0;                  ///< k in δ = max(k·σ, min_delta) [-]
  double min_delta = 0.05;               ///< floor of δ, for quiet or quantised signals [V]
  Polarity polarity = Polarity::Either;  ///< which deviations count as contact
  double release_ratio = 0.5;  ///< hysteresis: release when |v − baseline| < release_ratio · δ [-], in [0, 1)
  int debounce_samples = 3;    ///< M: consecutive samples needed for onset, release and recovery [samples]
  double stall_timeout = 0.2;  ///< no sample for longer than this is a fault [s]
  double reference_voltage = 3.3;  ///< the ADC's full scale, the upper rail [V]
  double rail_margin = 0.01;       ///< a value within this of 0 V or reference_voltage is at a rail [V]
  double rail_duration = 0.1;      ///< staying at a rail this long (and ≥ M samples) is a fault [s]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// The detector's view of one module.
struct ModuleState {
  bool calibrated = false;
  double baseline = 0.0;  ///< mean at rest [V]
  double sigma = 0.0;     ///< standard deviation at rest (population) [V]
  double delta = 0.0;     ///< onset margin max(k·σ, min_delta) [V]
  bool in_contact = false;
  bool contact_above = true;  ///< side of the current or last contact (true: above baseline)
  bool faulted = false;
  FaultReason fault_reason = FaultReason::None;
  double last_value = 0.0;  ///< latest accepted value [V]

  double upperThreshold() const { return baseline + delta; }  ///< onset above [V]
  double lowerThreshold() const { return baseline - delta; }  ///< onset below [V]
  /// Release threshold on the side of the contact [V].
  double releaseThreshold(double release_ratio) const {
    return contact_above ? baseline + release_ratio * delta : baseline - release_ratio * delta;
  }
};

/// Counters of FlexContactDetector.
struct DetectorStats {
  std::uint64_t samples = 0;               ///< samples accepted [-]
  std::uint64_t skipped_non_finite = 0;    ///< samples skipped for a NaN/inf value [-]
  std::uint64_t skipped_out_of_order = 0;  ///< samples skipped for a time before the previous one [-]
  std::uint64_t contacts = 0, releases = 0, faults = 0, recoveries = 0;  ///< events emitted [-]
};

/// Per-module contact detection with calibration, hysteresis, debounce and fault handling. Feed it every
/// sample in time order (process), tell it about the passing of time (checkStall) and device loss
/// (linkLost); it appends events in time order. Deterministic: the same samples give the same events, so
/// a replay reproduces a live run.
class FlexContactDetector {
 public:
  /// `modules` in [1, kMaxContactModules]; validates `config`.
  explicit FlexContactDetector(int modules, FlexDetectorConfig config = {});

  /// Processes one sample (values.size() must equal modules()). A gap longer than stall_timeout before it
  /// first yields Fault events at (previous t + stall_timeout), as checkStall would have live.
  void process(const ContactSample& sample, std::vector<ContactEvent>& events);

  /// Emits Stall faults at (last sample t + stall_timeout) if `now` [s] is past that. Call it while waiting.
  void checkStall(double now, std::vector<ContactEvent>& events);

  /// The backend lost its device at `t` [s]: every module not yet faulted faults now.
  void linkLost(double t, std::vector<ContactEvent>& events);

  /// Starts calibration again from the next sample (modules must be at rest).
  void recalibrate();
  /// Sets a module's calibration directly, e.g. from an earlier run (baseline [V], sigma [V] ≥ 0).
  void setCalibration(int module, double baseline, double sigma);

  int modules() const { return static_cast<int>(modules_.size()); }
  /// True once every module is calibrated.
  bool calibrated() const;
  const ModuleState& state(int module) const;
  const FlexDetectorConfig& config() const { return config_; }
  const DetectorStats& stats() const { return stats_; }

 private:
  struct Track {
    ModuleState s;
    // Calibration accumulators (Welford).
    std::uint64_t n = 0;
    double mean = 0.0, m2 = 0.0, t_first = 0.0;
    int run = 0;              // consecutive samples towards the pending transition
    bool run_above = true;    // side of a pending onset
    int good_run = 0;         // consecutive good samples while faulted
    int rail_run = 0;         // consecutive samples at a rail
    double rail_since = 0.0;  // time of the first of them [s]
  };

  void processModule(int m, double t, double v, std::vector<ContactEvent>& events);
  // The per-state steps of processModule (faulted, calibrating, idle, in contact).
  void stepFaulted(int m, double t, double v, bool at_rail, std::vector<ContactEvent>& events);
  void stepCalibrating(int m, double t, double v, bool at_rail);
  void stepIdle(int m, double t, double v, bool at_rail, std::vector<ContactEvent>& events);
  void stepInContact(int m, double t, double v, bool at_rail, std::vector<ContactEvent>& events);
  void fault(int m, double t, FaultReason reason, double threshold, std::vector<ContactEvent>& events);
  void emit(std::vector<ContactEvent>& events, const ContactEvent& e);
  double onsetThreshold(const ModuleState& s) const;

  FlexDetectorConfig config_;
  std::vector<Track> modules_;
  bool have_last_ = false;
  double last_t_ = 0.0;
  DetectorStats stats_;
};

/// Parses "either", "rising" or "falling"; throws glassnav::Error naming the value otherwise.
Polarity parsePolarity(std::string_view name);
std::string_view toString(Polarity polarity);

}  // namespace glassnav

#include "glassnav/contact/detail/flex_detector_impl.hpp"
