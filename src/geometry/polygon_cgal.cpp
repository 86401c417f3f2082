// CGAL backend of polygon_ops.hpp: the only translation unit that includes CGAL. Exact constructions
// (Epeck) are required: Boolean set operations are not valid with inexact constructions.
#include "polygon_backend.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <iterator>

namespace glassnav::detail {

namespace {
using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using CPolygon = CGAL::Polygon_2<Kernel>;
using CPolygonWithHoles = CGAL::Polygon_with_holes_2<Kernel>;

CPolygon toCgal(const Polygon2& p) {
  CPolygon out;
  for (const auto& v : p) out.push_back(Kernel::Point_2(v.x(), v.y()));
  if (out.is_clockwise_oriented()) out.reverse_orientation();
  return out;
}

Polygon2 fromCgal(const CPolygon& p) {
  Polygon2 out;
  out.reserve(p.size());
  for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it)
    out.emplace_back(CGAL::to_double(it->x()), CGAL::to_double(it->y()));
  return out;
}
}  // namespace

const char* backendName() {
  return "CGAL";
}

std::vector<Polygon2> backendUnion(const Polygon2& a, const Polygon2& b) {
  CPolygonWithHoles joined;
  if (CGAL::join(toCgal(a), toCgal(b), joined)) return {fromCgal(joined.outer_boundary())};
  return {a, b};
}

double backendIntersectionArea(const Polygon2& a, const Polygon2& b) {
  std::vector<CPolygonWithHoles> pieces;
  CGAL::intersection(toCgal(a), toCgal(b), std::back_inserter(pieces));
  Kernel::FT total = 0;
  for (const auto& piece : pieces) {
    total += piece.outer_boundary().area();
    for (auto h = piece.holes_begin(); h != piece.holes_end(); ++h) total -= CGAL::abs(h->area());
  }
  return CGAL::to_double(total);
}

}  // namespace glassnav::detail
