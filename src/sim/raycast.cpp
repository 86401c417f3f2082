// Scene primitives for ray casting: box and frame solids, pane polygons.
#include "glassnav/sim/raycast.hpp"

#include "glassnav/error.hpp"

#include <cmath>

namespace glassnav {

namespace {
void finishSolid(ConvexSolid& s) {
  s.aabb.setEmpty();
  for (const auto& v : s.vertices) s.aabb.extend(v);
  s.axis_aligned = true;
  for (const auto& n : s.normals) {
    const int nonzero = (n.array().abs() > 1e-12).count();
    s.axis_aligned = s.axis_aligned && nonzero == 1;
  }
}
}  // namespace

ConvexSolid makeBoxSolid(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  ConvexSolid s;
  for (int axis = 0; axis < 3; ++axis) {
    s.normals[2 * axis] = -Eigen::Vector3d::Unit(axis);
    s.offsets[2 * axis] = min[axis];
    s.normals[2 * axis + 1] = Eigen::Vector3d::Unit(axis);
    s.offsets[2 * axis + 1] = -max[axis];
  }
  const double xs[4] = {min.x(), max.x(), max.x(), min.x()};
  const double ys[4] = {min.y(), min.y(), max.y(), max.y()};
  for (int i = 0; i < 4; ++i) {
    s.vertices[i] = Eigen::Vector3d(xs[i], ys[i], min.z());
    s.vertices[i + 4] = Eigen::Vector3d(xs[i], ys[i], max.z());
  }
  finishSolid(s);
  return s;
}

ConvexSolid makeQuadPrism(const std::array<Eigen::Vector3d, 4>& quad, const Eigen::Vector3d& normal,
                          double half_depth) {
  const Eigen::Vector3d n = normal.normalized();
  ConvexSolid s;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    s.vertices[i] = quad[i] - half_depth * n;
    s.vertices[i + 4] = quad[i] + half_depth * n;
    center += quad[i] / 4.0;
  }
  s.normals[0] = n;
  s.offsets[0] = -n.dot(quad[0]) - half_depth;
  s.normals[1] = -n;
  s.offsets[1] = n.dot(quad[0]) - half_depth;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& a = quad[i];
    const Eigen::Vector3d& b = quad[(i + 1) % 4];
    Eigen::Vector3d side = (b - a).cross(n);
    if (!(side.norm() > 1e-12)) fail("makeQuadPrism: quad has a zero-length edge");
    side.normalize();
    if (side.dot(center - a) > 0) side = -side;  // outward, whatever the quad's winding
    // Snap near-axis normals so that prisms of axis-aligned panes take the slab fast path.
    for (int k = 0; k < 3; ++k)
      if (std::abs(side[k]) < 1e-12) side[k] = 0;
    s.normals[2 + i] = side.normalized();
    s.offsets[2 + i] = -s.normals[2 + i].dot(a);
  }
  for (int k = 0; k < 3; ++k)
    if (std::abs(s.normals[0][k]) < 1e-12) s.normals[0][k] = 0, s.normals[1][k] = 0;
  finishSolid(s);
  return s;
}

SceneRaycaster::SceneRaycaster(const Scene& scene) {
  scene.validate();
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    ConvexSolid s = makeBoxSolid(scene.boxes[i].min, scene.boxes[i].max);
    s.kind = SurfaceKind::Box;
    s.index = static_cast<int>(i);
    s.color = scene.boxes[i].color;
    solids_.push_back(s);
  }
  const auto geometries = scene.paneGeometries();
  for (std::size_t i = 0; i < geometries.size(); ++i) {
    const PaneGeometry& g = geometries[i];
    for (const auto& quad : g.frameQuads()) {
      ConvexSolid s = makeQuadPrism(quad, g.normal, kPaneFrameDepth / 2);
      s.kind = SurfaceKind::Frame;
      s.index = static_cast<int>(i);
      s.color = Eigen::Vector3d(0.32, 0.33, 0.36);  // anodised aluminium
      solids_.push_back(s);
    }
    PanePrimitive p;
    p.normal = g.normal;
    p.offset = -g.normal.dot(g.centroid);
    p.plane_frame = g.plane_frame;
    const std::size_t n = g.polygon.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d a = g.polygon[k];
      const Eigen::Vector2d e = (g.polygon[(k + 1) % n] - a).normalized();
      const Eigen::Vector2d inward(-e.y(), e.x());  // left of a CCW edge
      p.edges.emplace_back(inward.x(), inward.y(), -inward.dot(a));
    }
    p.vertices = g.cornersWorld();
    p.aabb.setEmpty();
    for (const auto& v : p.vertices) p.aabb.extend(v);
    p.glass = scene.panes[i].glass;
    p.confidence = scene.panes[i].confidence;
    p.index = static_cast<int>(i);
    panes_.push_back(std::move(p));
  }
}

OpaqueHit SceneRaycaster::castOpaque(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                     double t_min, double t_max) const {
  OpaqueHit best;
  best.t = t_max;
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    double t = 0;
    int face = -1;
    if (intersectSolid(solids_[i], origin, direction, t_min, best.t, t, face)) {
      best.t = t;
      best.kind = solids_[i].kind;
      best.solid = static_cast<int>(i);
      best.face = face;
    }
  }
  if (!best.hit()) best.t = std::numeric_limits<double>::infinity();
  return best;
}

std::optional<double> SceneRaycaster::intersectPane(const PanePrimitive& pane, const Eigen::Vector3d& origin,
                                                    const Eigen::Vector3d& direction, double t_min,
                                                    double t_max) {
  const double denom = pane.normal.dot(direction);
  if (denom == 0.0) return std::nullopt;
  const double t = -(pane.normal.dot(origin) + pane.offset) / denom;
  if (!(t > t_min && t < t_max)) return std::nullopt;
  const Eigen::Vector2d q = pane.plane_frame.to2d(origin + t * direction);
  if (!pane.contains2d(q.x(), q.y())) return std::nullopt;
  return t;
}

std::optional<PaneHit> SceneRaycaster::castPane(const Eigen::Vector3d& origin,
                                                const Eigen::Vector3d& direction, double t_min,
                                                double t_max) const {
  std::optional<PaneHit> best;
  for (const auto& p : panes_) {
    const auto t = intersectPane(p, origin, direction, t_min, best ? best->t : t_max);
    if (t) best = PaneHit{*t, p.index};
  }
  return best;
}

Eigen::Vector3d SceneRaycaster::hitNormal(const OpaqueHit& hit, const Eigen::Vector3d& direction) const {
  if (!hit.hit() || hit.face < 0) return -direction.normalized();
  return solids_[static_cast<std::size_t>(hit.solid)].normals[static_cast<std::size_t>(hit.face)];
}

}  // namespace glassnav
