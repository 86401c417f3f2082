#pragma once
// Private: the per-frame part of the ray tracer (rgbd_trace_bins.cpp): every primitive relative to the
// camera, its image footprint, and the per-tile lists that the per-pixel pass (rgbd_trace.cpp) reads.

#include "rgbd_trace.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <vector>

namespace glassnav::sim_detail {

inline constexpr int kTile = 16;
inline constexpr double kNear = 1e-4;  // clip plane for binning [m]; depth validity uses min_range later
// A box's 12 edges between its 8 vertices (ConvexSolid::vertices order).
inline constexpr std::array<int, 2> kBoxEdges[12] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                                     {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

struct Footprint {
  bool visible = false;
  double zmin = 0;
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // pixel range, inclusive
};

// Camera-frame vertices of every item of one kind (solids or panes), item i at [begin[i], begin[i + 1]).
struct CameraVertices {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::size_t> begin{0};
};

struct FrameSolid {                             // a solid relative to the camera origin, for this frame
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // axis-aligned: aabb − origin [m]
  bool axis_aligned = false;
  // Shaded colour per entered face (axis-aligned: index 2·axis + (entered from above)), and inside.
  std::array<Eigen::Vector3f, 6> face_color;
  Eigen::Vector3f inside_color;
  std::array<double, 6> dist{};  // general: n·origin + offset per face [m]
  const ConvexSolid* solid = nullptr;
};

struct FramePane {
  double dist = 0, ou = 0, ov = 0;  // n·o + d; origin in the pane's 2D frame [m]
  const PanePrimitive* pane = nullptr;
};

// Compressed per-tile lists of item indices with a depth bound each, ascending per tile.
struct TileBins {
  int tiles_x = 0, tiles_y = 0;
  std::vector<int> start, items;
  std::vector<double> zmin;
  // `bound(i, tx, ty)`: item i's depth bound in tile (tx, ty), +inf to leave it out.
  template <typename Bound>
  void build(const std::vector<Footprint>& fp, const std::vector<int>& order, const PinholeIntrinsics& K,
             Bound bound) {
    tiles_x = (K.width + kTile - 1) / kTile;
    tiles_y = (K.height + kTile - 1) / kTile;
    struct Entry {
      int tile, item;
      double z;
    };
    std::vector<Entry> entries;  // in `order`, so ties keep it
    for (int i : order) {
      const Footprint& f = fp[static_cast<std::size_t>(i)];
      for (int ty = f.v0 / kTile; ty <= f.v1 / kTile; ++ty)
        for (int tx = f.u0 / kTile; tx <= f.u1 / kTile; ++tx) {
          const double z = bound(i, tx, ty);
          if (z < std::numeric_limits<double>::infinity()) entries.push_back({ty * tiles_x + tx, i, z});
        }
    }
    std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      return a.tile != b.tile ? a.tile < b.tile : a.z < b.z;
    });
    start.assign(static_cast<std::size_t>(tiles_x * tiles_y + 1), 0);
    for (const Entry& e : entries) ++start[static_cast<std::size_t>(e.tile) + 1];
    for (std::size_t t = 1; t < start.size(); ++t) start[t] += start[t - 1];
    items.resize(entries.size());
    zmin.resize(entries.size());
    for (std::size_t k = 0; k < entries.size(); ++k) items[k] = entries[k].item, zmin[k] = entries[k].z;
  }
};

/// Camera-frame vertices and footprints of the solids (boxes: 8 vertices, 12 edges) and panes (vertex
/// rings) at camera origin `o` with world-to-camera rotation `Rt`; returns the visible ones, nearest first.
std::vector<int> binSolids(const std::vector<ConvexSolid>& solids, const Eigen::Matrix3d& Rt,
                           const Eigen::Vector3d& o, const PinholeIntrinsics& K, std::vector<Footprint>& sfp,
                           CameraVertices& cv);
std::vector<int> binPanes(const std::vector<PanePrimitive>& panes, const Eigen::Matrix3d& Rt,
                          const Eigen::Vector3d& o, const PinholeIntrinsics& K, std::vector<Footprint>& pfp,
                          CameraVertices& cv);
/// The solids relative to camera origin o, with their faces shaded for this frame's lights.
std::vector<FrameSolid> frameSolids(const std::vector<ConvexSolid>& solids, const Eigen::Vector3d& o,
                                    const TraceStyle& style);
std::vector<FramePane> framePanes(const std::vector<PanePrimitive>& panes, const Eigen::Vector3d& o);

}  // namespace glassnav::sim_detail
