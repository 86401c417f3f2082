#pragma once
// Rays from one eye against a glass surface's polygon grown by a tolerance, for the per-pixel loops of
// the navigator (depth through glass, the unresolved-glass layer).
#include "glassnav/geometry/glass_surface.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace glassnav::navigation_detail {

// A surface prepared for many rays from one eye: the polygon's box grown by the tolerance rejects most
// rays before the polygon test, and the edges are binned into bands of the plane's y so that a point is
// tested against the edges near its own y only (the same edges decide, so the same answers).
struct Crosser {
  const GlassSurface& g;
  Eigen::Vector3d eye;
  double reach, tolerance;
  double offset;  // n·(origin − eye)
  Eigen::Vector2d lo, hi;
  int bands = 1;
  double per_band = 1.0;                  // bands per metre of the plane's y [1/m]
  // An edge (i, i + 1) as its two vertices, copied so that the per-pixel loops neither wrap an index
  // (an integer division) nor chase the polygon.
  struct Edge {
    Eigen::Vector2d a, b;  // polygon[i], polygon[(i + 1) % n]
  };
  std::vector<std::uint32_t> band_begin;  // edges of band b: band_edges[band_begin[b] .. band_begin[b + 1])
  std::vector<Edge> band_edges;

  Crosser(const GlassSurface& surface, const Eigen::Vector3d& e, double r, double tol)
      : g(surface),
        eye(e),
        reach(r),
        tolerance(tol),
        offset(surface.frame.normal.dot(surface.frame.origin - e)) {
    if (g.polygon.size() < 3) {  // crosses nothing
      lo = Eigen::Vector2d::Constant(1.0), hi = Eigen::Vector2d::Constant(-1.0);
      band_begin.assign(2, 0);
      return;
    }
    const Eigen::AlignedBox2d box = boundingBox(g.polygon);
    lo = box.min(), hi = box.max();
    lo.array() -= tol;
    hi.array() += tol;
    const size_t n = g.polygon.size();
    bands = static_cast<int>(std::clamp<size_t>(n / 2, 1, 64));
    per_band = 1.0 / std::max(1e-9, (hi.y() - lo.y()) / bands);
    std::vector<std::vector<std::uint32_t>> bins(static_cast<size_t>(bands));
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& a = g.polygon[i];
      const Eigen::Vector2d& b = g.polygon[(i + 1) % n];
      // Every band a point within the tolerance of the edge, or level with it, can fall in.
      const int b0 = band(std::min(a.y(), b.y()) - tol), b1 = band(std::max(a.y(), b.y()) + tol);
      for (int k = b0; k <= b1; ++k) bins[static_cast<size_t>(k)].push_back(static_cast<std::uint32_t>(i));
    }
    band_begin.reserve(bins.size() + 1);
    for (const auto& bin : bins) {
      band_begin.push_back(static_cast<std::uint32_t>(band_edges.size()));
      for (std::uint32_t i : bin) band_edges.push_back({g.polygon[i], g.polygon[(i + 1) % n]});
    }
    band_begin.push_back(static_cast<std::uint32_t>(band_edges.size()));
  }
  // Monotonic in y, so an edge's y range grown by the tolerance maps onto a run of bands.
  int band(double y) const {
    return static_cast<int>(std::clamp(std::floor((y - lo.y()) * per_band), 0.0, bands - 1.0));
  }
  // Range to the polygon (grown by the tolerance) along the unit ray `dir`, if within reach.
  std::optional<double> operator()(const Eigen::Vector3d& dir) const {
    const double along = g.frame.normal.dot(dir);
    if (std::abs(along) < 1e-9) return std::nullopt;
    const double at = offset / along;
    if (!(at > 0) || at > reach) return std::nullopt;
    const Eigen::Vector2d q = g.frame.to2d(eye + at * dir);
    if (!((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all())) return std::nullopt;
    const int k = band(q.y());
    const Edge* first = band_edges.data() + band_begin[static_cast<size_t>(k)];
    const Edge* last = band_edges.data() + band_begin[static_cast<size_t>(k) + 1];
    if (!inside(q, first, last) && !nearBoundary(q, first, last)) return std::nullopt;
    return at;
  }
  // Even-odd rule only: the boundary is nearBoundary's (polygon.hpp's contains() measures the distance
  // to every edge for it, too slow per pixel). Edges that do not span q's y never toggle it.
  bool inside(const Eigen::Vector2d& q, const Edge* first, const Edge* last) const {
    bool in = false;
    for (const Edge* e = first; e != last; ++e) {
      const Eigen::Vector2d& b = e->a;  // edge (i, i + 1) is the pair (a, b) of the plain loop
      const Eigen::Vector2d& a = e->b;
      if ((a.y() > q.y()) != (b.y() > q.y()) &&
          q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
        in = !in;
    }
    return in;
  }
  // Within the tolerance of an edge (squared distances; most edges rejected by their box).
  bool nearBoundary(const Eigen::Vector2d& q, const Edge* first, const Edge* last) const {
    const double t2 = tolerance * tolerance;
    for (const Edge* e = first; e != last; ++e) {
      const Eigen::Vector2d& a = e->a;
      const Eigen::Vector2d& b = e->b;
      if (q.x() < std::min(a.x(), b.x()) - tolerance || q.x() > std::max(a.x(), b.x()) + tolerance ||
          q.y() < std::min(a.y(), b.y()) - tolerance || q.y() > std::max(a.y(), b.y()) + tolerance)
        continue;
      const Eigen::Vector2d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double f = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      if ((a + f * ab - q).squaredNorm() <= t2) return true;
    }
    return false;
  }
};

}  // namespace glassnav::navigation_detail
