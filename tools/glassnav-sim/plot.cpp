// Top-down plot of one run, after fig:sim: walls, panes, the final glass map, the track, touches, goals.
#include "output.hpp"

#include "glassnav/error.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace glassnav::sim_tool {

namespace {

// Colours (BGR).
const cv::Scalar kWall(120, 120, 120), kGlassPane(235, 190, 120), kOpeningPane(130, 130, 235);
const cv::Scalar kConfirmed(160, 60, 0), kInvalidated(40, 160, 40), kPotential(0, 150, 255),
    kUnresolved(200, 0, 200);
const cv::Scalar kTouch(180, 80, 255), kGoal(30, 30, 220), kStart(40, 150, 40), kText(30, 30, 30);

cv::Scalar modeColour(NavigatorMode m) {
  switch (m) {
    case NavigatorMode::Approaching:
      return {170, 90, 60};
    case NavigatorMode::Touching:
      return kTouch;
    case NavigatorMode::Returning:
      return {0, 140, 230};
    case NavigatorMode::Hovering:
      return {0, 0, 200};
    default:
      return {60, 60, 60};
  }
}

cv::Scalar stateColour(SurfaceState s) {
  switch (s) {
    case SurfaceState::Confirmed:
      return kConfirmed;
    case SurfaceState::Invalidated:
      return kInvalidated;
    case SurfaceState::Unresolved:
      return kUnresolved;
    default:
      return kPotential;
  }
}

struct View {
  Eigen::Vector2d min;
  double scale = 40.0;  // [px/m]
  int width = 0, height = 0, margin = 30;
  cv::Point px(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::lround(margin + (p.x() - min.x()) * scale)),
            static_cast<int>(std::lround(height - margin - (p.y() - min.y()) * scale))};
  }
};

// Top-down outline of a planar polygon: the hull of its projected corners.
std::vector<cv::Point> outline(const View& v, const std::vector<Eigen::Vector3d>& corners) {
  std::vector<cv::Point> pts;
  for (const auto& c : corners) pts.push_back(v.px(c));
  std::vector<cv::Point> hull;
  cv::convexHull(pts, hull);
  return hull;
}

void drawOutline(cv::Mat& img, const std::vector<cv::Point>& hull, const cv::Scalar& colour, int thickness) {
  if (hull.size() == 1)
    cv::circle(img, hull[0], thickness, colour, cv::FILLED, cv::LINE_AA);
  else
    cv::polylines(img, hull, true, colour, thickness, cv::LINE_AA);
}

struct LegendEntry {
  cv::Scalar colour;
  std::string text;
};

constexpr double kLegendFont = 0.42, kTitleFont = 0.45;
constexpr int kLegendRow = 17, kLegendSwatch = 28, kLegendPad = 10;  // [px]

int textWidth(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
}

// The legend's width from its widest entry, so that no entry is cut at the image's edge [px].
int legendWidth(const std::vector<LegendEntry>& entries) {
  int widest = 0;
  for (const LegendEntry& e : entries) widest = std::max(widest, textWidth(e.text, kLegendFont));
  return kLegendPad + kLegendSwatch + widest + kLegendPad;
}

void drawLegend(cv::Mat& img, int x, int y, const std::vector<LegendEntry>& entries) {
  for (const LegendEntry& e : entries) {
    cv::line(img, {x, y - 4}, {x + 22, y - 4}, e.colour, 4, cv::LINE_AA);
    cv::putText(img, e.text, {x + kLegendSwatch, y}, cv::FONT_HERSHEY_SIMPLEX, kLegendFont, kText, 1,
                cv::LINE_AA);
    y += kLegendRow;
  }
}

std::vector<LegendEntry> legendEntries() {
  return {{kWall, "wall / obstacle"},
          {kGlassPane, "glass pane"},
          {kOpeningPane, "opening (seen as glass)"},
          {kConfirmed, "map: confirmed"},
          {kInvalidated, "map: invalidated"},
          {kPotential, "map: potential"},
          {kUnresolved, "map: unresolved"},
          {modeColour(NavigatorMode::Following), "track: following"},
          {modeColour(NavigatorMode::Approaching), "track: approaching"},
          {kTouch, "track: touching / touch"},
          {modeColour(NavigatorMode::Returning), "track: returning"},
          {kGoal, "goals"}};
}

std::string runTitle(const RunResult& run) {
  std::string title = run.scene + "  " + toString(run.method);
  if (run.policy) title += std::string(" (") + toString(*run.policy) + ")";
  char stats[160];
  std::snprintf(stats, sizeof stats, "  seed %llu: %.1f s, %.1f m, %d contacts, %d collisions",
                static_cast<unsigned long long>(run.seed), run.duration_s, run.path_length_m, run.contacts,
                run.collisions);
  return title + stats;
}

// The scene's boxes that reach into the flyable height (floors and ceilings do not), its bounds and its
// panes: glass (true positives) and openings (false positives), as in fig:sim (a).
void drawScene(cv::Mat& img, const View& v, const Scene& scene) {
  const double z_lo = scene.bounds.min().z() + 1e-6, z_hi = scene.bounds.max().z() - 1e-6;
  for (const SceneBox& b : scene.boxes) {
    if (b.max.z() <= z_lo || b.min.z() >= z_hi) continue;
    const bool full = b.min.z() <= z_lo && b.max.z() >= z_hi;
    const Eigen::Vector3d lo = b.min.cwiseMax(scene.bounds.min()), hi = b.max.cwiseMin(scene.bounds.max());
    if ((hi.head<2>().array() < lo.head<2>().array()).any()) continue;
    cv::rectangle(img, v.px({lo.x(), hi.y(), 0}), v.px({hi.x(), lo.y(), 0}),
                  full ? kWall : cv::Scalar(185, 185, 185), cv::FILLED);
  }
  cv::rectangle(img, v.px({scene.bounds.min().x(), scene.bounds.max().y(), 0}),
                v.px({scene.bounds.max().x(), scene.bounds.min().y(), 0}), kText, 1);
  for (const ScenePane& p : scene.panes)
    drawOutline(img, outline(v, p.corners), p.glass ? kGlassPane : kOpeningPane, 7);
}

// The final glass map by state, the track by mode, contacts, collisions and touches.
void drawRun(cv::Mat& img, const View& v, const RunResult& run) {
  for (const SurfaceRecord& s : run.surfaces)
    drawOutline(img, outline(v, s.surface.polygonWorld()), stateColour(s.surface.state), 2);
  // Touch segments last, so that the return over the same line does not hide them.
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 1; i < run.track.size(); ++i)
      if ((run.track[i].mode == NavigatorMode::Touching) == (pass == 1))
        cv::line(img, v.px(run.track[i - 1].position), v.px(run.track[i].position),
                 modeColour(run.track[i].mode), 2, cv::LINE_AA);
  for (const ContactRecord& c : run.contact_log)
    cv::drawMarker(img, v.px(c.point), c.impact ? cv::Scalar(0, 0, 255) : kText, cv::MARKER_TILTED_CROSS, 9,
                   2);
  for (const CollisionRecord& c : run.collision_log)
    cv::drawMarker(img, v.px(c.position), cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 16, 3);
  for (const TouchRecord& t : run.touches)
    cv::circle(img, v.px(t.point), 6, kTouch, t.outcome == TouchOutcome::Confirmed ? cv::FILLED : 2,
               cv::LINE_AA);
}

void drawStartAndGoals(cv::Mat& img, const View& v, const Scene& scene) {
  cv::drawMarker(img, v.px(scene.start), kStart, cv::MARKER_SQUARE, 12, 3);
  for (std::size_t i = 0; i < scene.goals.size(); ++i) {
    const cv::Point g = v.px(scene.goals[i]);
    cv::circle(img, g, 6, kGoal, cv::FILLED, cv::LINE_AA);
    cv::putText(img, std::to_string(i), g + cv::Point(7, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, kGoal, 1,
                cv::LINE_AA);
  }
}

}  // namespace

void plotRun(const Scene& scene, const RunResult& run, const std::string& path) {
  View v;
  v.min = scene.bounds.min().head<2>();
  const Eigen::Vector2d extent = scene.bounds.max().head<2>() - v.min;
  v.scale = std::clamp(1100.0 / std::max(extent.x(), extent.y()), 20.0, 120.0);
  const std::vector<LegendEntry> entries = legendEntries();
  const std::string title = runTitle(run);
  // Everything drawn fits inside: the legend beside the map, the title line under it.
  const int legend_width = legendWidth(entries);
  const int map_width = static_cast<int>(extent.x() * v.scale) + 2 * v.margin;
  const int legend_height = v.margin + 10 + kLegendRow * static_cast<int>(entries.size());
  v.width = std::max(map_width + legend_width, v.margin + textWidth(title, kTitleFont) + kLegendPad);
  v.height = std::max(static_cast<int>(extent.y() * v.scale) + 2 * v.margin, legend_height) + 20;
  cv::Mat img(v.height, v.width, CV_8UC3, cv::Scalar(255, 255, 255));
  drawScene(img, v, scene);
  drawRun(img, v, run);
  drawStartAndGoals(img, v, scene);
  cv::putText(img, title, {v.margin, v.height - 8}, cv::FONT_HERSHEY_SIMPLEX, kTitleFont, kText, 1,
              cv::LINE_AA);
  drawLegend(img, map_width + kLegendPad, v.margin + 10, entries);
  if (!cv::imwrite(path, img)) fail(path, ": cannot write the plot");
}

}  // namespace glassnav::sim_tool
