#pragma once
// Test helpers of the contact part: real pseudo-terminals, temporary directories and seeded flex signals.

#include <fcntl.h>
#include <pty.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace glassnav::test {

/// A pseudo-terminal pair: the test writes the ADC protocol into `master`, the code under test opens
/// `path` (the slave side) like a serial device.
struct Pty {
  int master = -1;
  int slave = -1;
  std::string path;

  Pty() {
    char name[256] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    // Close-on-exec: a spawned tool must not inherit the master, or closing it here would not hang up.
    ::fcntl(master, F_SETFD, FD_CLOEXEC);
    ::fcntl(slave, F_SETFD, FD_CLOEXEC);
    path = name;
  }
  ~Pty() { close(); }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  /// Writes all of `s` into the master side (what the device "sends").
  void write(const std::string& s) const {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::write(master, s.data() + done, s.size() - done);
      if (n < 0) throw std::runtime_error("write to pty master failed");
      done += static_cast<std::size_t>(n);
    }
  }
  /// Closing both ends makes the device vanish for whoever has the slave open (EIO / hang-up).
  void close() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
    master = slave = -1;
  }
};

/// A fresh directory under the system temp dir, removed with its contents at the end of the scope.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "glassnav-contact-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

/// Points symlink `link` at `target` atomically (a device node that is replaced while a reader retries).
inline void repoint(const std::string& link, const std::string& target) {
  const std::string tmp = link + ".new";
  std::filesystem::remove(tmp);
  std::filesystem::create_symlink(target, tmp);
  std::filesystem::rename(tmp, link);
}

/// ADC counts of a two-module flex signal: seeded Gaussian noise around `baseline` plus, on module 0, a
/// rectangular bump of `bump` counts over samples [bump_begin, bump_end).
struct FlexProfile {
  int samples = 400;
  int baseline = 1500;  // [count]
  double noise = 2.0;   // σ [count]
  int bump = 300;       // [count]
  int bump_begin = 200, bump_end = 260;
  std::uint32_t seed = 7;

  std::vector<std::vector<int>> counts() const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, noise);
    std::vector<std::vector<int>> out;
    for (int i = 0; i < samples; ++i) {
      const int b0 = (i >= bump_begin && i < bump_end) ? bump : 0;
      out.push_back({baseline + b0 + static_cast<int>(std::lround(n(rng))),
                     baseline - 100 + static_cast<int>(std::lround(n(rng)))});
    }
    return out;
  }
};

/// "a,b\n"
inline std::string line(const std::vector<int>& c) {
  std::string s;
  for (std::size_t i = 0; i < c.size(); ++i) s += (i ? "," : "") + std::to_string(c[i]);
  return s + "\n";
}

/// Writes the lines into the pty in small chunks about every `period`, like an ADC streaming at a rate
/// (time stamps are taken on arrival, so calibration needs real elapsed time).
inline void stream(const Pty& pty, const std::vector<std::vector<int>>& counts, int per_chunk = 4,
                   std::chrono::microseconds period = std::chrono::microseconds(4000)) {
  std::string chunk;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    chunk += line(counts[i]);
    if ((i + 1) % static_cast<std::size_t>(per_chunk) == 0 || i + 1 == counts.size()) {
      pty.write(chunk);
      chunk.clear();
      std::this_thread::sleep_for(period);
    }
  }
}

}  // namespace glassnav::test
