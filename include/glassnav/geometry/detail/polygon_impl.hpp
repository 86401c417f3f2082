#pragma once
// Definitions of polygon.hpp, included at its end (header-only: glassnav::core).

#include "glassnav/geometry/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

namespace detail {
inline double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

inline double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}
}  // namespace detail

inline Polygon2 convexHull(std::vector<Eigen::Vector2d> points) {
  points.erase(std::remove_if(points.begin(), points.end(), [](const auto& p) { return !p.allFinite(); }),
               points.end());
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  Polygon2 hull(2 * points.size());
  size_t k = 0;
  for (const auto& p : points) {  // lower chain
    while (k >= 2 && detail::cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && detail::cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

inline double signedArea(const Polygon2& polygon) {
  const size_t n = polygon.size();
  if (n < 3) return 0.0;
  double a = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto& p = polygon[i];
    const auto& q = polygon[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

inline double area(const Polygon2& polygon) {
  return std::abs(signedArea(polygon));
}

inline bool isDegenerate(const Polygon2& polygon, double eps) {
  return polygon.size() < 3 || area(polygon) <= eps;
}

inline Eigen::Vector2d areaCentroid(const Polygon2& polygon) {
  if (polygon.empty()) return Eigen::Vector2d::Zero();
  const double a = signedArea(polygon);
  // Relative to the first vertex, so far-away polygons keep their precision.
  const Eigen::Vector2d o = polygon.front();
  if (std::abs(a) <= 1e-15) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : polygon) mean += p;
    return mean / static_cast<double>(polygon.size());
  }
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = polygon[i] - o;
    const Eigen::Vector2d q = polygon[(i + 1) % n] - o;
    const double w = p.x() * q.y() - q.x() * p.y();
    c += (p + q) * w;
  }
  return o + c / (6.0 * a);
}

inline Eigen::AlignedBox2d boundingBox(const Polygon2& polygon) {
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& q : polygon) box.extend(q);
  return box;
}

inline Polygon2 counterClockwise(Polygon2 polygon) {
  if (signedArea(polygon) < 0) std::reverse(polygon.begin(), polygon.end());
  return polygon;
}

inline bool contains(const Polygon2& polygon, const Eigen::Vector2d& p) {
  if (isDegenerate(polygon)) return false;
  const size_t n = polygon.size();
  bool inside = false;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto& a = polygon[i];
    const auto& b = polygon[j];
    if (detail::segmentDistance(p, a, b) <= 1e-12) return true;
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

inline double distanceToBoundary(const Polygon2& polygon, const Eigen::Vector2d& p) {
  if (polygon.empty()) return std::numeric_limits<double>::infinity();
  if (polygon.size() == 1) return (polygon.front() - p).norm();
  double d = std::numeric_limits<double>::infinity();
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i)
    d = std::min(d, detail::segmentDistance(p, polygon[i], polygon[(i + 1) % n]));
  return d;
}

inline double distanceToPolygon(const Polygon2& polygon, const Eigen::Vector2d& p) {
  return contains(polygon, p) ? 0.0 : distanceToBoundary(polygon, p);
}

inline Polygon2 simplify(const Polygon2& polygon, double tolerance) {
  if (polygon.size() <= 3 || !(tolerance > 0)) return polygon;
  // Pass 1: merge vertices closer than the tolerance. Of the two ends of a short edge, the one nearer its
  // neighbours' chord goes: dropping the later one blindly can cut a real corner off behind a vertex that
  // lies on the edge just before it.
  Polygon2 merged = polygon;
  const auto chordDistance = [&merged](size_t i) {
    const size_t n = merged.size();
    return detail::segmentDistance(merged[i], merged[(i + n - 1) % n], merged[(i + 1) % n]);
  };
  while (merged.size() > 3) {
    const size_t n = merged.size();
    size_t shortest = 0;
    double shortest_length = tolerance;
    for (size_t i = 0; i < n; ++i) {
      const double length = (merged[(i + 1) % n] - merged[i]).norm();
      if (length < shortest_length) {
        shortest_length = length;
        shortest = i;
      }
    }
    if (shortest_length >= tolerance) break;
    const size_t next = (shortest + 1) % n;
    merged.erase(merged.begin() +
                 static_cast<long>(chordDistance(shortest) <= chordDistance(next) ? shortest : next));
  }
  // Pass 2: repeatedly drop the vertex nearest to its neighbours' chord while it is within tolerance.
  for (bool changed = true; changed && merged.size() > 3;) {
    changed = false;
    size_t best = 0;
    double best_d = tolerance;
    const size_t n = merged.size();
    for (size_t i = 0; i < n; ++i) {
      const double d = detail::segmentDistance(merged[i], merged[(i + n - 1) % n], merged[(i + 1) % n]);
      if (d < best_d) {
        best_d = d;
        best = i;
        changed = true;
      }
    }
    if (changed) merged.erase(merged.begin() + static_cast<long>(best));
  }
  return isDegenerate(merged) ? polygon : merged;
}

inline Polygon2 clipConvex(const Polygon2& subject, const Polygon2& clip) {
  if (isDegenerate(subject) || isDegenerate(clip)) return {};
  const Polygon2 c = counterClockwise(clip);
  Polygon2 out = counterClockwise(subject);
  const size_t m = c.size();
  for (size_t e = 0; e < m && !out.empty(); ++e) {
    const Eigen::Vector2d& a = c[e];
    const Eigen::Vector2d& b = c[(e + 1) % m];
    Polygon2 in;
    in.swap(out);
    const size_t n = in.size();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& p = in[i];
      const Eigen::Vector2d& q = in[(i + 1) % n];
      const double dp = detail::cross(a, b, p);
      const double dq = detail::cross(a, b, q);
      if (dp >= 0) out.push_back(p);
      if ((dp >= 0) != (dq >= 0)) out.push_back(p + (q - p) * (dp / (dp - dq)));
    }
  }
  return out.size() >= 3 ? out : Polygon2{};
}

inline bool isConvex(const Polygon2& polygon) {
  const size_t n = polygon.size();
  if (n < 3) return false;
  const double s = signedArea(polygon) >= 0 ? 1.0 : -1.0;
  for (size_t i = 0; i < n; ++i)
    if (s * detail::cross(polygon[i], polygon[(i + 1) % n], polygon[(i + 2) % n]) < -1e-12) return false;
  return true;
}

}  // namespace glassnav
