// Backend-independent part of polygon_ops.hpp: input sanitising, degenerate cases, and the cheap convex
// clipping path for overlaps (detections are convex hulls, so most IoU queries never reach the backend).
#include "glassnav/geometry/polygon_ops.hpp"

#include "polygon_backend.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

bool onSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

bool segmentsIntersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                       const Eigen::Vector2d& q2) {
  const double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2);
  const double d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && onSegment(q1, q2, p1)) || (d2 == 0 && onSegment(q1, q2, p2)) ||
         (d3 == 0 && onSegment(p1, p2, q1)) || (d4 == 0 && onSegment(p1, p2, q2));
}

// O(n²) is fine: simplified glass polygons have tens of vertices.
bool isSimple(const Polygon2& p) {
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // adjacent edges share a vertex
      if (segmentsIntersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
    }
  return true;
}

// Finite, no repeated consecutive vertices, counter-clockwise; a non-simple ring becomes its convex hull
// (documented in polygon_ops.hpp), since Boolean backends require simple input.
Polygon2 sanitize(const Polygon2& in) {
  Polygon2 p;
  p.reserve(in.size());
  for (const auto& v : in)
    if (v.allFinite() && (p.empty() || (v - p.back()).norm() > 1e-12)) p.push_back(v);
  while (p.size() > 1 && (p.front() - p.back()).norm() <= 1e-12) p.pop_back();
  if (p.size() < 3) return {};
  p = isSimple(p) ? counterClockwise(std::move(p)) : convexHull(p);
  return isDegenerate(p) ? Polygon2{} : p;
}

}  // namespace

const char* polygonBackend() {
  return detail::backendName();
}

Polygon2 polygonUnion(const Polygon2& a_in, const Polygon2& b_in) {
  const Polygon2 a = sanitize(a_in), b = sanitize(b_in);
  if (a.empty()) return b;
  if (b.empty()) return a;
  const auto parts = detail::backendUnion(a, b);
  if (parts.size() == 1) return counterClockwise(parts.front());
  Polygon2 all = a;
  all.insert(all.end(), b.begin(), b.end());
  return convexHull(all);
}

double intersectionArea(const Polygon2& a_in, const Polygon2& b_in) {
  const Polygon2 a = sanitize(a_in), b = sanitize(b_in);
  if (a.empty() || b.empty()) return 0.0;
  if (isConvex(b)) return area(clipConvex(a, b));
  if (isConvex(a)) return area(clipConvex(b, a));
  return detail::backendIntersectionArea(a, b);
}

double iou(const Polygon2& a_in, const Polygon2& b_in) {
  const Polygon2 a = sanitize(a_in), b = sanitize(b_in);
  if (a.empty() || b.empty()) return 0.0;
  const double inter = intersectionArea(a, b);
  const double uni = area(a) + area(b) - inter;
  return uni > 0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

}  // namespace glassnav
