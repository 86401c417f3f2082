#pragma once
/// @file
/// Recording and replay of contact samples as CSV: a header `t,v0,v1,…` then one row per sample, t in
/// seconds and values in volts. ContactCsvWriter writes exactly what ReplayContactSensor reads; numbers
/// are written in their shortest exact form, so a replay sees bit-identical samples.

#include "glassnav/contact/contact_sensor.hpp"

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace glassnav {

/// Streams a CSV recording as samples, in batches. Invalid rows raise glassnav::Error naming the file,
/// line and value: a recording is input the user chose, not noise to skip.
class ReplayContactSensor final : public ContactSensor {
 public:
  /// Opens `path` and reads its header; throws glassnav::Error if it cannot be read or is malformed.
  explicit ReplayContactSensor(const std::string& path, std::size_t batch = 256);

  int modules() const override { return modules_; }
  /// Appends up to `batch` samples without waiting (the timeout is ignored); EndOfStream once exhausted.
  ReadStatus read(std::vector<ContactSample>& out, double timeout_s) override;
  /// Time of the last sample returned (0 before the first) [s].
  double now() const override { return last_t_; }
  SensorStats stats() const override;

  /// Fraction of the file consumed, in [0, 1] [-].
  double progress() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::size_t batch_;
  int modules_ = 0;
  std::uint64_t line_no_ = 1, samples_ = 0, bytes_read_ = 0, file_size_ = 0;
  double last_t_ = 0.0;
  bool have_t_ = false, done_ = false;
  std::string row_;
};

/// Writes samples in the format ReplayContactSensor reads.
class ContactCsvWriter {
 public:
  /// Creates (truncates) `path` and writes the header for `modules` modules; throws glassnav::Error
  /// naming the path if it cannot be opened.
  ContactCsvWriter(const std::string& path, int modules);
  ~ContactCsvWriter();
  ContactCsvWriter(const ContactCsvWriter&) = delete;
  ContactCsvWriter& operator=(const ContactCsvWriter&) = delete;

  /// Appends one row; values.size() must equal the module count. Throws glassnav::Error on a write error.
  void write(const ContactSample& sample);
  /// Pushes buffered rows to the file.
  void flush();
  std::uint64_t rows() const { return rows_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  int modules_;
  std::uint64_t rows_ = 0;
};

/// The CSV header for `modules` modules: "t,v0,v1,…".
std::string contactCsvHeader(int modules);

}  // namespace glassnav
