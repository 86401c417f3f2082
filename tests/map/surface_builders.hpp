#pragma once
// Builders of the surface map tests: rectangles and detections on a given plane.

#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/geometry/polygon_ops.hpp"

namespace glassnav::test {

inline Polygon2 rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

/// A detection on the plane through `point` with `normal`, outline `poly` in that plane's frame.
inline GlassSurface detection(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, const Polygon2& poly,
                              bool truncated = false, double confidence = 0.9) {
  GlassSurface s;
  PlaneFrame f = PlaneFrame::fromPlane(Plane::fromPointNormal(point, normal), point);
  const Eigen::Vector2d c = areaCentroid(poly);
  f.origin = f.to3d(c);
  for (const auto& q : poly) s.polygon.push_back(q - c);
  s.frame = f;
  s.centroid = f.origin;
  s.normal = f.normal;
  s.confidence = confidence;
  s.truncated = truncated;
  s.cloud = samplePolygonCloud(f, s.polygon, 0.1);
  return s;
}

}  // namespace glassnav::test
