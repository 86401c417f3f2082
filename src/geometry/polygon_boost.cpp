// Boost.Geometry backend of polygon_ops.hpp (what the paper used; BSL-1.0 licensed).
// Boost 1.74 rescales coordinates to an integer grid in overlays, which costs ~1e-8 relative area;
// without it the union keeps double precision.
#define BOOST_GEOMETRY_NO_ROBUSTNESS
#include "polygon_backend.hpp"

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/multi/geometries/multi_polygon.hpp>

namespace glassnav::detail {

namespace {
namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint, /*clockwise=*/false, /*closed=*/false>;
using BMulti = bg::model::multi_polygon<BPolygon>;

BPolygon toBoost(const Polygon2& p) {
  BPolygon out;
  for (const auto& v : p) out.outer().emplace_back(v.x(), v.y());
  bg::correct(out);
  return out;
}

Polygon2 ring(const BPolygon& p) {
  Polygon2 out;
  out.reserve(p.outer().size());
  for (const auto& v : p.outer()) out.emplace_back(v.x(), v.y());
  return out;
}
}  // namespace

const char* backendName() {
  return "Boost";
}

std::vector<Polygon2> backendUnion(const Polygon2& a, const Polygon2& b) {
  BMulti result;
  bg::union_(toBoost(a), toBoost(b), result);
  std::vector<Polygon2> out;
  for (const auto& piece : result) out.push_back(ring(piece));
  if (out.empty()) return {a, b};
  return out;
}

double backendIntersectionArea(const Polygon2& a, const Polygon2& b) {
  BMulti result;
  bg::intersection(toBoost(a), toBoost(b), result);
  return bg::area(result);
}

}  // namespace glassnav::detail
