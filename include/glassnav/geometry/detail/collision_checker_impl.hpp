#pragma once
// Definitions of collision_checker.hpp, included at its end (header-only: glassnav::core).

#include "glassnav/geometry/collision_checker.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

inline bool CollisionChecker::isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            double step) const {
  if (!std::isfinite(step) || !(step > 0))
    fail("CollisionChecker::isSegmentFree: step must be > 0 m (got ", step, ")");
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int i = 0; i <= n; ++i)
    if (!isFree(a + (b - a) * (static_cast<double>(i) / n))) return false;
  return true;
}

inline BoxWorld::BoxWorld(AxisAlignedBox bounds, double radius)
    : bounds_(std::move(bounds)), radius_(radius) {
  if (!std::isfinite(radius) || radius < 0)
    fail("BoxWorld: radius must be finite and >= 0 m (got ", radius, ")");
  if (bounds_.empty()) fail("BoxWorld: bounds are empty");
}

inline void BoxWorld::addBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  if (!min.allFinite() || !max.allFinite() || !(min.array() <= max.array()).all())
    fail("BoxWorld::addBox: box must be finite with min <= max");
  boxes_.push_back({min, max});
}

inline bool BoxWorld::isFree(const Eigen::Vector3d& p) const {
  if (!bounds_.contains(p)) return false;
  for (const auto& b : boxes_) {
    const Eigen::Vector3d nearest = p.cwiseMax(b.min).cwiseMin(b.max);
    if ((p - nearest).norm() < radius_) return false;
  }
  return true;
}

}  // namespace glassnav
