#pragma once
// Seeded generators and small worlds shared by the planning tests.
#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/planning/collision_checker.hpp"
#include "glassnav/planning/min_snap.hpp"

#include <algorithm>
#include <random>
#include <vector>

namespace glassnav::test {

struct SnapProblem {
  std::vector<Eigen::Vector3d> waypoints;
  std::vector<double> durations;
  EndpointDerivatives start, end;
};

/// Random waypoints in a 10 m cube, durations in [0.5, 2] s, small random end derivatives.
inline SnapProblem randomProblem(std::mt19937_64& rng, int segments) {
  std::uniform_real_distribution<double> pos(-5, 5), dur(0.5, 2.0), der(-0.5, 0.5);
  SnapProblem p;
  for (int i = 0; i <= segments; ++i) p.waypoints.emplace_back(pos(rng), pos(rng), pos(rng));
  for (int i = 0; i < segments; ++i) p.durations.push_back(dur(rng));
  p.start.velocity = Eigen::Vector3d(der(rng), der(rng), der(rng));
  p.start.acceleration = Eigen::Vector3d(der(rng), der(rng), der(rng));
  p.end.velocity = Eigen::Vector3d(der(rng), der(rng), der(rng));
  p.end.acceleration = Eigen::Vector3d(der(rng), der(rng), der(rng));
  return p;
}

/// A vertical pane in the plane x = x0 spanning y ∈ [y0, y1], z ∈ [z0, z1], normal +x.
inline GlassSurface verticalPane(int id, double x0, double y0, double y1, double z0, double z1,
                                 SurfaceState state = SurfaceState::Potential) {
  GlassSurface s;
  s.id = id;
  s.state = state;
  s.centroid = Eigen::Vector3d(x0, 0.5 * (y0 + y1), 0.5 * (z0 + z1));
  s.normal = Eigen::Vector3d::UnitX();
  s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(s.centroid, s.normal), s.centroid);
  s.polygon = counterClockwise(
      s.frame.to2d(std::vector<Eigen::Vector3d>{{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}}));
  s.cloud = samplePolygonCloud(s.frame, s.polygon, 0.05);
  return s;
}

/// 20 × 20 × 3 m world with a wall across x = 10 for y ∈ [2, 18] (a way round on either side).
inline BoxWorld wallWorld(double radius = 0.25) {
  BoxWorld w({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20, 20, 3)}, radius);
  w.addBox({9.9, 2.0, 0.0}, {10.1, 18.0, 3.0});
  return w;
}

/// Largest distance from `p` to the straight segment a–b [m].
inline double distanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

}  // namespace glassnav::test
