// Uses the installed package: fits a plane, builds two polygons on it and unites them.
#include <glassnav/geometry/polygon_ops.hpp>
#include <glassnav/geometry/ransac.hpp>

#include <cstdio>

int main() {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) pts.emplace_back(2.0, 0.1 * i, 0.1 * j);
  const glassnav::PlaneFit fit = glassnav::fitPlaneRansac(pts);
  if (!fit.ok()) return 1;
  const glassnav::Polygon2 a = {{0, 0}, {2, 0}, {2, 1}, {0, 1}}, b = {{1, 0}, {3, 0}, {3, 1}, {1, 1}};
  const double u = glassnav::area(glassnav::polygonUnion(a, b));
  std::printf("consumer: plane normal (%.2f %.2f %.2f), union area %.2f m^2 (%s)\n", fit.plane.normal.x(),
              fit.plane.normal.y(), fit.plane.normal.z(), u, glassnav::polygonBackend());
  return u > 2.99 && u < 3.01 ? 0 : 1;
}
