#include "glassnav/sim/random_scene.hpp"

#include "glassnav/error.hpp"
#include "scene_families.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace glassnav {

void RandomSceneConfig::validate() const {
  require(std::isfinite(length) && length >= 6.0, "RandomSceneConfig.length", length, "must be >= 6 m");
  require(std::isfinite(width) && width >= 4.0, "RandomSceneConfig.width", width, "must be >= 4 m");
  require(std::isfinite(height) && height >= 2.2, "RandomSceneConfig.height", height, "must be >= 2.2 m");
  require(min_panes >= 1, "RandomSceneConfig.min_panes", min_panes, "must be >= 1");
  require(max_panes >= min_panes, "RandomSceneConfig.max_panes", max_panes, "must be >= min_panes");
  require(std::isfinite(min_frame) && min_frame > 0, "RandomSceneConfig.min_frame", min_frame, "must be > 0 m");
  require(std::isfinite(max_frame) && max_frame >= min_frame, "RandomSceneConfig.max_frame", max_frame,
          "must be >= min_frame");
  require(std::isfinite(min_confidence) && min_confidence > 0 && min_confidence <= 0.98,
          "RandomSceneConfig.min_confidence", min_confidence, "must be in (0, 0.98]");
  require(goals >= 1, "RandomSceneConfig.goals", goals, "must be >= 1");
  require(max_furniture >= 0, "RandomSceneConfig.max_furniture", max_furniture, "must be >= 0");
  require(std::isfinite(tall_height) && tall_height >= 3.0, "RandomSceneConfig.tall_height", tall_height,
          "must be >= 3 m");
  require(std::isfinite(clearance) && clearance > 0 && clearance < 1.0, "RandomSceneConfig.clearance",
          clearance, "must be in (0, 1) m");
  require(std::isfinite(reach_resolution) && reach_resolution >= 0.02 && reach_resolution <= clearance,
          "RandomSceneConfig.reach_resolution", reach_resolution, "must be in [0.02 m, clearance]");
}

bool segmentCrossesPane(const ScenePane& pane, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const PaneGeometry g = paneGeometry(pane);
  const double da = g.normal.dot(a - g.centroid), db = g.normal.dot(b - g.centroid);
  if (da * db >= 0) return false;  // both on one side (or touching the plane)
  const Eigen::Vector3d p = a + (b - a) * (da / (da - db));
  return contains(g.polygon, g.plane_frame.to2d(p));
}

namespace {

struct WallItem {
  double y0, y1, z0, z1;  // outline in the wall (the frame band included for panes) [m]
  int pane = -1;          // index into Scene::panes, -1 for the doorway
};

using sim_detail::box;

// Horizontal distance from p to a box footprint [m].
double footprintDistance(const SceneBox& b, const Eigen::Vector3d& p) {
  const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
  const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
  return std::hypot(dx, dy);
}

// The room generator's random draws; each builds its distribution afresh, as the generator always has.
struct RoomDraw {
  std::mt19937_64 rng;
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
};

// Panes of both kinds; a doorway when nothing else lets the vehicle through without passing glass.
// The items come shuffled, each at y0 = 0 with its width in y1.
std::vector<WallItem> drawWallItems(Scene& s, const RandomSceneConfig& c, RoomDraw& draw) {
  const int n = std::uniform_int_distribution<int>(c.min_panes, c.max_panes)(draw.rng);
  std::vector<WallItem> items;
  bool open_way = false;
  for (int i = 0; i < n; ++i) {
    ScenePane p;
    p.glass = draw.chance(0.6);
    p.frame = draw.uniform(c.min_frame, c.max_frame);
    p.confidence = draw.uniform(c.min_confidence, 0.98);
    const double w = draw.uniform(1.1, 1.5), z0 = draw.uniform(0.45, 0.7), z1 = draw.uniform(1.65, 1.95);
    open_way = open_way || !p.glass;
    items.push_back({0.0, w + 2 * p.frame, z0 - p.frame, z1 + p.frame, static_cast<int>(s.panes.size())});
    s.panes.push_back(p);
  }
  if (!open_way || draw.chance(0.4)) items.push_back({0.0, draw.uniform(1.2, 1.4), 0.0, 2.1, -1});
  std::shuffle(items.begin(), items.end(), draw.rng);
  return items;
}

// Places the items along the wall of width W; false where they do not fit.
bool spreadWallItems(std::vector<WallItem>& items, double W, RoomDraw& draw) {
  double used = 0.6 + 0.4 * static_cast<double>(items.size() - 1);  // end margins, least gaps
  for (const auto& it : items) used += it.y1;
  const double slack = W - used;
  if (slack < 0) return false;
  // Spread the slack over the k + 1 gaps at random.
  std::vector<double> share(items.size() + 1);
  for (auto& x : share) x = draw.uniform(0.0, 1.0);
  double total = 0;
  for (double x : share) total += x;
  double y = 0.3;
  for (size_t i = 0; i < items.size(); ++i) {
    y += slack * share[i] / total + (i > 0 ? 0.4 : 0.0);
    const double w = items[i].y1;
    items[i].y0 = y;
    items[i].y1 = y + w;
    y += w;
  }
  return true;
}

// The dividing wall at x = xw around the items, and the pane corners inside their frames.
void buildDividingWall(Scene& s, const std::vector<WallItem>& items, double xw, double W, double H) {
  const double t = 0.05;
  double cursor = 0.0;
  for (const auto& it : items) {
    if (it.y0 > cursor) s.boxes.push_back(box({xw - t, cursor, 0.0}, {xw + t, it.y0, H}, 0.8));
    if (it.z0 > 0) s.boxes.push_back(box({xw - t, it.y0, 0.0}, {xw + t, it.y1, it.z0}, 0.8));
    if (it.z1 < H) s.boxes.push_back(box({xw - t, it.y0, it.z1}, {xw + t, it.y1, H}, 0.8));
    cursor = it.y1;
    if (it.pane < 0) continue;
    ScenePane& p = s.panes[static_cast<size_t>(it.pane)];
    const double f = p.frame;
    p.corners = {{xw, it.y0 + f, it.z0 + f},
                 {xw, it.y1 - f, it.z0 + f},
                 {xw, it.y1 - f, it.z1 - f},
                 {xw, it.y0 + f, it.z1 - f}};
  }
  if (cursor < W) s.boxes.push_back(box({xw - t, cursor, 0.0}, {xw + t, W, H}, 0.8));
}

// Start and first goal on a straight line through a random pane, then the other goals alternating
// sides; false where the line misses the pane.
bool placeStartAndGoals(Scene& s, const RandomSceneConfig& c, double xw, RoomDraw& draw) {
  const double L = c.length, W = c.width;
  const ScenePane& target = s.panes[std::uniform_int_distribution<size_t>(0, s.panes.size() - 1)(draw.rng)];
  const double ty0 = target.corners[0].y(), ty1 = target.corners[1].y();
  const double tz0 = target.corners[0].z(), tz1 = target.corners[2].z();
  const Eigen::Vector3d aim(xw, draw.uniform(ty0 + 0.2 * (ty1 - ty0), ty1 - 0.2 * (ty1 - ty0)),
                            draw.uniform(tz0 + 0.2 * (tz1 - tz0), tz1 - 0.2 * (tz1 - tz0)));
  s.start = {draw.uniform(0.8, xw - 1.6), std::clamp(aim.y() + draw.uniform(-1.2, 1.2), 0.8, W - 0.8),
             draw.uniform(0.9, 1.5)};
  const double gx = draw.uniform(xw + 1.6, L - 0.8);
  Eigen::Vector3d g0 = s.start + (aim - s.start) * ((gx - s.start.x()) / (aim.x() - s.start.x()));
  g0.y() = std::clamp(g0.y(), 0.8, W - 0.8);
  g0.z() = std::clamp(g0.z(), 0.8, 1.8);
  if (!segmentCrossesPane(target, s.start, g0)) return false;
  s.goals.push_back(g0);
  for (int k = 1; k < c.goals; ++k) {
    const bool far = k % 2 == 0;
    s.goals.push_back({far ? draw.uniform(xw + 1.6, L - 0.8) : draw.uniform(0.8, xw - 1.6),
                       draw.uniform(0.8, W - 0.8), draw.uniform(0.8, 1.6)});
  }
  return true;
}

// Low furniture, clear of the wall's approaches, the start and the goals.
void addFurniture(Scene& s, const RandomSceneConfig& c, double xw, RoomDraw& draw) {
  const double L = c.length, W = c.width;
  for (int side = 0; side < 2; ++side) {
    const int m = std::uniform_int_distribution<int>(0, c.max_furniture)(draw.rng);
    for (int k = 0; k < m; ++k)
      for (int tries = 0; tries < 20; ++tries) {
        const double sx = draw.uniform(0.4, 0.8), sy = draw.uniform(0.4, 0.8), h = draw.uniform(0.4, 0.9);
        const double x0 = side == 0 ? draw.uniform(0.3, xw - 1.2 - sx) : draw.uniform(xw + 1.2, L - 0.3 - sx);
        const double y0 = draw.uniform(0.3, W - 0.3 - sy);
        const SceneBox b = box({x0, y0, 0.0}, {x0 + sx, y0 + sy, h}, 0.45);
        bool clear = footprintDistance(b, s.start) > 0.9;
        for (const auto& g : s.goals) clear = clear && footprintDistance(b, g) > 0.9;
        if (!clear) continue;
        s.boxes.push_back(b);
        break;
      }
  }
}

}  // namespace

Scene randomScene(std::uint64_t seed, const RandomSceneConfig& c) {
  c.validate();
  if (c.family != SceneFamily::Room) return sim_detail::familyScene(seed, c);
  // The room family below is the soak's original generator: its scenes must not change for a seed.
  RoomDraw draw{std::mt19937_64(seed)};
  const double L = c.length, W = c.width, H = c.height, xw = 0.5 * L;

  for (int attempt = 0; attempt < 200; ++attempt) {
    Scene s;
    s.name = "random_" + std::to_string(seed);
    sim_detail::addShell(s, L, W, H);
    std::vector<WallItem> items = drawWallItems(s, c, draw);
    if (!spreadWallItems(items, W, draw)) continue;
    buildDividingWall(s, items, xw, W, H);
    if (!placeStartAndGoals(s, c, xw, draw)) continue;
    addFurniture(s, c, xw, draw);
    s.validate();
    return s;
  }
  fail("randomScene: no fair scene after 200 attempts for seed ", seed, " (room too narrow for its panes?)");
}

}  // namespace glassnav
