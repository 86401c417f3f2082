#pragma once
/// @file
/// The serial line protocol of the contact-sensing ADC (public contract, docs/CONTACT.md): one line per
/// sample, terminated by `\n` or `\r\n`, one raw ADC count per module as a decimal integer, fields
/// separated by a comma and/or spaces, e.g. `512,498`. Counts become volts as
/// count · reference_voltage / (2^adc_bits − 1).

#include "glassnav/contact/contact_sensor.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace glassnav {

/// Parameters of the line protocol.
struct LineProtocolConfig {
  int modules = 2;                    ///< fields per line, one per module [-], in [1, kMaxContactModules]
  int adc_bits = 12;                  ///< ADC resolution [bit], in [1, 24]
  double reference_voltage = 3.3;     ///< voltage of the full-scale count 2^adc_bits − 1 [V]
  std::size_t max_line_length = 128;  ///< longer lines (without terminator) are skipped [B]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Why one line was rejected.
enum class LineError {
  None,
  Empty,            ///< nothing but whitespace
  BadToken,         ///< a character that cannot belong to the protocol (garbage, binary noise)
  WrongFieldCount,  ///< well-formed integers, but not one per module
  OutOfRange,       ///< an integer outside [0, 2^adc_bits − 1]
};

/// Parses one line without its terminator into `counts` (resized to the number of fields found). A
/// trailing `\r` is accepted.
LineError parseCountLine(std::string_view line, int modules, std::int64_t max_count,
                         std::vector<std::int64_t>& counts);

/// Incremental parser: bytes in (any split), samples out. Partial lines are kept across feed() calls;
/// every rejected line is counted in skipped() and yields no sample.
class LineParser {
 public:
  explicit LineParser(LineProtocolConfig config = {});

  /// Parses `n` bytes received at time `t` [s], appending one sample (stamped `t`) per valid line.
  /// Returns the number of samples appended.
  std::size_t feed(const char* data, std::size_t n, double t, std::vector<ContactSample>& out);

  /// Drops the line in progress and the next bytes up to and including the next `\n`, counted as one
  /// partial line: after opening a device the first line may have started before we listened.
  void resync();

  /// Volts of a raw count [V].
  double toVolts(std::int64_t count) const { return static_cast<double>(count) * volts_per_count_; }

  const LineProtocolConfig& config() const { return config_; }
  const SkippedInput& skipped() const { return skipped_; }
  std::uint64_t lines() const { return lines_; }

 private:
  void finishLine(double t, std::vector<ContactSample>& out, std::size_t& produced);

  LineProtocolConfig config_;
  std::int64_t max_count_;
  double volts_per_count_;
  std::string line_;
  bool overlong_ = false;
  bool discarding_ = false;
  std::vector<std::int64_t> counts_;
  SkippedInput skipped_;
  std::uint64_t lines_ = 0;
};

}  // namespace glassnav

#include "glassnav/contact/detail/line_protocol_impl.hpp"
