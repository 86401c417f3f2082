// Uses the installed package: fits a plane, builds two polygons on it and unites them, and fuses two
// overlapping detections in the glass surface map.
#include <glassnav/geometry/polygon_ops.hpp>
#include <glassnav/geometry/ransac.hpp>
#include <glassnav/map/glass_surface_map.hpp>

#include <cstdio>

namespace {

glassnav::GlassSurface detection(double u0) {
  glassnav::GlassSurface s;
  const Eigen::Vector3d origin(2.0, u0 + 0.5, 1.0);
  s.frame = glassnav::PlaneFrame::fromPlane(glassnav::Plane::fromPointNormal(origin, -Eigen::Vector3d::UnitX()), origin);
  s.polygon = {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
  s.centroid = s.frame.origin;
  s.normal = s.frame.normal;
  s.confidence = 0.9;
  s.cloud = glassnav::samplePolygonCloud(s.frame, s.polygon, 0.1);
  return s;
}

}  // namespace

int main() {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) pts.emplace_back(2.0, 0.1 * i, 0.1 * j);
  const glassnav::PlaneFit fit = glassnav::fitPlaneRansac(pts);
  if (!fit.ok()) return 1;
  const glassnav::Polygon2 a = {{0, 0}, {2, 0}, {2, 1}, {0, 1}}, b = {{1, 0}, {3, 0}, {3, 1}, {1, 1}};
  const double u = glassnav::area(glassnav::polygonUnion(a, b));
  glassnav::GlassSurfaceMap map;
  map.integrate(detection(0.0));
  map.integrate(detection(0.3));  // overlaps the first: fused into one surface
  const std::size_t surfaces = map.surfaces().size();
  std::printf("consumer: plane normal (%.2f %.2f %.2f), union area %.2f m^2 (%s), %zu surface(s) from 2 detections\n",
              fit.plane.normal.x(), fit.plane.normal.y(), fit.plane.normal.z(), u, glassnav::polygonBackend(), surfaces);
  return u > 2.99 && u < 3.01 && surfaces == 1 ? 0 : 1;
}
