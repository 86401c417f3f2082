#pragma once
/// @file
/// Planes and 2D frames on them: the ProjectToPlane step of alg:window_detection.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace glassnav {

/// Plane n·x + d = 0 with unit normal n [-] and offset d [m].
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit normal [-]
  double offset = 0.0;                                ///< d in n·x + d = 0 [m]

  /// Plane through `point` with normal `normal` (normalised here; must be non-zero).
  static Plane fromPointNormal(const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

  /// Signed distance of `p` from the plane, positive on the side the normal points to [m].
  double signedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }

  /// Orthogonal projection of `p` onto the plane [m].
  Eigen::Vector3d project(const Eigen::Vector3d& p) const { return p - signedDistance(p) * normal; }

  /// The same plane with the normal reversed.
  Plane flipped() const { return Plane{-normal, -offset}; }
};

/// Unsigned angle between two directions, in [0, π/2] [rad]: glass normals are compared without sign.
double unsignedAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// An orthonormal 2D basis (u, v) on a plane with an origin on it, so that points on the plane map to
/// 2D coordinates and back. (u, v, normal) is right-handed, so polygons keep their orientation.
struct PlaneFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();   ///< a point on the plane [m]
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();       ///< first in-plane axis [-]
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();       ///< second in-plane axis [-]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< plane normal, u × v [-]

  /// Frame on `plane` whose origin is the projection of `origin_hint`. The u axis is chosen horizontal
  /// (normal × z) where the plane is not horizontal, so frames of similar planes are similar.
  static PlaneFrame fromPlane(const Plane& plane, const Eigen::Vector3d& origin_hint);

  Plane plane() const { return Plane::fromPointNormal(origin, normal); }
  /// 2D coordinates of the projection of `p` [m].
  Eigen::Vector2d to2d(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin;
    return {d.dot(u), d.dot(v)};
  }
  /// The 3D point on the plane with 2D coordinates `q` [m].
  Eigen::Vector3d to3d(const Eigen::Vector2d& q) const { return origin + q.x() * u + q.y() * v; }

  std::vector<Eigen::Vector2d> to2d(const std::vector<Eigen::Vector3d>& points) const;
  std::vector<Eigen::Vector3d> to3d(const std::vector<Eigen::Vector2d>& points) const;
};

}  // namespace glassnav

#include "glassnav/geometry/detail/plane_impl.hpp"
