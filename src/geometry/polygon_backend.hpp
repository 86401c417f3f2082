#pragma once
// Private interface between polygon_ops_common.cpp and the one backend translation unit compiled in.
// Inputs reaching the backend are sanitised: counter-clockwise, simple, non-degenerate.

#include "glassnav/geometry/polygon.hpp"

#include <vector>

namespace glassnav::detail {

const char* backendName();
/// Outer rings of the pieces of a ∪ b (holes dropped), any orientation.
std::vector<Polygon2> backendUnion(const Polygon2& a, const Polygon2& b);
/// area(a ∩ b) [m²].
double backendIntersectionArea(const Polygon2& a, const Polygon2& b);

}  // namespace glassnav::detail
