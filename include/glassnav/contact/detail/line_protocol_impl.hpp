#pragma once
// Definitions of line_protocol.hpp, included at its end (header-only: glassnav::contact_core).

#include "glassnav/contact/line_protocol.hpp"

#include "glassnav/error.hpp"

#include <cmath>
#include <cstring>

namespace glassnav {

inline void LineProtocolConfig::validate() const {
  require(modules >= 1 && modules <= kMaxContactModules, "LineProtocolConfig.modules", modules,
          "must be in [1, 16]");
  require(adc_bits >= 1 && adc_bits <= 24, "LineProtocolConfig.adc_bits", adc_bits, "must be in [1, 24] bit");
  require(std::isfinite(reference_voltage) && reference_voltage > 0.0, "LineProtocolConfig.reference_voltage",
          reference_voltage, "must be > 0 V");
  require(max_line_length >= 1 && max_line_length <= 65536, "LineProtocolConfig.max_line_length",
          max_line_length, "must be in [1, 65536] B");
}

namespace detail {
constexpr bool isBlank(char c) {
  return c == ' ' || c == '\t';
}
constexpr bool isDigit(char c) {
  return c >= '0' && c <= '9';
}
}  // namespace detail

inline LineError parseCountLine(std::string_view line, int modules, std::int64_t max_count,
                                std::vector<std::int64_t>& counts) {
  counts.clear();
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (i < n && detail::isBlank(line[i])) ++i;
  if (i == n) return LineError::Empty;
  bool out_of_range = false;
  for (;;) {
    // One field: optional sign, digits. A sign is parsed so that "-3" reads as out of range, not garbage.
    bool negative = false;
    if (i < n && (line[i] == '-' || line[i] == '+')) negative = line[i++] == '-';
    if (i == n || !detail::isDigit(line[i])) return LineError::BadToken;
    std::int64_t value = 0;
    int digits = 0;
    while (i < n && detail::isDigit(line[i])) {
      if (++digits <= 12) value = value * 10 + (line[i] - '0');
      ++i;
    }
    if (negative && value != 0) out_of_range = true;
    if (digits > 12 || value > max_count) out_of_range = true;
    counts.push_back(value);
    // Separator: blanks with at most one comma among them, or the end of the line.
    while (i < n && detail::isBlank(line[i])) ++i;
    if (i == n) break;
    if (line[i] == ',') {
      ++i;
      while (i < n && detail::isBlank(line[i])) ++i;
      if (i == n) return LineError::BadToken;  // trailing comma: a field is missing
    } else if (!detail::isDigit(line[i]) && line[i] != '-' && line[i] != '+') {
      return LineError::BadToken;
    } else if (!detail::isBlank(line[i - 1])) {
      return LineError::BadToken;  // e.g. "12-3": no separator between the fields
    }
  }
  if (static_cast<int>(counts.size()) != modules) return LineError::WrongFieldCount;
  if (out_of_range) return LineError::OutOfRange;
  return LineError::None;
}

inline LineParser::LineParser(LineProtocolConfig config) : config_(config) {
  config_.validate();
  max_count_ = (std::int64_t{1} << config_.adc_bits) - 1;
  volts_per_count_ = config_.reference_voltage / static_cast<double>(max_count_);
  line_.reserve(config_.max_line_length + 1);
  counts_.reserve(static_cast<std::size_t>(kMaxContactModules) + 1);
}

inline void LineParser::resync() {
  line_.clear();
  overlong_ = false;
  discarding_ = true;
}

inline void LineParser::finishLine(double t, std::vector<ContactSample>& out, std::size_t& produced) {
  ++lines_;
  if (discarding_) {
    discarding_ = false;
    ++skipped_.partial;
  } else if (overlong_) {
    ++skipped_.overlong;
  } else {
    switch (parseCountLine(line_, config_.modules, max_count_, counts_)) {
      case LineError::None: {
        ContactSample& s = out.emplace_back();
        s.t = t;
        s.values.resize(counts_.size());
        for (std::size_t k = 0; k < counts_.size(); ++k) s.values[k] = toVolts(counts_[k]);
        ++produced;
        break;
      }
      case LineError::Empty:
        ++skipped_.empty;
        break;
      case LineError::BadToken:
        ++skipped_.bad_token;
        break;
      case LineError::WrongFieldCount:
        ++skipped_.wrong_field_count;
        break;
      case LineError::OutOfRange:
        ++skipped_.out_of_range;
        break;
    }
  }
  line_.clear();
  overlong_ = false;
}

inline std::size_t LineParser::feed(const char* data, std::size_t n, double t,
                                    std::vector<ContactSample>& out) {
  std::size_t produced = 0;
  const char* p = data;
  const char* end = data + n;
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char* stop = nl ? nl : end;
    if (!discarding_ && !overlong_) {
      const std::size_t len = static_cast<std::size_t>(stop - p);
      // The limit applies to the line without its terminator; a trailing '\r' is part of the terminator.
      const std::size_t limit = config_.max_line_length + 1;
      if (line_.size() + len > limit) {
        overlong_ = true;
        line_.clear();
      } else {
        line_.append(p, len);
      }
    }
    if (!nl) break;
    if (!overlong_ && line_.size() == config_.max_line_length + 1 && line_.back() != '\r') overlong_ = true;
    finishLine(t, out, produced);
    p = nl + 1;
  }
  return produced;
}

}  // namespace glassnav
