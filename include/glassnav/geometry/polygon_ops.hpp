#pragma once
/// @file
/// Set operations on simple polygons, the union of eq:union. Implemented by the glassnav::polygon
/// target with one of two backends chosen at build time (GLASSNAV_POLYGON_BACKEND):
///  - CGAL (default): exact predicates and exact constructions; GPL-3 (see docs/LICENSING.md);
///  - Boost: Boost.Geometry, as in the paper; BSL-1.0, so binaries stay permissively licensed.
/// Degenerate inputs (see polygon.hpp) never throw: their overlap is 0 and a union returns the other.

#include "glassnav/geometry/polygon.hpp"

namespace glassnav {

/// Name of the backend compiled in: "CGAL" or "Boost".
const char* polygonBackend();

/// Set-theoretic union as one simple outer ring, counter-clockwise, holes filled. When the union has
/// several pieces (disjoint inputs) the result is the convex hull of both: a conservative envelope, as
/// glass surfaces are obstacles.
Polygon2 polygonUnion(const Polygon2& a, const Polygon2& b);

/// area(a ∩ b) [m²].
double intersectionArea(const Polygon2& a, const Polygon2& b);

/// area(a ∩ b) / area(a ∪ b) in [0, 1]; 0 when either is degenerate.
double iou(const Polygon2& a, const Polygon2& b);

}  // namespace glassnav
