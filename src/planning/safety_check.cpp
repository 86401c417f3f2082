#include "glassnav/planning/safety_check.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

bool blocksTrajectory(SurfaceState state) {
  return state == SurfaceState::Potential || state == SurfaceState::Unresolved;
}

namespace {

struct Candidate {
  size_t index;
  Plane plane;
  Eigen::Vector3d centre;
  double reach;  // polygon's circumradius about `centre` plus the vehicle radius [m]
};

}  // namespace

std::optional<GlassCrossing> findFirstGlassCrossing(const MinSnapTrajectory& trajectory,
                                                    const std::vector<GlassSurface>& surfaces,
                                                    const PlanningConfig& config, double t_begin) {
  config.validate();
  if (trajectory.empty() || !std::isfinite(t_begin)) return std::nullopt;
  const double radius = config.vehicle_radius;
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const GlassSurface& s = surfaces[i];
    if (!blocksTrajectory(s.state) || s.polygon.size() < 3) continue;
    double reach = 0.0;
    const Eigen::Vector3d centre = s.frame.to3d(areaCentroid(s.polygon));
    for (const auto& v : s.polygonWorld()) reach = std::max(reach, (v - centre).norm());
    candidates.push_back({i, s.frame.plane(), centre, reach + radius});
  }
  if (candidates.empty()) return std::nullopt;

  const double dt = config.safety_sample_interval, end = trajectory.duration();
  Eigen::Vector3d p0 = trajectory.position(std::max(0.0, t_begin));
  std::optional<GlassCrossing> first;
  for (double t0 = std::max(0.0, t_begin); t0 < end && !first; t0 += dt) {
    const double t1 = std::min(end, t0 + dt);
    const Eigen::Vector3d p1 = trajectory.position(t1);
    for (const auto& c : candidates) {
      const double d0 = c.plane.signedDistance(p0), d1 = c.plane.signedDistance(p1);
      if ((d0 > 0 && d1 > 0) || (d0 < 0 && d1 < 0) || (d0 == 0 && d1 == 0)) continue;
      const double step = (p1 - p0).norm();
      if ((p0 - c.centre).norm() > c.reach + step) continue;
      // Bisection on the polynomial for the plane crossing inside [t0, t1].
      double lo = t0, hi = t1, dlo = d0;
      for (int k = 0; k < 30; ++k) {
        const double mid = 0.5 * (lo + hi);
        const double dm = c.plane.signedDistance(trajectory.position(mid));
        if ((dm > 0) == (dlo > 0) && dm != 0) {
          lo = mid;
          dlo = dm;
        } else {
          hi = mid;
        }
      }
      const double tc = 0.5 * (lo + hi);
      const Eigen::Vector3d point = c.plane.project(trajectory.position(tc));
      const GlassSurface& s = surfaces[c.index];
      if (distanceToPolygon(s.polygon, s.frame.to2d(point)) > radius) continue;
      if (!first || tc < first->time) first = GlassCrossing{s.id, c.index, tc, point};
    }
    p0 = p1;
  }
  return first;
}

}  // namespace glassnav
