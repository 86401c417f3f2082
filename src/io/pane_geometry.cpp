// Geometry of scene panes: plane, convex polygon, centroid and the opaque frame band around it.
#include "glassnav/error.hpp"
#include "glassnav/io/scene.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace glassnav {

namespace {
double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

std::string metres(double v) {
  std::ostringstream os;
  os << std::setprecision(2) << v;
  return os.str();
}

// Right-angled 4-gon: its band tiles into 4 rectangles, which stay axis-aligned boxes for axis-aligned
// panes (the ray caster's fast path), rather than 4 mitred trapezoids.
bool isRectangle(const Polygon2& p) {
  if (p.size() != 4) return false;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d a = (p[(i + 1) % 4] - p[i]).normalized();
    const Eigen::Vector2d b = (p[(i + 2) % 4] - p[(i + 1) % 4]).normalized();
    if (std::abs(a.dot(b)) > 1e-9) return false;
  }
  return true;
}

// Outline of the polygon offset outward by w (mitred corners); the polygon is counter-clockwise.
Polygon2 offsetOutward(const Polygon2& p, double w) {
  const std::size_t n = p.size();
  Polygon2 out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e0 = (p[i] - p[(i + n - 1) % n]).normalized();
    const Eigen::Vector2d e1 = (p[(i + 1) % n] - p[i]).normalized();
    const Eigen::Vector2d n0(e0.y(), -e0.x());  // outward normal of a CCW edge
    const Eigen::Vector2d n1(e1.y(), -e1.x());
    out[i] = p[i] + w * (n0 + n1) / (1.0 + n0.dot(n1));
  }
  return out;
}
}  // namespace

PaneGeometry paneGeometry(const ScenePane& pane) {
  const auto& c = pane.corners;
  const std::size_t n = c.size();
  if (n < 3) fail("corners: need at least 3 corners (got ", n, ")");
  for (std::size_t i = 0; i < n; ++i)
    if (!c[i].allFinite()) fail("corners[", i, "]: must be finite");
  if (!std::isfinite(pane.frame) || pane.frame < 0)
    fail("frame: must be finite and >= 0 m (got ", pane.frame, ")");
  if (!std::isfinite(pane.confidence) || pane.confidence < 0 || pane.confidence > 1)
    fail("confidence: must be in [0, 1] (got ", pane.confidence, ")");
  for (std::size_t i = 0; i < n; ++i)
    if ((c[i] - c[(i + 1) % n]).norm() < 1e-6) fail("corners[", (i + 1) % n, "]: repeats corners[", i, "]");

  // Newell's normal: robust for any planar polygon, its sign follows the corner order.
  Eigen::Vector3d newell = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = c[i];
    const Eigen::Vector3d& q = c[(i + 1) % n];
    newell += Eigen::Vector3d((p.y() - q.y()) * (p.z() + q.z()), (p.z() - q.z()) * (p.x() + q.x()),
                              (p.x() - q.x()) * (p.y() + q.y()));
    mean += p;
  }
  mean /= static_cast<double>(n);
  if (!std::isfinite(newell.norm()) || !mean.allFinite()) fail("corners: coordinates too large");
  if (!(newell.norm() > 1e-9)) fail("corners: degenerate polygon (zero area)");
  const Eigen::Vector3d normal = newell.normalized();
  double off = 0;
  for (const auto& p : c) off = std::max(off, std::abs(normal.dot(p - mean)));
  if (!(off <= kPaneCoplanarTolerance)) fail("corners: not coplanar (", metres(off), " m off)");

  PaneGeometry g;
  g.normal = normal;
  g.frame_width = pane.frame;
  PlaneFrame frame = PlaneFrame::fromPlane(Plane::fromPointNormal(mean, normal), mean);
  Polygon2 poly = frame.to2d(c);
  // Convex and simple: every turn is left (collinear allowed) and the turns add up to one full circle.
  double turning = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e0 = poly[(i + 1) % n] - poly[i];
    const Eigen::Vector2d e1 = poly[(i + 2) % n] - poly[(i + 1) % n];
    const double s = cross2(e0, e1);
    if (s < -1e-9 * e0.norm() * e1.norm())
      fail("corners: not a convex polygon in order (turns back at corners[", (i + 1) % n, "])");
    turning += std::atan2(s, e0.dot(e1));
  }
  if (std::abs(turning - 2 * M_PI) > 1e-6) fail("corners: not a convex polygon in order (self-intersecting)");

  g.area = area(poly);
  g.centroid = frame.to3d(areaCentroid(poly));
  g.plane_frame = PlaneFrame::fromPlane(Plane::fromPointNormal(g.centroid, normal), g.centroid);
  g.polygon = g.plane_frame.to2d(c);
  g.frame_outline = pane.frame > 0 ? offsetOutward(g.polygon, pane.frame) : g.polygon;
  return g;
}

std::vector<std::array<Eigen::Vector3d, 4>> PaneGeometry::frameQuads() const {
  std::vector<std::array<Eigen::Vector3d, 4>> quads;
  if (!(frame_width > 0)) return quads;
  const auto to3 = [this](const Eigen::Vector2d& q) { return plane_frame.to3d(q); };
  const std::size_t n = polygon.size();
  if (isRectangle(polygon)) {
    const Eigen::Vector2d o = polygon[0];
    const Eigen::Vector2d e = (polygon[1] - polygon[0]).normalized();
    const Eigen::Vector2d f(-e.y(), e.x());  // CCW: the rectangle lies to the left of edge 0
    const double len = (polygon[1] - polygon[0]).norm();
    const double hgt = (polygon[3] - polygon[0]).norm();
    const double w = frame_width;
    const auto rect = [&](double x0, double y0, double x1, double y1) {
      return std::array<Eigen::Vector3d, 4>{to3(o + x0 * e + y0 * f), to3(o + x1 * e + y0 * f),
                                            to3(o + x1 * e + y1 * f), to3(o + x0 * e + y1 * f)};
    };
    quads.push_back(rect(-w, -w, len + w, 0));         // along edge 0, full outer width
    quads.push_back(rect(len, 0, len + w, hgt));       // along edge 1
    quads.push_back(rect(-w, hgt, len + w, hgt + w));  // along edge 2, full outer width
    quads.push_back(rect(-w, 0, 0, hgt));              // along edge 3
    return quads;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    quads.push_back({to3(polygon[i]), to3(polygon[j]), to3(frame_outline[j]), to3(frame_outline[i])});
  }
  return quads;
}

}  // namespace glassnav
