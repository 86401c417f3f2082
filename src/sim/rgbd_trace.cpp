// The camera's ray tracer. Acceleration: every primitive's silhouette is clipped to the near plane and
// projected once per frame; its image rectangle bins it into 16×16-pixel tiles, each tile's list sorted by
// a lower bound of the primitive's depth in that tile, so a pixel tests only the few primitives of its
// tile and stops at the first that cannot be nearer.
#include "rgbd_trace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace glassnav::sim_detail {

namespace {
constexpr int kTile = 16;
constexpr double kNear = 1e-4;  // clip plane for binning [m]; depth validity uses min_range later
constexpr std::array<int, 2> kBoxEdges[12] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                              {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

struct Footprint {
  bool visible = false;
  double zmin = 0;
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // pixel range, inclusive
};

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

// The solids relative to camera origin o, with their faces shaded for this frame's lights.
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

struct SolidHit {
  double best;            // ray parameter of the nearest solid, inf if none
  const FrameSolid* hit;  // that solid
  int face;               // axis-aligned: 2·axis + (d[axis] < 0); general: face index; −1 inside
};

// The nearest of a tile's ns solids `sl` along direction d; zl[k] is a lower bound of solid sl[k]'s depth
// in the tile, ascending, so the loop stops at the first solid that cannot be nearer. Called once per
// pixel: the helpers below are single-use, so the compiler inlines them into the tile loop.
inline SolidHit nearestSolid(const FrameSolid* fs, const int* sl, const double* zl, int ns,
                             const Eigen::Vector3d& d) {
  const double inf = std::numeric_limits<double>::infinity();
  // Inverse direction once per pixel; a zero component becomes a huge finite one, so the slab
  // test still gives the right answer for rays parallel to a face.
  const double inv[3] = {1.0 / (d.x() != 0.0 ? d.x() : 1e-300), 1.0 / (d.y() != 0.0 ? d.y() : 1e-300),
                         1.0 / (d.z() != 0.0 ? d.z() : 1e-300)};
  double best = inf;
  const FrameSolid* hit = nullptr;
  int hit_face = -1;
  for (int k = 0; k < ns; ++k) {
    if (zl[k] >= best) break;
    const FrameSolid& f = fs[static_cast<std::size_t>(sl[k])];
    if (f.axis_aligned) {
      double tn = -inf, tf = inf;
      int axis = -1;
      for (int a = 0; a < 3; ++a) {
        const double t1 = f.lo[a] * inv[a], t2 = f.hi[a] * inv[a];
        const double near_t = std::min(t1, t2), far_t = std::max(t1, t2);
        if (near_t > tn) tn = near_t, axis = a;
        tf = std::min(tf, far_t);
      }
      if (tn > tf || tf <= 0) continue;
      const double t = std::max(tn, 0.0);
      if (t >= best) continue;
      best = t;
      hit = &f;
      hit_face = tn > 0 ? 2 * axis + (d[axis] < 0 ? 1 : 0) : -1;
    } else {
      // General convex solid: clip the ray against its 6 faces (dist = n·o + offset per face).
      double tn = 0.0, tf = best;
      int face = -1;
      bool miss = false;
      for (std::size_t k2 = 0; k2 < 6 && !miss; ++k2) {
        const double denom = f.solid->normals[k2].dot(d);
        const double dist = f.dist[k2];
        if (denom == 0.0) {
          miss = dist > 0;
        } else if (denom < 0) {
          const double t = -dist / denom;
          if (t > tn) tn = t, face = static_cast<int>(k2);
        } else {
          tf = std::min(tf, -dist / denom);
        }
        miss = miss || tn > tf;
      }
      if (miss || tn >= best) continue;
      best = tn;
      hit = &f;
      hit_face = face;
    }
  }
  return {best, hit, hit_face};
}

// The cone of the pixel rays of one tile: camera-frame points q with xa·q.z ≤ q.x ≤ xb·q.z and
// ya·q.z ≤ q.y ≤ yb·q.z, spanned by the rays of its outermost pixel centres (every pixel ray of the tile
// lies inside it).
struct TileCone {
  double xa, xb, ya, yb;
  TileCone(int tx, int ty, const PinholeIntrinsics& K)
      : xa((tx * kTile - K.cx) / K.fx),
        xb((std::min(K.width - 1, tx * kTile + kTile - 1) - K.cx) / K.fx),
        ya((ty * kTile - K.cy) / K.fy),
        yb((std::min(K.height - 1, ty * kTile + kTile - 1) - K.cy) / K.fy) {}
  double side(int j, const Eigen::Vector3d& q) const {  // >= 0 inside plane j [m]
    switch (j) {
      case 0:
        return q.x() - xa * q.z();
      case 1:
        return xb * q.z() - q.x();
      case 2:
        return q.y() - ya * q.z();
      default:
        return yb * q.z() - q.y();
    }
  }
  bool contains(const Eigen::Vector3d& q) const {  // with a tolerance that errs toward inside
    const double tol = 1e-9 * (1.0 + q.cwiseAbs().sum());
    for (int j = 0; j < 4; ++j)
      if (side(j, q) < -tol) return false;
    return true;
  }
};

// A lower bound of the depth at which a pixel ray of the tile can meet the solid (camera-frame vertices
// pc, edges kBoxEdges), +inf when none can. The least depth of solid ∩ cone lies at a vertex of that
// polytope: a vertex of the solid inside the cone, an edge of the solid crossing a plane of the cone, or
// an edge ray of the cone (a corner pixel's ray) entering the solid. Footprint::zmin bounds the whole
// image; this bound per tile lets a pixel skip solids hidden behind a nearer one in its tile.
double tileDepthBound(const FrameSolid* fs, int i, const Eigen::Vector3d* pc, const TileCone& cone,
                      const Eigen::Matrix3d& R) {
  const double inf = std::numeric_limits<double>::infinity();
  double z = inf;
  for (int k = 0; k < 8; ++k)
    if (cone.contains(pc[k])) z = std::min(z, pc[k].z());
  for (const auto& e : kBoxEdges) {
    const Eigen::Vector3d &a = pc[e[0]], &b = pc[e[1]];
    for (int j = 0; j < 4; ++j) {
      const double sa = cone.side(j, a), sb = cone.side(j, b);
      if ((sa < 0) == (sb < 0)) continue;
      const Eigen::Vector3d q = a + sa / (sa - sb) * (b - a);
      if (cone.contains(q)) z = std::min(z, q.z());
    }
  }
  const double no_bound = -inf;
  for (const double x : {cone.xa, cone.xb})
    for (const double y : {cone.ya, cone.yb})
      z = std::min(z, nearestSolid(fs, &i, &no_bound, 1, R * Eigen::Vector3d(x, y, 1.0)).best);
  // Slack for rounding between this and a pixel's slab test.
  return z < inf ? z - (1e-7 + 1e-9 * std::fabs(z)) : inf;
}

// False when every vertex of the pane lies outside one plane of the cone, so no pixel ray of the tile
// crosses it (a test that errs toward true).
bool paneMeetsCone(const Eigen::Vector3d* pc, std::size_t n, const TileCone& cone) {
  for (int j = 0; j < 4; ++j) {
    bool outside = true;
    for (std::size_t k = 0; k < n && outside; ++k)
      outside = cone.side(j, pc[k]) < -1e-9 * (1.0 + pc[k].cwiseAbs().sum());
    if (outside) return false;
  }
  return true;
}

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

struct PaneHit {
  int label = 0;          // nearest pane in front of the solid (index + 1), 0 none
  int glass_crossed = 0;  // real glass panes in front of the solid
};

// The panes of a tile's np panes `pl` (nearest first) that direction d crosses before ray parameter best.
inline PaneHit panesInFront(const FramePane* fpn, const int* pl, const double* zl, int np,
                            const Eigen::Vector3d& d, double best) {
  PaneHit h;
  double pane_t = best;
  for (int k = 0; k < np; ++k) {
    if (zl[k] >= best) break;
    const FramePane& p = fpn[static_cast<std::size_t>(pl[k])];
    const double denom = p.pane->normal.dot(d);
    if (denom == 0.0) continue;
    const double t = -p.dist / denom;
    if (!(t > 0 && t < best)) continue;
    const double x = p.ou + t * d.dot(p.pane->plane_frame.u);
    const double y = p.ov + t * d.dot(p.pane->plane_frame.v);
    if (!p.pane->contains2d(x, y)) continue;
    if (p.pane->glass) ++h.glass_crossed;
    if (t < pane_t) pane_t = t, h.label = p.pane->index + 1;
  }
  return h;
}

// Everything the pixels of one frame share.
struct FrameView {
  Eigen::Matrix3d R;
  const FrameSolid* fs;
  const FramePane* fpn;
  const TileBins& sbins;
  const TileBins& pbins;
  std::vector<double> xs, ys;  // normalised image coordinates per column and row
  Eigen::Vector3f background, tint;
  float keep;  // share of the colour behind a glass pane kept [-]
  bool shade;
  int W, H;
};

inline cv::Vec3b pixelColor(const FrameView& f, const SolidHit& s, int glass_crossed) {
  Eigen::Vector3f c = f.background;
  if (s.hit) {
    c = s.face >= 0 ? s.hit->face_color[static_cast<std::size_t>(s.face)] : s.hit->inside_color;
    c *= static_cast<float>(1.0 / (1.0 + 0.04 * s.best));  // faint depth cue
  }
  for (int g = 0; g < glass_crossed; ++g) c = f.keep * c + f.tint;
  const auto byte = [](float x) {
    return static_cast<std::uint8_t>(std::clamp(x * 255.0f + 0.5f, 0.0f, 255.0f));
  };
  return cv::Vec3b(byte(c.z()), byte(c.y()), byte(c.x()));
}

void traceTile(const FrameView& f, int tx, int ty, TraceOutput& out) {
  const double inf = std::numeric_limits<double>::infinity();
  // Locals, not loads through `f`: the byte stores below may alias anything as far as the compiler knows.
  const Eigen::Matrix3d R = f.R;
  const FrameSolid* const fs = f.fs;
  const FramePane* const fpn = f.fpn;
  const double* const xs = f.xs.data();
  const double* const ys = f.ys.data();
  const int W = f.W, H = f.H;
  const bool shade = f.shade;
  const auto tile = static_cast<std::size_t>(ty * f.sbins.tiles_x + tx);
  const int* sl = f.sbins.items.data() + f.sbins.start[tile];
  const double* szl = f.sbins.zmin.data() + f.sbins.start[tile];
  const int ns = f.sbins.start[tile + 1] - f.sbins.start[tile];
  const int* pl = f.pbins.items.data() + f.pbins.start[tile];
  const double* pzl = f.pbins.zmin.data() + f.pbins.start[tile];
  const int np = f.pbins.start[tile + 1] - f.pbins.start[tile];
  for (int v = ty * kTile; v < std::min(H, (ty + 1) * kTile); ++v) {
    auto* drow = out.depth.ptr<float>(v);
    auto* grow = out.glass.ptr<std::uint8_t>(v);
    auto* lrow = out.labels.ptr<std::uint16_t>(v);
    auto* crow = shade ? out.rgb.ptr<cv::Vec3b>(v) : nullptr;
    const Eigen::Vector3d row_dir = R.col(2) + R.col(1) * ys[v];
    for (int u = tx * kTile; u < std::min(W, (tx + 1) * kTile); ++u) {
      const Eigen::Vector3d d = row_dir + R.col(0) * xs[u];
      const SolidHit s = nearestSolid(fs, sl, szl, ns, d);
      const PaneHit p = panesInFront(fpn, pl, pzl, np, d, s.best);
      drow[u] = s.best < inf ? static_cast<float>(s.best) : 0.0f;
      grow[u] = p.glass_crossed > 0;
      lrow[u] = static_cast<std::uint16_t>(p.label);
      if (!crow) continue;
      crow[u] = pixelColor(f, s, p.glass_crossed);
    }
  }
}

}  // namespace

void traceScene(const SceneRaycaster& rc, const PinholeIntrinsics& K, const Eigen::Isometry3d& T,
                const TraceStyle& style, TraceOutput& out) {
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d o = T.translation();
  const int W = K.width, H = K.height;
  out.depth.create(H, W, CV_32FC1);
  out.glass.create(H, W, CV_8UC1);
  out.labels.create(H, W, CV_16UC1);
  if (style.shade)
    out.rgb.create(H, W, CV_8UC3);
  else
    out.rgb.release();

  // Bin solids and panes into tiles.
  const auto& solids = rc.solids();
  const auto& panes = rc.panes();
  std::vector<Footprint> sfp, pfp;
  CameraVertices scv, pcv;
  const auto solid_order = binItems(
      solids, [](const ConvexSolid& s) { return s.vertices; },
      [](const ConvexSolid&) { return std::make_pair(kBoxEdges, std::size_t{12}); }, Rt, o, K, sfp, scv);
  const auto pane_order = binPanes(panes, Rt, o, K, pfp, pcv);
  const std::vector<FrameSolid> fs = frameSolids(solids, o, style);
  const std::vector<FramePane> fpn = framePanes(panes, o);
  TileBins sbins, pbins;
  sbins.build(sfp, solid_order, K, [&](int i, int tx, int ty) {
    return tileDepthBound(fs.data(), i, scv.points.data() + scv.begin[static_cast<std::size_t>(i)],
                          TileCone(tx, ty, K), R);
  });
  pbins.build(pfp, pane_order, K, [&](int i, int tx, int ty) {
    const auto n = static_cast<std::size_t>(i);
    return paneMeetsCone(pcv.points.data() + pcv.begin[n], pcv.begin[n + 1] - pcv.begin[n],
                         TileCone(tx, ty, K))
               ? pfp[n].zmin
               : std::numeric_limits<double>::infinity();
  });
  FrameView view{R,
                 fs.data(),
                 fpn.data(),
                 sbins,
                 pbins,
                 std::vector<double>(static_cast<std::size_t>(W)),
                 std::vector<double>(static_cast<std::size_t>(H)),
                 style.background.cast<float>(),
                 (style.glass_tint * style.tint).cast<float>(),
                 static_cast<float>(1.0 - style.glass_tint),
                 style.shade,
                 W,
                 H};
  for (int u = 0; u < W; ++u) view.xs[static_cast<std::size_t>(u)] = (u - K.cx) / K.fx;
  for (int v = 0; v < H; ++v) view.ys[static_cast<std::size_t>(v)] = (v - K.cy) / K.fy;
  for (int ty = 0; ty < sbins.tiles_y; ++ty)
    for (int tx = 0; tx < sbins.tiles_x; ++tx) traceTile(view, tx, ty, out);
}

}  // namespace glassnav::sim_detail
