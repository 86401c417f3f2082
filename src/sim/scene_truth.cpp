// Ground truth of a scene: sphere proximity, module penetration and pane crossings.
#include "glassnav/sim/scene_truth.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace glassnav {

const char* toString(TruthKind kind) {
  switch (kind) {
    case TruthKind::None:
      return "none";
    case TruthKind::Box:
      return "box";
    case TruthKind::Frame:
      return "frame";
    case TruthKind::Glass:
      return "glass";
    case TruthKind::Opening:
      return "opening";
  }
  return "none";
}

namespace {

Eigen::Vector3d closestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                 const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + s * ab;
}

// Closest point to p on the boundary edges of the polygon `corners` (closed ring).
Eigen::Vector3d closestOnRing(const Eigen::Vector3d& p, const Eigen::Vector3d* corners, std::size_t n) {
  Eigen::Vector3d best = corners[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = closestOnSegment(p, corners[i], corners[(i + 1) % n]);
    const double d = (q - p).squaredNorm();
    if (d < best_d) best_d = d, best = q;
  }
  return best;
}

// Closest point to p on the planar convex polygon `corners` (in order, any winding).
Eigen::Vector3d closestOnConvexPolygon(const Eigen::Vector3d& p, const Eigen::Vector3d* corners,
                                       std::size_t n) {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) normal += corners[i].cross(corners[(i + 1) % n]);  // Newell
  if (!(normal.norm() > 1e-15)) return closestOnRing(p, corners, n);
  normal.normalize();
  const Eigen::Vector3d projected = p - normal.dot(p - corners[0]) * normal;
  bool inside = true;
  for (std::size_t i = 0; i < n && inside; ++i) {
    const Eigen::Vector3d edge = corners[(i + 1) % n] - corners[i];
    inside = edge.cross(projected - corners[i]).dot(normal) >= 0;
  }
  return inside ? projected : closestOnRing(p, corners, n);
}

}  // namespace

Eigen::Vector3d closestPointOnSolid(const ConvexSolid& s, const Eigen::Vector3d& p) {
  if (s.axis_aligned) return p.cwiseMax(s.aabb.min()).cwiseMin(s.aabb.max());
  bool inside = true;
  for (int i = 0; i < 6 && inside; ++i) inside = s.normals[i].dot(p) + s.offsets[i] <= 0;
  if (inside) return p;
  // Outside a convex solid the closest point lies on its boundary: on the nearest of its six faces.
  const auto& v = s.vertices;
  const std::array<std::array<int, 4>, 6> faces{
      {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};
  Eigen::Vector3d best = v[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& f : faces) {
    const Eigen::Vector3d quad[4] = {v[f[0]], v[f[1]], v[f[2]], v[f[3]]};
    const Eigen::Vector3d q = closestOnConvexPolygon(p, quad, 4);
    const double d = (q - p).squaredNorm();
    if (d < best_d) best_d = d, best = q;
  }
  return best;
}

Eigen::Vector3d closestPointOnPane(const PanePrimitive& pane, const Eigen::Vector3d& p) {
  const Eigen::Vector2d q = pane.plane_frame.to2d(p);
  if (pane.contains2d(q.x(), q.y())) return p - (pane.normal.dot(p) + pane.offset) * pane.normal;
  return closestOnRing(p, pane.vertices.data(), pane.vertices.size());
}

SceneTruth::SceneTruth(const Scene& scene) : scene_(scene), raycaster_(scene) {
  for (const auto& g : scene_.paneGeometries()) pane_centroids_.push_back(g.centroid);
}

Proximity SceneTruth::nearestObstacle(const Eigen::Vector3d& p, double radius, int skip_glass) const {
  if (!p.allFinite()) fail("SceneTruth::nearestObstacle: non-finite point");
  Proximity best;
  best.distance = radius;
  for (const auto& s : raycaster_.solids()) {
    if (s.aabb.exteriorDistance(p) > best.distance) continue;
    const Eigen::Vector3d q = closestPointOnSolid(s, p);
    const double d = (q - p).norm();
    if (d <= best.distance) {
      best.distance = d;
      best.point = q;
      best.kind = s.kind == SurfaceKind::Frame ? TruthKind::Frame : TruthKind::Box;
      best.index = s.index;
    }
  }
  for (const auto& pane : raycaster_.panes()) {
    if (!pane.glass || pane.index == skip_glass || pane.aabb.exteriorDistance(p) > best.distance) continue;
    const Eigen::Vector3d q = closestPointOnPane(pane, p);
    const double d = (q - p).norm();
    if (d <= best.distance) {
      best.distance = d;
      best.point = q;
      best.kind = TruthKind::Glass;
      best.index = pane.index;
    }
  }
  if (!best.hit()) best.distance = 0.0;
  return best;
}

Penetration SceneTruth::penetration(const Eigen::Vector3d& root, const Eigen::Vector3d& tip) const {
  if (!root.allFinite() || !tip.allFinite()) fail("SceneTruth::penetration: non-finite module");
  const Eigen::Vector3d d = tip - root;
  const double length = d.norm();
  Penetration out;
  if (!(length > 0)) return out;
  double t_hit = 1.0;
  const OpaqueHit hit = raycaster_.castOpaque(root, d, 0.0, 1.0);
  if (hit.hit()) {
    t_hit = hit.t;
    const auto& s = raycaster_.solids()[static_cast<std::size_t>(hit.solid)];
    out.kind = s.kind == SurfaceKind::Frame ? TruthKind::Frame : TruthKind::Box;
    out.index = s.index;
  }
  for (const auto& pane : raycaster_.panes()) {
    if (!pane.glass) continue;
    const auto t = SceneRaycaster::intersectPane(pane, root, d, -1e-12, t_hit);
    if (t) {
      t_hit = std::max(0.0, *t);
      out.kind = TruthKind::Glass;
      out.index = pane.index;
    }
  }
  if (out.kind == TruthKind::None) return out;
  out.depth = (1.0 - t_hit) * length;
  out.point = root + t_hit * d;
  return out;
}

std::vector<int> SceneTruth::panesCrossed(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  std::vector<std::pair<double, int>> hits;
  const Eigen::Vector3d d = b - a;
  if (!(d.squaredNorm() > 0)) return {};
  for (const auto& pane : raycaster_.panes()) {
    // Half-open (0, 1]: a segment ending exactly on a pane crosses it once, not twice with its successor.
    const auto t = SceneRaycaster::intersectPane(pane, a, d, 0.0, 1.0 + 1e-12);
    if (t) hits.emplace_back(*t, pane.index);
  }
  std::sort(hits.begin(), hits.end());
  std::vector<int> out;
  for (const auto& h : hits) out.push_back(h.second);
  return out;
}

int SceneTruth::paneNear(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double max_distance,
                         double max_angle) const {
  if (!point.allFinite() || !normal.allFinite() || !(normal.norm() > 0))
    fail("SceneTruth::paneNear: non-finite point or zero normal");
  int best = -1;
  double best_distance = max_distance;
  for (const auto& pane : raycaster_.panes()) {
    const double c = std::min(1.0, std::abs(pane.normal.dot(normal.normalized())));
    if (std::acos(c) > max_angle) continue;
    const double d = (closestPointOnPane(pane, point) - point).norm();
    if (d <= best_distance) best_distance = d, best = pane.index;
  }
  return best;
}

int SceneTruth::matchPane(const Eigen::Vector3d& centroid, const Eigen::Vector3d& normal, double max_angle,
                          double max_distance) const {
  int best = -1;
  double best_distance = max_distance;
  const auto& panes = raycaster_.panes();
  for (std::size_t i = 0; i < panes.size(); ++i) {
    const double c = std::min(1.0, std::abs(panes[i].normal.dot(normal.normalized())));
    if (std::acos(c) > max_angle) continue;
    const double dist = (pane_centroids_[i] - centroid).norm();
    if (dist < best_distance) {
      best_distance = dist;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace glassnav
