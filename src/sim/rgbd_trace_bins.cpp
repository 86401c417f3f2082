// The ray tracer's per-frame part: primitives relative to the camera origin and their image footprints
// (silhouettes clipped to the near plane, projected once per frame), nearest first.
#include "rgbd_trace_bins.hpp"

#include <cmath>
#include <utility>

namespace glassnav::sim_detail {

namespace {
// Silhouette rectangle of a convex polytope given by camera-frame vertices and edges.
Footprint footprint(const std::vector<Eigen::Vector3d>& pc, const std::array<int, 2>* edges,
                    std::size_t n_edges, const PinholeIntrinsics& K) {
  Footprint f;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300, zmin = 1e300;
  const auto add = [&](const Eigen::Vector3d& p) {
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    zmin = std::min(zmin, p.z());
    f.visible = true;
  };
  for (const auto& p : pc)
    if (p.z() >= kNear) add(p);
  for (std::size_t e = 0; e < n_edges; ++e) {
    const Eigen::Vector3d& a = pc[static_cast<std::size_t>(edges[e][0])];
    const Eigen::Vector3d& b = pc[static_cast<std::size_t>(edges[e][1])];
    if ((a.z() < kNear) != (b.z() < kNear)) add(a + (kNear - a.z()) / (b.z() - a.z()) * (b - a));
  }
  if (!f.visible) return f;
  const auto clampTo = [](double x, int hi) { return static_cast<int>(std::clamp(x, -1.0, hi + 1.0)); };
  f.u0 = std::max(0, clampTo(std::floor(umin), K.width));
  f.u1 = std::min(K.width - 1, clampTo(std::ceil(umax), K.width));
  f.v0 = std::max(0, clampTo(std::floor(vmin), K.height));
  f.v1 = std::min(K.height - 1, clampTo(std::ceil(vmax), K.height));
  f.zmin = zmin;
  f.visible = f.u0 <= f.u1 && f.v0 <= f.v1;
  return f;
}

template <typename T, typename GetVerts, typename GetEdges>
std::vector<int> binItems(const std::vector<T>& items, GetVerts verts, GetEdges edges,
                          const Eigen::Matrix3d& Rt, const Eigen::Vector3d& o, const PinholeIntrinsics& K,
                          std::vector<Footprint>& fp, CameraVertices& cv) {
  fp.assign(items.size(), Footprint{});
  cv.points.clear();
  cv.begin.assign(1, 0);
  std::vector<Eigen::Vector3d> pc;
  std::vector<int> order;
  for (std::size_t i = 0; i < items.size(); ++i) {
    pc.clear();
    for (const auto& v : verts(items[i])) pc.push_back(Rt * (v - o));
    cv.points.insert(cv.points.end(), pc.begin(), pc.end());
    cv.begin.push_back(cv.points.size());
    const auto [e, n] = edges(items[i]);
    fp[i] = footprint(pc, e, n, K);
    if (fp[i].visible) order.push_back(static_cast<int>(i));
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return fp[static_cast<std::size_t>(a)].zmin < fp[static_cast<std::size_t>(b)].zmin;
  });
  return order;
}

}  // namespace

std::vector<int> binSolids(const std::vector<ConvexSolid>& solids, const Eigen::Matrix3d& Rt,
                           const Eigen::Vector3d& o, const PinholeIntrinsics& K, std::vector<Footprint>& sfp,
                           CameraVertices& cv) {
  return binItems(
      solids, [](const ConvexSolid& s) { return s.vertices; },
      [](const ConvexSolid&) { return std::make_pair(kBoxEdges, std::size_t{12}); }, Rt, o, K, sfp, cv);
}

// Panes are bounded by their vertex ring: edge k joins vertex k to k + 1.
std::vector<int> binPanes(const std::vector<PanePrimitive>& panes, const Eigen::Matrix3d& Rt,
                          const Eigen::Vector3d& o, const PinholeIntrinsics& K, std::vector<Footprint>& pfp,
                          CameraVertices& cv) {
  std::vector<std::vector<std::array<int, 2>>> rings(panes.size());
  for (std::size_t i = 0; i < panes.size(); ++i) {
    const int n = static_cast<int>(panes[i].vertices.size());
    for (int k = 0; k < n; ++k) rings[i].push_back({k, (k + 1) % n});
  }
  return binItems(
      panes, [](const PanePrimitive& p) { return p.vertices; },
      [&](const PanePrimitive& p) {
        const auto& r = rings[static_cast<std::size_t>(&p - panes.data())];
        return std::make_pair(r.data(), r.size());
      },
      Rt, o, K, pfp, cv);
}

std::vector<FrameSolid> frameSolids(const std::vector<ConvexSolid>& solids, const Eigen::Vector3d& o,
                                    const TraceStyle& style) {
  const Eigen::Vector3d key = style.light.normalized(), fill = style.fill_light.normalized();
  const auto shade = [&](const Eigen::Vector3d& n) {  // ambient + key + fill, Lambertian
    return 0.35 + 0.5 * std::max(0.0, n.dot(key)) + 0.15 * std::max(0.0, n.dot(fill));
  };
  std::vector<FrameSolid> fs(solids.size());
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const ConvexSolid& s = solids[i];
    fs[i].solid = &s;
    fs[i].axis_aligned = s.axis_aligned;
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d n = s.axis_aligned
                                    ? Eigen::Vector3d((k % 2 ? 1.0 : -1.0) * Eigen::Vector3d::Unit(k / 2))
                                    : s.normals[static_cast<std::size_t>(k)];
      fs[i].face_color[static_cast<std::size_t>(k)] = (s.color * shade(n)).cast<float>();
    }
    fs[i].inside_color = (s.color * shade(Eigen::Vector3d::Zero())).cast<float>();
    for (int a = 0; a < 3; ++a) fs[i].lo[a] = s.aabb.min()[a] - o[a], fs[i].hi[a] = s.aabb.max()[a] - o[a];
    for (int k = 0; k < 6; ++k)
      fs[i].dist[static_cast<std::size_t>(k)] =
          s.normals[static_cast<std::size_t>(k)].dot(o) + s.offsets[static_cast<std::size_t>(k)];
  }
  return fs;
}

std::vector<FramePane> framePanes(const std::vector<PanePrimitive>& panes, const Eigen::Vector3d& o) {
  std::vector<FramePane> fpn(panes.size());
  for (std::size_t i = 0; i < panes.size(); ++i) {
    const PanePrimitive& p = panes[i];
    fpn[i].pane = &p;
    fpn[i].dist = p.normal.dot(o) + p.offset;
    fpn[i].ou = (o - p.plane_frame.origin).dot(p.plane_frame.u);
    fpn[i].ov = (o - p.plane_frame.origin).dot(p.plane_frame.v);
  }
  return fpn;
}

}  // namespace glassnav::sim_detail
