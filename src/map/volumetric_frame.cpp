// The in-plane march of "glass fills its frame" (VolumetricMap::extendGlassToFrame, framedPolygon).
#include "glassnav/map/volumetric_map.hpp"

#include "glassnav/error.hpp"
#include "volumetric_internal.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

// The in-plane march of "glass fills its frame": outward from every edge of the surface's polygon (CCW),
// every half voxel up to `reach`, past the glass layer, to the first occupied voxel (the frame);
// `framed(q, out, d)` is called for each edge sample q whose march met the frame at distance d along out.
template <typename F>
void marchToFrame(const VolumetricMap::Impl& map, const GlassSurface& surface, double reach, double step,
                  F&& framed) {
  const Polygon2 poly = counterClockwise(surface.polygon);
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double length = (b - a).norm();
    if (length < 1e-9) continue;
    const Eigen::Vector2d out((b - a).y() / length, -(b - a).x() / length);  // CCW: right of the edge
    const int m = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int j = 0; j <= m; ++j) {
      const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(j) / m);
      for (double d = step; d <= reach + 1e-9; d += step) {
        const Eigen::Vector3d p = surface.frame.to3d(q + d * out);
        // isGlass(p), then state(p) == Occupied: `occupied` holds the occupied voxels of the tree and the
        // glass layer, so one key and two probes answer both without a search from the octree's root.
        octomap::OcTreeKey k;
        if (!p.allFinite() || !map.tree.coordToKeyChecked(toOcto(p), k)) continue;
        const std::uint64_t packed = packKey(k);
        // A glass voxel is passed over unless depth itself found it solid: the frame holding the pane's
        // edge is in the glass layer too (the detected outline reaches into it), and marching past it
        // would bridge an opening beside the pane to whatever stands across it.
        if (map.glass.contains(packed)) {
          const octomap::OcTreeNode* node = map.tree.search(k);
          if (node == nullptr || !map.tree.isNodeOccupied(node)) continue;
          framed(q, out, d);
          break;
        }
        if (map.occupied.contains(packed)) {
          framed(q, out, d);
          break;
        }
      }
    }
  }
}

}  // namespace

long VolumetricMap::extendGlassToFrame(const GlassSurface& surface, double reach) {
  require(std::isfinite(reach) && reach >= 0, "VolumetricMap::extendGlassToFrame reach", reach,
          "must be finite and >= 0 m");
  if (reach <= 0 || isDegenerate(surface.polygon)) return 0;
  const double step = 0.5 * config_.resolution;
  std::vector<Eigen::Vector3d> points;
  marchToFrame(*impl_, surface, reach, step,
               [&](const Eigen::Vector2d& q, const Eigen::Vector2d& out, double d) {
                 for (double e = step; e < d - 1e-9; e += step) {
                   const Eigen::Vector3d p = surface.frame.to3d(q + e * out);
                   if (!isGlass(p)) points.push_back(p);
                 }
               });
  return points.empty() ? 0 : insertGlassPoints(points);
}

Polygon2 VolumetricMap::framedPolygon(const GlassSurface& surface, double reach) const {
  require(std::isfinite(reach) && reach >= 0, "VolumetricMap::framedPolygon reach", reach,
          "must be finite and >= 0 m");
  if (reach <= 0 || isDegenerate(surface.polygon)) return surface.polygon;
  const Polygon2 poly = counterClockwise(surface.polygon);
  std::vector<Eigen::Vector2d> hull(poly.begin(), poly.end());
  const size_t original = hull.size();
  marchToFrame(*impl_, surface, reach, 0.5 * config_.resolution,
               [&](const Eigen::Vector2d& q, const Eigen::Vector2d& out, double d) {
                 hull.push_back(q + d * out);  // the pane reaches into its frame
               });
  if (hull.size() == original) return surface.polygon;
  return convexHull(std::move(hull));
}

}  // namespace glassnav
