#include "glassnav/contact/replay.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>

namespace glassnav {

std::string contactCsvHeader(int modules) {
  std::string h = "t";
  for (int m = 0; m < modules; ++m) h += ",v" + std::to_string(m);
  return h;
}

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> splitCommas(std::string_view s) {
  std::vector<std::string_view> out;
  for (;;) {
    const auto comma = s.find(',');
    out.push_back(trim(s.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    s.remove_prefix(comma + 1);
  }
  return out;
}
}  // namespace

ReplayContactSensor::ReplayContactSensor(const std::string& path, std::size_t batch)
    : path_(path), in_(path, std::ios::binary), batch_(batch) {
  if (!in_) fail(path_, ": cannot open the contact recording: ", std::strerror(errno));
  require(batch_ >= 1, "ReplayContactSensor batch", batch_, "must be >= 1");
  in_.seekg(0, std::ios::end);
  file_size_ = static_cast<std::uint64_t>(std::max<std::streamoff>(0, in_.tellg()));
  in_.seekg(0, std::ios::beg);
  if (!std::getline(in_, row_)) fail(path_, ":1: empty file, expected the header t,v0,v1,...");
  bytes_read_ += row_.size() + 1;
  const auto fields = splitCommas(row_);
  modules_ = static_cast<int>(fields.size()) - 1;
  bool ok = fields[0] == "t" && modules_ >= 1 && modules_ <= kMaxContactModules;
  for (int m = 0; ok && m < modules_; ++m)
    ok = fields[static_cast<std::size_t>(m) + 1] == "v" + std::to_string(m);
  if (!ok) fail(path_, ":1: header '", std::string(trim(row_)), "' is not t,v0,v1,... with 1 to 16 modules");
}

ReadStatus ReplayContactSensor::read(std::vector<ContactSample>& out, double /*timeout_s*/) {
  if (done_) return ReadStatus::EndOfStream;
  std::size_t produced = 0;
  while (produced < batch_) {
    if (!std::getline(in_, row_)) {
      done_ = true;
      break;
    }
    ++line_no_;
    bytes_read_ += row_.size() + 1;
    const std::string_view line = trim(row_);
    if (line.empty()) continue;  // a blank line (e.g. at the end of a file) carries no sample
    const auto fields = splitCommas(line);
    if (static_cast<int>(fields.size()) != modules_ + 1)
      fail(path_, ":", line_no_, ": expected ", modules_ + 1, " fields (t and ", modules_, " values), got ",
           fields.size());
    ContactSample s;
    s.values.resize(static_cast<std::size_t>(modules_));
    for (std::size_t k = 0; k < fields.size(); ++k) {
      double v = 0.0;
      const auto f = fields[k];
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(v))
        fail(path_, ":", line_no_, ": field ", k == 0 ? std::string("t") : "v" + std::to_string(k - 1), " '",
             std::string(f), "' is not a finite number");
      (k == 0 ? s.t : s.values[k - 1]) = v;
    }
    if (have_t_ && s.t < last_t_)
      fail(path_, ":", line_no_, ": time ", s.t, " s is before the previous row's ", last_t_, " s");
    have_t_ = true;
    last_t_ = s.t;
    out.push_back(std::move(s));
    ++produced;
    ++samples_;
  }
  if (produced == 0 && done_) return ReadStatus::EndOfStream;
  return ReadStatus::Ok;
}

SensorStats ReplayContactSensor::stats() const {
  SensorStats s;
  s.samples = samples_;
  s.lines = line_no_ - 1;
  s.bytes = bytes_read_;
  return s;
}

double ReplayContactSensor::progress() const {
  if (done_ || file_size_ == 0) return 1.0;
  return std::min(1.0, static_cast<double>(bytes_read_) / static_cast<double>(file_size_));
}

ContactCsvWriter::ContactCsvWriter(const std::string& path, int modules) : path_(path), modules_(modules) {
  require(modules >= 1 && modules <= kMaxContactModules, "ContactCsvWriter modules", modules,
          "must be in [1, 16]");
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) fail(path_, ": cannot create the contact recording: ", std::strerror(errno));
  const std::string header = contactCsvHeader(modules) + "\n";
  if (std::fputs(header.c_str(), file_) < 0) fail(path_, ": write error: ", std::strerror(errno));
}

ContactCsvWriter::~ContactCsvWriter() {
  if (file_) std::fclose(file_);
}

void ContactCsvWriter::write(const ContactSample& sample) {
  if (static_cast<int>(sample.values.size()) != modules_)
    fail(path_, ": sample at t=", sample.t, " s has ", sample.values.size(), " values, expected ", modules_);
  // Shortest representation that reads back to the same double: replay sees exactly these samples.
  char buf[32 * (kMaxContactModules + 1)];
  char* p = buf;
  char* const end = buf + sizeof(buf);
  p = std::to_chars(p, end, sample.t).ptr;
  for (double v : sample.values) {
    *p++ = ',';
    p = std::to_chars(p, end, v).ptr;
  }
  *p++ = '\n';
  if (std::fwrite(buf, 1, static_cast<std::size_t>(p - buf), file_) != static_cast<std::size_t>(p - buf))
    fail(path_, ": write error: ", std::strerror(errno));
  ++rows_;
}

void ContactCsvWriter::flush() {
  if (std::fflush(file_) != 0) fail(path_, ": write error: ", std::strerror(errno));
}

}  // namespace glassnav
