#pragma once
// Definitions of glass_surface.hpp, included at its end (header-only: glassnav::core).

#include "glassnav/geometry/glass_surface.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

inline const char* toString(SurfaceState state) {
  switch (state) {
    case SurfaceState::Potential:
      return "potential";
    case SurfaceState::Confirmed:
      return "confirmed";
    case SurfaceState::Invalidated:
      return "invalidated";
    case SurfaceState::Unresolved:
      return "unresolved";
  }
  return "unknown";
}

inline SurfaceState surfaceStateFromString(const std::string& text) {
  for (auto s : {SurfaceState::Potential, SurfaceState::Confirmed, SurfaceState::Invalidated,
                 SurfaceState::Unresolved})
    if (text == toString(s)) return s;
  fail("unknown surface state '", text, "' (expected potential, confirmed, invalidated or unresolved)");
}

inline double GlassSurface::area() const {
  return glassnav::area(polygon);
}

inline Eigen::Vector3d GlassSurface::normalToward(const Eigen::Vector3d& viewpoint) const {
  return normal.dot(viewpoint - centroid) >= 0 ? normal : Eigen::Vector3d(-normal);
}

namespace detail {
// GlassSurface's members, in order: a field added to GlassSurface changes its size and stops the build
// here until withoutCloud() copies it too.
struct GlassSurfaceFields {
  int id;
  SurfaceState state;
  Eigen::Vector3d centroid, normal;
  PlaneFrame frame;
  Polygon2 polygon;
  std::vector<Eigen::Vector3d> cloud;
  int support_points, observations;
  double confidence;
  bool truncated;
};
static_assert(sizeof(GlassSurface) == sizeof(GlassSurfaceFields),
              "GlassSurface has a new field: copy it in GlassSurface::withoutCloud()");
}  // namespace detail

inline GlassSurface GlassSurface::withoutCloud() const {
  GlassSurface s;
  s.id = id;
  s.state = state;
  s.centroid = centroid;
  s.normal = normal;
  s.frame = frame;
  s.polygon = polygon;
  s.support_points = support_points;
  s.observations = observations;
  s.confidence = confidence;
  s.truncated = truncated;
  return s;
}

inline std::vector<Eigen::Vector3d> samplePolygonCloud(const PlaneFrame& frame, const Polygon2& polygon,
                                                       double resolution) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    fail("samplePolygonCloud: resolution must be > 0 m (got ", resolution, ")");
  std::vector<Eigen::Vector3d> cloud = frame.to3d(polygon);
  if (isDegenerate(polygon)) return cloud;
  Eigen::Vector2d lo = polygon.front(), hi = polygon.front();
  for (const auto& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Bounded so a corrupt, huge polygon cannot exhaust memory; the spacing widens instead.
  constexpr double kMaxSamples = 200000;
  double step = resolution;
  const double cells = ((hi.x() - lo.x()) / step + 1) * ((hi.y() - lo.y()) / step + 1);
  if (cells > kMaxSamples) step *= std::sqrt(cells / kMaxSamples);
  for (double x = lo.x() + 0.5 * step; x < hi.x(); x += step)
    for (double y = lo.y() + 0.5 * step; y < hi.y(); y += step)
      if (contains(polygon, {x, y})) cloud.push_back(frame.to3d(Eigen::Vector2d(x, y)));
  return cloud;
}

}  // namespace glassnav
