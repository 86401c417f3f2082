// The camera's ray tracer. Acceleration: every primitive's silhouette is clipped to the near plane and
// projected once per frame; its image rectangle bins it into 16×16-pixel tiles, each tile's list sorted by
// a lower bound of the primitive's depth in that tile, so a pixel tests only the few primitives of its
// tile and stops at the first that cannot be nearer.
#include "rgbd_trace_bins.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace glassnav::sim_detail {

namespace {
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

struct PaneHit {
  int label = 0;          // nearest pane in front of the solid (index + 1), 0 none
  int behind = 0;         // the next pane behind it when the nearest is an opening (index + 1), 0 none
  int glass_crossed = 0;  // real glass panes in front of the solid
};

// The panes of a tile's np panes `pl` (nearest first) that direction d crosses before ray parameter best.
inline PaneHit panesInFront(const FramePane* fpn, const int* pl, const double* zl, int np,
                            const Eigen::Vector3d& d, double best) {
  PaneHit h;
  double pane_t = best, second_t = best;
  bool nearest_glass = false;
  int second = 0;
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
    if (t < pane_t) {
      second_t = pane_t, second = h.label;
      pane_t = t, h.label = p.pane->index + 1, nearest_glass = p.pane->glass;
    } else if (t < second_t) {
      second_t = t, second = p.pane->index + 1;
    }
  }
  // An opening hides nothing behind it: what stands there is seen (and segmented) through it.
  if (h.label != 0 && !nearest_glass) h.behind = second;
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
    auto* brow = out.behind.ptr<std::uint16_t>(v);
    auto* crow = shade ? out.rgb.ptr<cv::Vec3b>(v) : nullptr;
    const Eigen::Vector3d row_dir = R.col(2) + R.col(1) * ys[v];
    for (int u = tx * kTile; u < std::min(W, (tx + 1) * kTile); ++u) {
      const Eigen::Vector3d d = row_dir + R.col(0) * xs[u];
      const SolidHit s = nearestSolid(fs, sl, szl, ns, d);
      const PaneHit p = panesInFront(fpn, pl, pzl, np, d, s.best);
      drow[u] = s.best < inf ? static_cast<float>(s.best) : 0.0f;
      grow[u] = p.glass_crossed > 0;
      lrow[u] = static_cast<std::uint16_t>(p.label);
      brow[u] = static_cast<std::uint16_t>(p.behind);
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
  out.behind.create(H, W, CV_16UC1);
  if (style.shade)
    out.rgb.create(H, W, CV_8UC3);
  else
    out.rgb.release();

  // Bin solids and panes into tiles.
  const auto& solids = rc.solids();
  const auto& panes = rc.panes();
  std::vector<Footprint> sfp, pfp;
  CameraVertices scv, pcv;
  const auto solid_order = binSolids(solids, Rt, o, K, sfp, scv);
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
