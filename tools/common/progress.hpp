#pragma once
// Progress of long tool work on stderr, shared by the tools (header-only, tools only). On a terminal a bar
// redrawn in place; without one (a log file, CI, nohup) one line per finished unit, or per `step` units,
// so a log shows progress without a screenful of carriage returns; `quiet` silences both.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace glassnav::tools {

class Progress {
 public:
  /// `label`: what the work is ("render"); `total`: units of work; `log_every`: without a terminal, a
  /// line after every this many units (1: every unit) and after the last one.
  Progress(std::string label, std::size_t total, bool quiet, std::size_t log_every = 1)
      : label_(std::move(label)),
        total_(total),
        log_every_(std::max<std::size_t>(1, log_every)),
        quiet_(quiet),
        tty_(::isatty(STDERR_FILENO) != 0) {}

  /// Without a terminal: a line every 10 % of `total` (at least every unit).
  static std::size_t tenth(std::size_t total) { return std::max<std::size_t>(1, total / 10); }

  bool quiet() const { return quiet_; }
  bool terminal() const { return tty_; }

  /// `done` units are finished; `detail` is shown after the count on the bar, and is the logged line's text
  /// (the label when empty).
  void update(std::size_t done, const std::string& detail = {}) {
    if (quiet_) return;
    done = std::min(done, total_);
    if (tty_) {
      drawBar(done, detail);
    } else if (done > logged_ && (done - logged_ >= log_every_ || done == total_)) {
      logged_ = done;
      std::fprintf(stderr, "[%zu/%zu] %s\n", done, total_, (detail.empty() ? label_ : detail).c_str());
      std::fflush(stderr);
    }
  }

  /// Ends the bar's line (terminal only); nothing to do in a log.
  void finish() {
    if (!quiet_ && tty_ && drawn_) std::fputs("\n", stderr);
    drawn_ = false;
  }

 private:
  void drawBar(std::size_t done, const std::string& detail) {
    constexpr int kWidth = 30;
    const double fraction = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * kWidth);
    // Redraw only when something visible changes, so a captured terminal stays short.
    if (drawn_ && filled == last_filled_ && done == last_done_ && detail == last_detail_) return;
    last_filled_ = filled, last_done_ = done, last_detail_ = detail, drawn_ = true;
    std::fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu %s\033[K", label_.c_str(), filled,
                 "==============================", kWidth - filled, "", done, total_, detail.c_str());
    std::fflush(stderr);
  }

  std::string label_;
  std::size_t total_, log_every_;
  bool quiet_, tty_;
  std::size_t logged_ = 0, last_done_ = 0;
  int last_filled_ = -1;
  std::string last_detail_;
  bool drawn_ = false;
};

}  // namespace glassnav::tools
