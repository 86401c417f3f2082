#pragma once
// Definitions of plane.hpp, included at its end (header-only: glassnav::core).

#include "glassnav/geometry/plane.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

inline Plane Plane::fromPointNormal(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  const double norm = normal.norm();
  if (!(norm > 1e-12) || !std::isfinite(norm))
    fail("Plane: normal must be finite and non-zero (norm ", norm, ")");
  const Eigen::Vector3d n = normal / norm;
  return Plane{n, -n.dot(point)};
}

inline double unsignedAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double denom = a.norm() * b.norm();
  if (!(denom > 0)) return M_PI / 2;
  return std::acos(std::clamp(std::abs(a.dot(b)) / denom, 0.0, 1.0));
}

inline PlaneFrame PlaneFrame::fromPlane(const Plane& plane, const Eigen::Vector3d& origin_hint) {
  PlaneFrame f;
  f.normal = plane.normal.normalized();
  f.origin = plane.project(origin_hint);
  // A horizontal u keeps frames of near-identical planes near-identical, so their 2D polygons compare.
  Eigen::Vector3d u = f.normal.cross(Eigen::Vector3d::UnitZ());
  if (u.norm() < 1e-6) u = Eigen::Vector3d::UnitX() - f.normal.x() * f.normal;
  f.u = u.normalized();
  f.v = f.normal.cross(f.u).normalized();
  return f;
}

inline std::vector<Eigen::Vector2d> PlaneFrame::to2d(const std::vector<Eigen::Vector3d>& points) const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(to2d(p));
  return out;
}

inline std::vector<Eigen::Vector3d> PlaneFrame::to3d(const std::vector<Eigen::Vector2d>& points) const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& q : points) out.push_back(to3d(q));
  return out;
}

}  // namespace glassnav
