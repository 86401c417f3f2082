#pragma once
/// @file
/// The planner's view of the world: an abstract collision check for the vehicle at a point, with the
/// bounds the search may use. glassnav::VolumetricMap implements it over OctoMap; BoxWorld is a small
/// implementation over axis-aligned boxes for tests, examples and maps without depth.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace glassnav {

/// Axis-aligned box [min, max] [m]. Default: unbounded.
struct AxisAlignedBox {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());  ///< [m]
  Eigen::Vector3d max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());   ///< [m]

  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  bool empty() const { return !(min.array() <= max.array()).all(); }
  bool bounded() const { return min.allFinite() && max.allFinite(); }
  AxisAlignedBox intersection(const AxisAlignedBox& o) const {
    return {min.cwiseMax(o.min), max.cwiseMin(o.max)};
  }
  AxisAlignedBox grown(double margin) const {
    return {min - Eigen::Vector3d::Constant(margin), max + Eigen::Vector3d::Constant(margin)};
  }
  /// Shrunk by `margin` [m] on every axis whose two bounds are finite (an unbounded axis stays
  /// unbounded); an axis thinner than twice the margin keeps its middle. margin ≤ 0: unchanged.
  AxisAlignedBox shrunk(double margin) const {
    AxisAlignedBox b = *this;
    if (margin <= 0) return b;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(b.min[a]) || !std::isfinite(b.max[a])) continue;
      const double m = std::min(margin, 0.5 * (b.max[a] - b.min[a]));
      b.min[a] += m;
      b.max[a] -= m;
    }
    return b;
  }
  /// Slab test: the smallest t in [0, t_max] with origin + t·direction inside the box (0 when the ray
  /// starts inside), or nullopt when the ray misses it there. Zero direction components are allowed.
  std::optional<double> rayEntry(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                 double t_max = std::numeric_limits<double>::infinity()) const {
    double t0 = 0.0, t1 = t_max;
    for (int a = 0; a < 3; ++a) {
      if (direction[a] == 0.0) {
        if (origin[a] < min[a] || origin[a] > max[a]) return std::nullopt;
        continue;
      }
      double ta = (min[a] - origin[a]) / direction[a], tb = (max[a] - origin[a]) / direction[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return std::nullopt;
    }
    return t0;
  }
};

/// Collision check for the vehicle (its safety sphere) centred at a point.
class CollisionChecker {
 public:
  virtual ~CollisionChecker() = default;
  /// True when the vehicle centred at `p` [m] collides with nothing (points outside bounds() are not free).
  virtual bool isFree(const Eigen::Vector3d& p) const = 0;
  /// The region the planner may use [m] (unbounded where the checker knows no limit).
  virtual AxisAlignedBox bounds() const = 0;
  /// True when the vehicle is free along the segment from `a` to `b` [m]. `step` [m] is the spacing of
  /// the points a sampling implementation checks: this default checks `a`, `b` and points at most `step`
  /// apart between them (not the segment between samples). An implementation that checks the segment
  /// exactly (VolumetricMap: every voxel isFree() would look at) does not sample and ignores the value.
  /// Every implementation throws glassnav::Error naming `step` unless it is finite and > 0, so that a
  /// caller's step suits any checker (wrappers such as SurfaceObstacles sample with it over their base).
  virtual bool isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) const;
};

/// Axis-aligned box obstacles for a vehicle sphere of `radius`, within `bounds`.
class BoxWorld : public CollisionChecker {
 public:
  explicit BoxWorld(AxisAlignedBox bounds, double radius = 0.25);
  /// Adds a solid box obstacle [m].
  void addBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max);
  bool isFree(const Eigen::Vector3d& p) const override;
  AxisAlignedBox bounds() const override { return bounds_; }
  double radius() const { return radius_; }

 private:
  AxisAlignedBox bounds_;
  double radius_;
  std::vector<AxisAlignedBox> boxes_;
};

}  // namespace glassnav

#include "glassnav/geometry/detail/collision_checker_impl.hpp"
