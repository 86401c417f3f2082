#pragma once
/// @file
/// Simple 2D polygons in a plane frame: ConvexHull of alg:window_detection, area, area centroid,
/// containment, simplification and convex clipping. Eigen only; Boolean operations on general
/// polygons (eq:union) live behind polygon_ops.hpp in the glassnav::polygon target.
///
/// Conventions: a polygon is a vertex ring without a repeated closing vertex, counter-clockwise for
/// positive area. A polygon with fewer than 3 distinct vertices or zero area is *degenerate*: its area
/// is 0, it contains no point, and every overlap measure with it is 0.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace glassnav {

using Polygon2 = std::vector<Eigen::Vector2d>;

/// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped. Fewer than 3
/// non-collinear points give the degenerate hull of the distinct extreme points (size ≤ 2).
Polygon2 convexHull(std::vector<Eigen::Vector2d> points);

/// Shoelace signed area, positive for counter-clockwise [m²].
double signedArea(const Polygon2& polygon);
/// |signedArea| [m²].
double area(const Polygon2& polygon);
/// True when the polygon has fewer than 3 vertices or |area| ≤ eps [m²].
bool isDegenerate(const Polygon2& polygon, double eps = 1e-12);

/// Area centroid [m]. For a degenerate polygon: the mean of its vertices (finite, documented); an
/// empty polygon gives (0, 0).
Eigen::Vector2d areaCentroid(const Polygon2& polygon);

/// Axis-aligned box of the vertices; empty (isEmpty()) for a polygon without vertices [m].
Eigen::AlignedBox2d boundingBox(const Polygon2& polygon);

/// Reverses clockwise rings so that the area is positive.
Polygon2 counterClockwise(Polygon2 polygon);

/// Point in polygon (even-odd rule); points on the boundary count as inside. Degenerate: false.
bool contains(const Polygon2& polygon, const Eigen::Vector2d& p);

/// Distance from `p` to the polygon's boundary [m].
double distanceToBoundary(const Polygon2& polygon, const Eigen::Vector2d& p);

/// 0 inside the polygon, else the distance to its boundary [m].
double distanceToPolygon(const Polygon2& polygon, const Eigen::Vector2d& p);

/// Drops vertices closer than `tolerance` to the previous kept one, and vertices whose distance from the
/// chord of their neighbours is below `tolerance` (nearly collinear) [m]. Keeps at least 3 vertices of a
/// non-degenerate polygon, so repeated unions keep vertex counts bounded.
Polygon2 simplify(const Polygon2& polygon, double tolerance);

/// Part of `subject` (any simple polygon) inside the convex polygon `clip` (Sutherland–Hodgman). The
/// result can contain zero-width slivers where the subject is not convex, but its area is exact.
Polygon2 clipConvex(const Polygon2& subject, const Polygon2& clip);

/// True when the counter-clockwise polygon is convex (collinear vertices allowed).
bool isConvex(const Polygon2& polygon);

}  // namespace glassnav

#include "glassnav/geometry/detail/polygon_impl.hpp"
