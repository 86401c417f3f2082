#pragma once
// Seeded generators shared by the geometry tests.
#include "glassnav/geometry/polygon.hpp"

#include <cmath>
#include <random>

namespace glassnav::test {

/// A random star-shaped simple polygon around `centre` with `n` vertices and radii in [r_min, r_max].
inline Polygon2 randomStarPolygon(std::mt19937_64& rng, const Eigen::Vector2d& centre, int n, double r_min,
                                  double r_max) {
  std::uniform_real_distribution<double> radius(r_min, r_max);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  Polygon2 p;
  for (int i = 0; i < n; ++i) {
    const double a = (i + 0.5 + jitter(rng)) * 2.0 * M_PI / n;
    const double r = radius(rng);
    p.emplace_back(centre.x() + r * std::cos(a), centre.y() + r * std::sin(a));
  }
  return p;
}

/// Axis-aligned rectangle, counter-clockwise.
inline Polygon2 rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

}  // namespace glassnav::test
