// The soak's hard scene families (random_scene.hpp); scene_reachability.cpp keeps them fair.
#include "scene_families.hpp"

#include "glassnav/error.hpp"
#include "glassnav/sim/scene_truth.hpp"
#include "glassnav/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace glassnav {

const char* toString(SceneFamily family) {
  switch (family) {
    case SceneFamily::Room:
      return "room";
    case SceneFamily::Enclosure:
      return "enclosure";
    case SceneFamily::GlassCorridor:
      return "glass-corridor";
    case SceneFamily::LCorner:
      return "l-corner";
    case SceneFamily::Overhang:
      return "overhang";
    case SceneFamily::HighGoal:
      return "high-goal";
  }
  return "room";
}

std::vector<SceneFamily> sceneFamilies() {
  return {SceneFamily::Room,    SceneFamily::Enclosure, SceneFamily::GlassCorridor,
          SceneFamily::LCorner, SceneFamily::Overhang,  SceneFamily::HighGoal};
}

SceneFamily sceneFamilyFromString(const std::string& text) {
  std::string names;
  for (SceneFamily f : sceneFamilies()) {
    if (text == toString(f)) return f;
    names += names.empty() ? "" : ", ";
    names += toString(f);
  }
  fail("unknown scene family '", text, "' (known: ", names, ")");
}

namespace sim_detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Draw {
  std::mt19937_64 rng;
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
};



// A vertical pane whose frame outline runs from a to b (x, y) and from z0 to z1; the glass or opening is
// inset by its frame, which is drawn like the room family's (width and confidence).
void addPane(Scene& s, Draw& d, const RandomSceneConfig& c, const Eigen::Vector2d& a,
             const Eigen::Vector2d& b, double z0, double z1, bool glass) {
  ScenePane p;
  p.glass = glass;
  p.frame = d.uniform(c.min_frame, c.max_frame);
  p.confidence = d.uniform(c.min_confidence, 0.98);
  const Eigen::Vector2d u = (b - a).normalized();
  const Eigen::Vector2d a2 = a + p.frame * u, b2 = b - p.frame * u;
  const double lo = z0 + p.frame, hi = z1 - p.frame;
  p.corners = {{a2.x(), a2.y(), lo}, {b2.x(), b2.y(), lo}, {b2.x(), b2.y(), hi}, {a2.x(), a2.y(), hi}};
  s.panes.push_back(p);
}

// A square post of side `side` centred at (x, y), from the floor to z1.
SceneBox post(const Eigen::Vector2d& at, double side, double z1) {
  const double h = 0.5 * side;
  return box({at.x() - h, at.y() - h, 0.0}, {at.x() + h, at.y() + h, z1}, 0.35);
}

// 4–5 panes meeting at posts; goals inside (a pane is then an opening) and beyond.
bool enclosure(Scene& s, Draw& d, const RandomSceneConfig& c) {
  const double L = c.length, W = c.width, H = c.height;
  addShell(s, L, W, H);
  const int k = d.integer(4, 5);
  const double R = d.uniform(1.2, 1.5), rot = d.uniform(0.0, 2 * kPi);
  if (W < 2 * R + 2.2) return false;
  const Eigen::Vector2d centre(d.uniform(0.5 * L - 0.5, 0.5 * L + 0.5), d.uniform(R + 1.1, W - R - 1.1));
  // Up to the ceiling, or with a band above too low to fly through (< 2 × clearance).
  const double top = d.chance(0.5) ? H : std::min(H, d.uniform(1.9, 2.1));
  const int plan = d.integer(0, 2);  // 0: inside, then beyond; 1: beyond, then inside; 2: beyond, then back
  const bool inside_goal = plan != 2;
  const double side = 0.1;
  std::vector<Eigen::Vector2d> v;
  for (int i = 0; i < k; ++i) {
    const double a = rot + 2 * kPi * i / k;
    v.push_back(centre + R * Eigen::Vector2d(std::cos(a), std::sin(a)));
    s.boxes.push_back(post(v.back(), side, top));
  }
  const std::size_t first_pane = s.panes.size();
  bool opening = false;
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector2d a = v[static_cast<std::size_t>(i)], b = v[static_cast<std::size_t>((i + 1) % k)];
    const Eigen::Vector2d u = (b - a).normalized();
    const bool glass = d.chance(0.6);
    opening = opening || !glass;
    addPane(s, d, c, a + 0.5 * side * u, b - 0.5 * side * u, 0.0, top, glass);
  }
  if (inside_goal && !opening)
    s.panes[first_pane + static_cast<std::size_t>(d.integer(0, k - 1))].glass = false;
  if (centre.x() - R - 1.0 < 0.8) return false;
  s.start = {d.uniform(0.8, centre.x() - R - 1.0), centre.y() + d.uniform(-1.0, 1.0), d.uniform(0.9, 1.5)};
  const Eigen::Vector2d offset(d.uniform(-0.3, 0.3), d.uniform(-0.3, 0.3));
  const Eigen::Vector3d inside((centre + offset).x(), (centre + offset).y(),
                               d.uniform(0.9, std::min(1.6, top - 0.6)));
  const Eigen::Vector2d dir = (centre - s.start.head<2>()).normalized();
  Eigen::Vector2d far = centre + dir * (R + d.uniform(0.9, 1.3));
  far = far.cwiseMax(Eigen::Vector2d(0.7, 0.7)).cwiseMin(Eigen::Vector2d(L - 0.7, W - 0.7));
  const Eigen::Vector3d beyond(far.x(), far.y(), d.uniform(0.9, 1.5));
  const Eigen::Vector3d back(d.uniform(0.8, centre.x() - R - 0.8), d.uniform(0.8, W - 0.8),
                             d.uniform(0.9, 1.5));
  const std::vector<Eigen::Vector3d> pattern = plan == 0   ? std::vector<Eigen::Vector3d>{inside, beyond}
                                               : plan == 1 ? std::vector<Eigen::Vector3d>{beyond, inside}
                                                           : std::vector<Eigen::Vector3d>{beyond, back};
  for (int g = 0; g < c.goals; ++g) s.goals.push_back(pattern[static_cast<std::size_t>(g % 2)]);
  return true;
}

// A corridor along x walled in glass panes between posts; goals at (or past) its far end and beside it.
bool glassCorridor(Scene& s, Draw& d, const RandomSceneConfig& c) {
  const double L = c.length, W = c.width, H = c.height;
  addShell(s, L, W, H);
  const double wc = d.uniform(1.3, 1.7), yc = d.uniform(0.5 * W - 0.4, 0.5 * W + 0.4);
  const double xa = d.uniform(1.4, 2.0), xb = d.uniform(L - 2.0, L - 1.4);
  const double top = d.chance(0.6) ? H : std::min(H, d.uniform(2.0, 2.1));
  const int n = std::max(2, static_cast<int>(std::ceil((xb - xa) / 2.0)));
  const double side = 0.08;
  for (int sgn = -1; sgn <= 1; sgn += 2) {
    const double y = yc + sgn * 0.5 * wc;
    for (int i = 0; i <= n; ++i) s.boxes.push_back(post({xa + (xb - xa) * i / n, y}, side, top));
    for (int i = 0; i < n; ++i) {
      const double x0 = xa + (xb - xa) * i / n + 0.5 * side, x1 = xa + (xb - xa) * (i + 1) / n - 0.5 * side;
      addPane(s, d, c, {x0, y}, {x1, y}, 0.0, top, !d.chance(0.15));
    }
  }
  s.start = {d.uniform(0.7, xa - 0.6), yc + d.uniform(-0.2, 0.2), d.uniform(0.9, 1.5)};
  const Eigen::Vector3d end =
      d.chance(0.5)
          ? Eigen::Vector3d(d.uniform(xb - 1.0, xb - 0.6), yc + d.uniform(-0.15, 0.15), d.uniform(0.9, 1.5))
          : Eigen::Vector3d(d.uniform(xb + 0.6, L - 0.7), yc + d.uniform(-0.3, 0.3), d.uniform(0.9, 1.5));
  const int sgn = d.chance(0.5) ? 1 : -1;
  const double y_in = yc + sgn * (0.5 * wc + 0.65), y_out = sgn > 0 ? W - 0.7 : 0.7;
  if ((y_out - y_in) * sgn < 0) return false;
  const Eigen::Vector3d beside(d.uniform(xa + 0.5, xb - 0.5),
                               d.uniform(std::min(y_in, y_out), std::max(y_in, y_out)), d.uniform(0.9, 1.6));
  for (int g = 0; g < c.goals; ++g) s.goals.push_back(g % 2 == 0 ? end : beside);
  return true;
}

// Mirrors the scene in y (y → W − y): the same shape turning the other way.
void mirrorY(Scene& s, double W) {
  const auto m = [W](Eigen::Vector3d p) {
    p.y() = W - p.y();
    return p;
  };
  for (SceneBox& b : s.boxes) {
    const double y0 = W - b.max.y(), y1 = W - b.min.y();
    b.min.y() = y0;
    b.max.y() = y1;
  }
  for (ScenePane& p : s.panes)
    for (Eigen::Vector3d& q : p.corners) q = m(q);
  s.start = m(s.start);
  for (Eigen::Vector3d& g : s.goals) g = m(g);
}

// An L-shaped corridor (east along y ∈ [0, w1], then north along x ∈ [L − w2, L]) with a partition
// hidden behind the corner: opaque, or sometimes a glass pane.
bool lCorner(Scene& s, Draw& d, const RandomSceneConfig& c) {
  const double L = c.length, W = c.width, H = c.height;
  addShell(s, L, W, H);
  const double w1 = d.uniform(1.6, 2.2), w2 = d.uniform(1.6, 2.2), xi = L - w2;
  s.boxes.push_back(box({0.0, w1, 0.0}, {xi, W, H}, 0.8));  // the block inside the L
  const double yh = w1 + d.uniform(0.8, 1.4), gap = d.uniform(1.0, 1.3);
  // Attached to the block's side, the partition stands where a vehicle cutting the corner flies.
  const bool inner = d.chance(0.5);
  const double x0 = inner ? xi : xi + gap, x1 = inner ? L - gap : L;
  if (d.chance(0.3))
    addPane(s, d, c, {x0, yh}, {x1, yh}, 0.0, H, true);
  else
    s.boxes.push_back(box({x0, yh - 0.05, 0.0}, {x1, yh + 0.05, H}, 0.6));
  if (yh + 0.9 > W - 0.7) return false;
  s.start = {d.uniform(0.8, 1.6), 0.5 * w1 + d.uniform(-0.2, 0.2), d.uniform(0.9, 1.5)};
  const Eigen::Vector3d around(xi + 0.5 * w2 + d.uniform(-0.2, 0.2), d.uniform(yh + 0.9, W - 0.7),
                               d.uniform(0.9, 1.5));
  const Eigen::Vector3d back(d.uniform(0.8, xi - 1.0), 0.5 * w1 + d.uniform(-0.2, 0.2), d.uniform(0.9, 1.5));
  for (int g = 0; g < c.goals; ++g) s.goals.push_back(g % 2 == 0 ? around : back);
  if (d.chance(0.5)) mirrorY(s, W);
  return true;
}

// A tall room: a mezzanine slab over its far end, beams hanging above the flight level, and often a low
// barrier across the way that makes the vehicle climb toward them; goals under and on the mezzanine.
bool overhang(Scene& s, Draw& d, const RandomSceneConfig& c) {
  const double L = c.length, W = c.width, H = c.tall_height;
  addShell(s, L, W, H);
  const double zm = d.uniform(1.9, 2.2), xm = d.uniform(L - 3.0, L - 2.2);
  s.boxes.push_back(box({xm, 0.0, zm}, {L, W, zm + 0.2}, 0.6));
  const int columns = d.integer(0, 2);
  for (int i = 0; i < columns; ++i) {
    const double x = d.uniform(xm + 0.1, xm + 0.4), y = d.uniform(0.3, W - 0.5);
    s.boxes.push_back(box({x, y, 0.0}, {x + 0.2, y + 0.2, zm}, 0.5));
  }
  double xb = -1.0, hb = 0.0;
  if (d.chance(0.6)) {
    xb = d.uniform(2.4, xm - 1.2);
    hb = d.uniform(1.0, 1.4);
    double y0 = 0.0, y1 = W;
    if (d.chance(0.5))
      (d.chance(0.5) ? y0 : y1) = d.chance(0.5) ? d.uniform(1.0, 1.3) : W - d.uniform(1.0, 1.3);
    if (y1 - y0 < 1.0) return false;
    s.boxes.push_back(box({xb - 0.05, y0, 0.0}, {xb + 0.05, y1, hb}, 0.65));
  }
  const int beams = d.integer(1, 2);
  for (int i = 0; i < beams; ++i) {
    const double x = d.uniform(1.8, xm - 0.6), t = d.uniform(0.3, 0.5);
    double z0 = d.uniform(1.9, 2.6);
    if (xb > 0 && std::abs(x - xb) < 1.0) z0 = std::max(z0, hb + 1.0);  // a way over the barrier stays
    const double y0 = d.chance(0.5) ? 0.0 : d.uniform(0.0, 0.5 * W),
                 y1 = d.chance(0.5) ? W : d.uniform(0.5 * W, W);
    s.boxes.push_back(box({x, y0, z0}, {x + t, y1, std::min(H, z0 + d.uniform(0.25, 0.4))}, 0.5));
  }
  s.start = {d.uniform(0.8, 1.5), d.uniform(0.8, W - 0.8), d.uniform(0.9, 1.3)};
  const Eigen::Vector3d under(d.uniform(xm + 0.6, L - 0.7), d.uniform(0.8, W - 0.8),
                              d.uniform(0.8, zm - 0.55));
  const Eigen::Vector3d on_top(d.uniform(xm + 0.8, L - 0.7), d.uniform(0.8, W - 0.8),
                               d.uniform(zm + 0.7, H - 0.5));
  const Eigen::Vector3d back(d.uniform(0.8, 1.8), d.uniform(0.8, W - 0.8), d.uniform(0.9, 1.4));
  const Eigen::Vector3d second = d.chance(0.5) ? on_top : back;
  for (int g = 0; g < c.goals; ++g) s.goals.push_back(g % 2 == 0 ? under : second);
  return true;
}

// A tall room: a goal above a shelf against the north wall, seen from a start below and beside it at an
// elevation above the camera's vertical half field of view; often a duct over the start; a low goal.
bool highGoal(Scene& s, Draw& d, const RandomSceneConfig& c) {
  const double L = c.length, W = c.width, H = c.tall_height;
  addShell(s, L, W, H);
  const double sw = d.uniform(1.0, 1.8), sd = d.uniform(0.8, 1.1), hs = d.uniform(1.6, 2.3);
  const double xs = d.uniform(2.0, L - 2.0 - sw);
  s.boxes.push_back(box({xs, W - sd, 0.0}, {xs + sw, W, hs}, 0.45));
  const Eigen::Vector3d high(xs + 0.5 * sw + d.uniform(-0.2, 0.2), W - d.uniform(0.55, sd),
                             d.uniform(hs + 0.55, H - 0.5));
  s.start = {high.x() + d.uniform(-0.5, 0.5), W - sd - d.uniform(0.55, 0.9), d.uniform(0.8, 1.1)};
  // Above the field of view: the elevation of the goal from the start exceeds the half angle by 0.1 rad.
  const PinholeIntrinsics K = simulatorCameraDefaults().intrinsics;
  const double half_fov = std::atan(std::max(K.cy, K.height - 1 - K.cy) / K.fy);
  const double horizontal = (high - s.start).head<2>().norm();
  if (std::atan2(high.z() - s.start.z(), horizontal) < half_fov + 0.1) return false;
  if (d.chance(
          0.6)) {  // a duct along x just above the start, out of view until the vehicle turns or backs off
    const double z0 = s.start.z() + d.uniform(0.9, 1.1);
    s.boxes.push_back(box({0.0, s.start.y() - d.uniform(0.5, 1.0), z0},
                          {L, s.start.y() + d.uniform(0.0, 0.2), std::min(H, z0 + 0.25)}, 0.5));
  }
  Eigen::Vector3d low;
  int tries = 0;
  do {
    low = {d.uniform(0.8, L - 0.8), d.uniform(0.8, W - sd - 1.5), d.uniform(0.8, 1.4)};
  } while ((low - s.start).norm() < 2.5 && ++tries < 20);
  for (int g = 0; g < c.goals; ++g) s.goals.push_back(g % 2 == 0 ? high : low);
  return true;
}

// Clear start and goals, every goal reachable in the ground truth.
bool fair(const Scene& s, const RandomSceneConfig& c) {
  const SceneTruth truth(s);
  if (truth.nearestObstacle(s.start, c.clearance).hit()) return false;
  for (const Eigen::Vector3d& g : s.goals)
    if (truth.nearestObstacle(g, c.clearance).hit()) return false;
  const std::vector<bool> reachable = reachableGoals(s, c.clearance, c.reach_resolution);
  return std::all_of(reachable.begin(), reachable.end(), [](bool r) { return r; });
}

}  // namespace

SceneBox box(const Eigen::Vector3d& min, const Eigen::Vector3d& max, double grey) {
  SceneBox b;
  b.min = min;
  b.max = max;
  b.color = Eigen::Vector3d::Constant(grey);
  return b;
}

// Floor, ceiling and four walls around [0, L] × [0, W] × [0, H], as every family (room included) builds them.
void addShell(Scene& s, double L, double W, double H) {
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(L, W, H));
  s.boxes.push_back(box({-0.5, -0.5, -0.1}, {L + 0.5, W + 0.5, 0.0}, 0.55));
  s.boxes.push_back(box({-0.5, -0.5, H}, {L + 0.5, W + 0.5, H + 0.1}, 0.9));
  s.boxes.push_back(box({-0.2, -0.5, 0.0}, {0.0, W + 0.5, H}, 0.7));
  s.boxes.push_back(box({L, -0.5, 0.0}, {L + 0.2, W + 0.5, H}, 0.7));
  s.boxes.push_back(box({0.0, -0.2, 0.0}, {L, 0.0, H}, 0.75));
  s.boxes.push_back(box({0.0, W, 0.0}, {L, W + 0.2, H}, 0.75));
}

Scene familyScene(std::uint64_t seed, const RandomSceneConfig& c) {
  Draw d{std::mt19937_64(seed)};
  for (int attempt = 0; attempt < 200; ++attempt) {
    Scene s;
    s.name = std::string(toString(c.family)) + "_" + std::to_string(seed);
    bool ok = false;
    switch (c.family) {
      case SceneFamily::Enclosure:
        ok = enclosure(s, d, c);
        break;
      case SceneFamily::GlassCorridor:
        ok = glassCorridor(s, d, c);
        break;
      case SceneFamily::LCorner:
        ok = lCorner(s, d, c);
        break;
      case SceneFamily::Overhang:
        ok = overhang(s, d, c);
        break;
      case SceneFamily::HighGoal:
        ok = highGoal(s, d, c);
        break;
      case SceneFamily::Room:
        fail("familyScene: the room family is randomScene's own");
    }
    if (!ok) continue;
    s.validate();
    if (fair(s, c)) return s;
  }
  fail("randomScene: no fair ", toString(c.family), " scene after 200 attempts for seed ", seed,
       " (room too small for the family?)");
}

}  // namespace sim_detail

}  // namespace glassnav
