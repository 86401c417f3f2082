#include "glassnav/navigation/surface_obstacles.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

double distanceToSurfacePolygon(const PlaneFrame& frame, const Polygon2& polygon, const Eigen::Vector3d& p) {
  const double normal_distance = (p - frame.origin).dot(frame.normal);
  const double in_plane = distanceToPolygon(polygon, frame.to2d(p));
  return std::hypot(normal_distance, in_plane);
}

bool nearerThanSurfacePolygon(const PlaneFrame& frame, const Polygon2& polygon, const Eigen::Vector3d& p,
                              double d) {
  if (std::abs((p - frame.origin).dot(frame.normal)) >= d) return false;
  return distanceToSurfacePolygon(frame, polygon, p) < d;
}

SurfaceObstacles::SurfaceObstacles(const CollisionChecker& base, double clearance)
    : base_(base), clearance_(clearance) {
  require(std::isfinite(clearance) && clearance >= 0, "SurfaceObstacles clearance", clearance,
          "must be finite and >= 0 m");
}

void SurfaceObstacles::clear() {
  obstacles_.clear();
}

void SurfaceObstacles::add(const GlassSurface& surface) {
  if (isDegenerate(surface.polygon))
    fail("SurfaceObstacles::add: surface ", surface.id, " has a degenerate polygon (", surface.polygon.size(),
         " vertices)");
  if (!surface.frame.origin.allFinite() || !surface.frame.normal.allFinite() ||
      !surface.frame.u.allFinite() || !surface.frame.v.allFinite())
    fail("SurfaceObstacles::add: surface ", surface.id, " has a non-finite frame");
  Obstacle o;
  o.id = surface.id;
  o.frame = surface.frame;
  o.polygon = surface.polygon;
  o.centre = surface.frame.to3d(areaCentroid(surface.polygon));
  for (const auto& q : surface.polygon)
    o.radius = std::max(o.radius, (surface.frame.to3d(q) - o.centre).norm());
  obstacles_.push_back(std::move(o));
}

std::vector<int> SurfaceObstacles::ids() const {
  std::vector<int> out;
  out.reserve(obstacles_.size());
  for (const auto& o : obstacles_) out.push_back(o.id);
  return out;
}

bool SurfaceObstacles::containsId(int id) const {
  return std::any_of(obstacles_.begin(), obstacles_.end(), [id](const Obstacle& o) { return o.id == id; });
}

double SurfaceObstacles::distanceTo(const Obstacle& o, const Eigen::Vector3d& p) const {
  return distanceToSurfacePolygon(o.frame, o.polygon, p);
}

double SurfaceObstacles::surfaceDistance(const Eigen::Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& o : obstacles_) best = std::min(best, distanceTo(o, p));
  return best;
}

bool SurfaceObstacles::blockedBySurface(const Eigen::Vector3d& p) const {
  for (const auto& o : obstacles_) {
    // The bounding sphere rejects most surfaces with a few flops; A* asks millions of times.
    if ((p - o.centre).norm() > o.radius + clearance_) continue;
    if (distanceTo(o, p) < clearance_) return true;
  }
  return false;
}

void SurfaceObstacles::setBoundsMargin(double margin) {
  require(std::isfinite(margin) && margin >= 0, "SurfaceObstacles bounds margin", margin,
          "must be finite and >= 0 m");
  bounds_margin_ = margin;
}

AxisAlignedBox SurfaceObstacles::bounds() const {
  return base_.bounds().shrunk(bounds_margin_);
}

bool SurfaceObstacles::isFree(const Eigen::Vector3d& p) const {
  return !blockedBySurface(p) && base_.isFree(p);
}

bool SurfaceObstacles::isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) const {
  if (!base_.isSegmentFree(a, b, step)) return false;
  if (obstacles_.empty()) return true;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  const double margin = clearance_ + 0.5 * (b - a).norm() / n;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / n);
    for (const auto& o : obstacles_) {
      if ((p - o.centre).norm() > o.radius + margin) continue;
      if (distanceTo(o, p) < margin) return false;
    }
  }
  return true;
}

std::optional<SurfaceApproach> firstSurfaceApproach(const MinSnapTrajectory& trajectory,
                                                    const std::vector<GlassSurface>& surfaces,
                                                    double clearance, double interval, double t_begin,
                                                    bool not_closer_than_start) {
  if (!(std::isfinite(interval) && interval > 0))
    fail("firstSurfaceApproach: interval must be finite and > 0 s (got ", interval, ")");
  if (trajectory.empty() || surfaces.empty()) return std::nullopt;
  struct Candidate {
    const GlassSurface* s;
    Eigen::Vector3d centre;
    double reach;
    double clearance;
  };
  const Eigen::Vector3d start = trajectory.position(std::max(0.0, t_begin));
  std::vector<Candidate> candidates;
  for (const GlassSurface& s : surfaces) {
    if (isDegenerate(s.polygon)) continue;
    const Eigen::Vector3d c = s.frame.to3d(areaCentroid(s.polygon));
    double r = 0.0;
    for (const auto& q : s.polygon) r = std::max(r, (s.frame.to3d(q) - c).norm());
    double own = clearance;
    if (not_closer_than_start)
      own = std::min(own, distanceToSurfacePolygon(s.frame, s.polygon, start) - 1e-3);
    candidates.push_back({&s, c, r + clearance, own});
  }
  const double end = trajectory.duration();
  for (double t = std::max(0.0, t_begin);; t += interval) {
    const double ts = std::min(t, end);
    const Eigen::Vector3d p = trajectory.position(ts);
    for (const Candidate& c : candidates) {
      if ((p - c.centre).norm() > c.reach) continue;
      if (!nearerThanSurfacePolygon(c.s->frame, c.s->polygon, p, c.clearance)) continue;
      return SurfaceApproach{c.s->id, ts, distanceToSurfacePolygon(c.s->frame, c.s->polygon, p)};
    }
    if (ts >= end) return std::nullopt;
  }
}

}  // namespace glassnav
