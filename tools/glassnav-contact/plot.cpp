// --plot: the recorded signals with their thresholds and events, like the paper's fig:realworld_combined
// (1b).
#include "output.hpp"

#include "glassnav/error.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace glassnav::contact_tool {
namespace {

const cv::Scalar kModuleColours[] = {{200, 90, 20}, {30, 120, 230}, {60, 160, 60}, {150, 60, 170}};
constexpr int kWidth = 1400, kHeight = 560, kLeft = 80, kRight = 30, kTop = 40, kBottom = 60;

/// A "nice" tick step (1, 2 or 5 × 10^k) giving about `n` ticks over `span`.
double tickStep(double span, int n) {
  const double raw = span / n;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0})
    if (f * p >= raw) return f * p;
  return 10.0 * p;
}

void dashedLine(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& c, int dash = 8) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  for (double s = 0; s < len; s += 2.0 * dash) {
    const double e = std::min(len, s + dash);
    const cv::Point p(a.x + static_cast<int>((b.x - a.x) * s / len),
                      a.y + static_cast<int>((b.y - a.y) * s / len));
    const cv::Point q(a.x + static_cast<int>((b.x - a.x) * e / len),
                      a.y + static_cast<int>((b.y - a.y) * e / len));
    cv::line(img, p, q, c, 1, cv::LINE_AA);
  }
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          cv::Scalar c = {40, 40, 40}) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

// The plot area: time [t0, t1] s and voltage [lo, hi] V onto W × H pixels right of kLeft, below kTop.
struct Axes {
  double t0, t1, lo, hi;
  int W, H;
  int X(double t) const { return kLeft + static_cast<int>(std::lround((t - t0) / (t1 - t0) * W)); }
  int Y(double v) const { return kTop + static_cast<int>(std::lround((hi - v) / (hi - lo) * H)); }
};

// The recording's time span, and its voltage range with the thresholds and a margin.
Axes plotAxes(const PlotData& d) {
  double t0 = d.t.empty() ? 0.0 : d.t.front(), t1 = d.t.empty() ? 1.0 : d.t.back();
  if (t1 <= t0) t1 = t0 + 1.0;
  double lo = 1e300, hi = -1e300;
  for (const auto& v : d.values)
    for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x);
  for (const auto& s : d.modules)
    if (s.calibrated) lo = std::min(lo, s.lowerThreshold()), hi = std::max(hi, s.upperThreshold());
  if (!(lo < hi)) lo = 0.0, hi = d.config.reference_voltage;
  const double pad = 0.08 * (hi - lo);
  lo -= pad, hi += pad;
  return {t0, t1, lo, hi, kWidth - kLeft - kRight, kHeight - kTop - kBottom};
}

// Axes, grid and ticks.
void drawGrid(cv::Mat& img, const Axes& ax) {
  const int W = ax.W, H = ax.H;
  const cv::Scalar grid(228, 228, 228), axis(60, 60, 60);
  char buf[64];
  const double tx = tickStep(ax.t1 - ax.t0, 10), ty = tickStep(ax.hi - ax.lo, 6);
  for (double t = std::ceil(ax.t0 / tx) * tx; t <= ax.t1 + 1e-9; t += tx) {
    cv::line(img, {ax.X(t), kTop}, {ax.X(t), kTop + H}, grid);
    std::snprintf(buf, sizeof(buf), "%g", t);
    text(img, buf, {ax.X(t) - 12, kTop + H + 20});
  }
  for (double v = std::ceil(ax.lo / ty) * ty; v <= ax.hi + 1e-12; v += ty) {
    cv::line(img, {kLeft, ax.Y(v)}, {kLeft + W, ax.Y(v)}, grid);
    std::snprintf(buf, sizeof(buf), "%.3g", v);
    text(img, buf, {8, ax.Y(v) + 5});
  }
  cv::rectangle(img, {kLeft, kTop}, {kLeft + W, kTop + H}, axis);
  text(img, "t [s]", {kLeft + W / 2 - 15, kHeight - 15}, 0.5);
  text(img, "[V]", {8, kTop - 12}, 0.5);
}

// Signals: per pixel column the min-max envelope, so long recordings stay legible and fast to draw.
void drawSignals(cv::Mat& img, const PlotData& d, const Axes& ax) {
  const int modules = static_cast<int>(d.values.size());
  char buf[64];
  for (int m = 0; m < modules; ++m) {
    const cv::Scalar c = kModuleColours[m % 4];
    const auto& v = d.values[static_cast<std::size_t>(m)];
    int col = -1, ymin = 0, ymax = 0;
    bool after_gap = false;  // no line across a stall: there was no signal
    cv::Point prev(-1, -1);
    for (std::size_t i = 0; i <= v.size(); ++i) {
      const int x = i < v.size() ? ax.X(d.t[i]) : -2;
      if (x != col && col >= 0) {
        const cv::Point mid(col, (ymin + ymax) / 2);
        cv::line(img, {col, ymin}, {col, ymax}, c, 1, cv::LINE_AA);
        if (prev.x >= 0 && !after_gap) cv::line(img, prev, mid, c, 1, cv::LINE_AA);
        prev = mid;
      }
      if (i == v.size()) break;
      const int y = ax.Y(v[i]);
      if (x != col) {
        after_gap = i > 0 && d.t[i] - d.t[i - 1] > d.config.stall_timeout;
        col = x, ymin = ymax = y;
      }
      ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
    std::snprintf(buf, sizeof(buf), "module %d", m);
    cv::line(img, {kLeft + 10 + 120 * m, 22}, {kLeft + 40 + 120 * m, 22}, c, 2);
    text(img, buf, {kLeft + 45 + 120 * m, 27});
  }
}

// Thresholds after calibration: dashed black onset lines (as in the paper), dashed grey release lines.
void drawThresholds(cv::Mat& img, const PlotData& d, const Axes& ax) {
  const double tc = std::max(ax.t0, d.calibrated_at);
  if (d.calibrated_at < 0.0) return;
  cv::line(img, {ax.X(tc), kTop}, {ax.X(tc), kTop + ax.H}, {170, 170, 170});
  text(img, "calibrated", {ax.X(tc) + 4, kTop + ax.H - 6}, 0.4, {120, 120, 120});
  const double t1 = ax.t1;
  for (const auto& s : d.modules) {
    if (!s.calibrated) continue;
    const double r = d.config.release_ratio * s.delta;
    if (d.config.polarity != Polarity::Falling) {
      dashedLine(img, {ax.X(tc), ax.Y(s.upperThreshold())}, {ax.X(t1), ax.Y(s.upperThreshold())}, {0, 0, 0});
      dashedLine(img, {ax.X(tc), ax.Y(s.baseline + r)}, {ax.X(t1), ax.Y(s.baseline + r)}, {160, 160, 160}, 4);
    }
    if (d.config.polarity != Polarity::Rising) {
      dashedLine(img, {ax.X(tc), ax.Y(s.lowerThreshold())}, {ax.X(t1), ax.Y(s.lowerThreshold())}, {0, 0, 0});
      dashedLine(img, {ax.X(tc), ax.Y(s.baseline - r)}, {ax.X(t1), ax.Y(s.baseline - r)}, {160, 160, 160}, 4);
    }
  }
}

// Events: a marker at (t, value) in the module's colour, a label above the plot area for faults.
void drawEvents(cv::Mat& img, const PlotData& d, const Axes& ax) {
  const int H = ax.H;
  for (const auto& e : d.events) {
    const cv::Point p(ax.X(e.t), std::clamp(ax.Y(e.value), kTop, kTop + H));
    const cv::Scalar c = kModuleColours[e.module % 4];
    switch (e.type) {
      case ContactEventType::Contact:
        cv::circle(img, p, 6, c, 2, cv::LINE_AA);
        break;
      case ContactEventType::Release:
        cv::drawMarker(img, p, c, cv::MARKER_TRIANGLE_DOWN, 10, 2);
        break;
      case ContactEventType::Fault:
        cv::line(img, {p.x, kTop}, {p.x, kTop + H}, {40, 40, 210}, 1);
        text(img, "fault m" + std::to_string(e.module), {p.x + 3, kTop + 14 + 14 * e.module}, 0.4,
             {40, 40, 210});
        break;
      case ContactEventType::Recovered:
        cv::line(img, {p.x, kTop}, {p.x, kTop + H}, {40, 170, 40}, 1);
        break;
    }
  }
}

}  // namespace

void writePlot(const PlotData& d, const std::string& path) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes ax = plotAxes(d);
  drawGrid(img, ax);
  drawSignals(img, d, ax);
  drawThresholds(img, d, ax);
  drawEvents(img, d, ax);
  text(img, "o contact   v release   | fault (red) / recovered (green)   - - onset threshold",
       {kLeft + 560, 27});
  bool written = false;
  try {
    written = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    fail(path, ": cannot write the plot: ", e.what());
  }
  if (!written) fail(path, ": cannot write the plot");
}

}  // namespace glassnav::contact_tool
