#pragma once
/// @file
/// The contact-sensing input of glassnav (paper `subsec:flex`): a ContactSensor yields timestamped
/// samples carrying one voltage per contact-sensing module. Backends: SerialAdcContactSensor (an ADC on a
/// serial line), ReplayContactSensor (a recorded CSV) and, outside this part, the simulator's flex sensor.
/// Whoever consumes samples (FlexContactDetector, ContactMonitor) depends only on this interface.

#include <cstdint>
#include <vector>

namespace glassnav {

/// Most modules one sample may carry [-]. The paper's vehicle has two.
inline constexpr int kMaxContactModules = 16;

/// One reading of every contact-sensing module at one instant.
struct ContactSample {
  double t = 0.0;              ///< time in the sensor's time base (monotonic) [s]
  std::vector<double> values;  ///< one voltage per module, index = module [V]
};

/// Input that a backend counted and skipped instead of turning it into a sample.
struct SkippedInput {
  std::uint64_t bad_token = 0;          ///< a field that is not an integer (garbage, binary noise)
  std::uint64_t wrong_field_count = 0;  ///< a line with more or fewer fields than modules
  std::uint64_t out_of_range = 0;       ///< a count outside [0, 2^adc_bits − 1]
  std::uint64_t overlong = 0;           ///< a line longer than the protocol's limit
  std::uint64_t empty = 0;              ///< an empty line
  std::uint64_t partial = 0;            ///< the possibly partial first line after (re)opening a device

  /// All skipped lines [-].
  std::uint64_t total() const {
    return bad_token + wrong_field_count + out_of_range + overlong + empty + partial;
  }
};

/// What a backend has delivered and skipped since it was created.
struct SensorStats {
  std::uint64_t samples = 0;  ///< samples delivered [-]
  std::uint64_t lines = 0;    ///< complete lines received, valid or not (0 for backends without lines) [-]
  std::uint64_t bytes = 0;    ///< bytes received (0 where not applicable) [B]
  SkippedInput skipped;       ///< lines counted and skipped
  std::uint64_t disconnects = 0;  ///< times the device was lost [-]
  std::uint64_t reconnects = 0;   ///< times it was opened again after a loss [-]
};

/// Outcome of ContactSensor::read.
enum class ReadStatus {
  Ok,           ///< connected; zero or more samples appended
  LinkLost,     ///< the device went away during this call (samples received before that were appended)
  Offline,      ///< still disconnected; the backend keeps retrying
  EndOfStream,  ///< no sample will ever follow (a replay reached its end)
};

/// Source of timestamped multi-module samples. Implementations are used from one thread.
class ContactSensor {
 public:
  virtual ~ContactSensor() = default;

  /// Number of modules in every sample [-].
  virtual int modules() const = 0;

  /// Appends the samples available now to `out`, waiting at most `timeout_s` [s] for the first one. It
  /// returns early, possibly with no sample, when a signal interrupts the wait. Sample times never decrease.
  virtual ReadStatus read(std::vector<ContactSample>& out, double timeout_s) = 0;

  /// Current time in the same time base as the samples [s]; a replay returns its last sample's time. Used
  /// to notice that samples have stopped.
  virtual double now() const = 0;

  /// Counters since construction.
  virtual SensorStats stats() const = 0;
};

}  // namespace glassnav
