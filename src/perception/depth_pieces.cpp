#include "depth_pieces.hpp"

#include <algorithm>
#include <numeric>
#include <unordered_map>

namespace glassnav::perception_detail {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[static_cast<size_t>(x)] != x) {
      parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      x = parent[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// Unites 4-neighbours whose depths join: both invalid, or both valid within the jump threshold.
UnionFind smoothComponents(const cv::Mat& depth, double jump, double jump_rel) {
  const int w = depth.cols, h = depth.rows;
  auto joins = [&](float a, float b) {
    if (a <= 0 || b <= 0) return a <= 0 && b <= 0;
    return std::abs(a - b) < jump + jump_rel * std::min(a, b);
  };
  UnionFind uf(w * h);
  for (int v = 0; v < h; ++v) {
    const float* row = depth.ptr<float>(v);
    const float* below = v + 1 < h ? depth.ptr<float>(v + 1) : nullptr;
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      if (u + 1 < w && joins(row[u], row[u + 1])) uf.unite(i, i + 1);
      if (below && joins(row[u], below[u])) uf.unite(i, i + w);
    }
  }
  return uf;
}

// Numbers the components in raster order of their first pixel into out.labels and out.pieces.
void labelPieces(const cv::Mat& depth, UnionFind& uf, DepthPieces& out) {
  const int w = depth.cols, h = depth.rows;
  out.labels.create(h, w, CV_32SC1);
  std::vector<int> index(static_cast<size_t>(w * h), -1);
  for (int v = 0; v < h; ++v) {
    int* lab = out.labels.ptr<int>(v);
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      const int root = uf.find(v * w + u);
      int& k = index[static_cast<size_t>(root)];
      if (k < 0) {
        k = static_cast<int>(out.pieces.size());
        DepthPiece p;
        p.invalid = row[u] <= 0;
        p.box = cv::Rect(u, v, 1, 1);
        out.pieces.push_back(p);
      }
      lab[u] = k;
      DepthPiece& p = out.pieces[static_cast<size_t>(k)];
      ++p.pixels;
      p.box |= cv::Rect(u, v, 1, 1);
    }
  }
}

// Boundary pairs: each side learns whether its neighbour is nearer.
struct LinkCounter {
  DepthPieces& out;
  double jump, jump_rel, far_limit;
  std::unordered_map<std::uint64_t, size_t> link_of;

  void edge(int a, int b, float za, float zb) {
    if (a == b) return;
    if (a > b) std::swap(a, b), std::swap(za, zb);
    const std::uint64_t key = static_cast<std::uint64_t>(a) << 32 | static_cast<std::uint32_t>(b);
    auto it = link_of.find(key);
    if (it == link_of.end()) {
      it = link_of.emplace(key, out.links.size()).first;
      PieceLink l;
      l.a = a, l.b = b;
      out.links.push_back(l);
    }
    PieceLink& l = out.links[it->second];
    if (zb > 0) {
      const bool nearer = za <= 0 ? zb < far_limit : zb < za - (jump + jump_rel * zb);
      ++l.boundary_a, l.nearer_a += nearer;
      DepthPiece& pa = out.pieces[static_cast<size_t>(a)];
      ++pa.boundary, pa.nearer += nearer;
    }
    if (za > 0) {
      const bool nearer = zb <= 0 ? za < far_limit : za < zb - (jump + jump_rel * za);
      ++l.boundary_b, l.nearer_b += nearer;
      DepthPiece& pb = out.pieces[static_cast<size_t>(b)];
      ++pb.boundary, pb.nearer += nearer;
    }
  }
};

void linkPieces(const cv::Mat& depth, double jump, double jump_rel, double far_limit, DepthPieces& out) {
  const int w = depth.cols, h = depth.rows;
  LinkCounter links{out, jump, jump_rel, far_limit, {}};
  for (int v = 0; v < h; ++v) {
    const int* lab = out.labels.ptr<int>(v);
    const int* lab_below = v + 1 < h ? out.labels.ptr<int>(v + 1) : nullptr;
    const float* row = depth.ptr<float>(v);
    const float* below = v + 1 < h ? depth.ptr<float>(v + 1) : nullptr;
    for (int u = 0; u < w; ++u) {
      if (u + 1 < w) links.edge(lab[u], lab[u + 1], row[u], row[u + 1]);
      if (lab_below) links.edge(lab[u], lab_below[u], row[u], below[u]);
    }
  }
  std::sort(out.links.begin(), out.links.end(),
            [](const PieceLink& x, const PieceLink& y) { return x.a < y.a || (x.a == y.a && x.b < y.b); });
}

}  // namespace

DepthPieces splitDepth(const cv::Mat& depth, double jump, double jump_rel, double far_limit) {
  UnionFind uf = smoothComponents(depth, jump, jump_rel);
  DepthPieces out;
  labelPieces(depth, uf, out);
  linkPieces(depth, jump, jump_rel, far_limit, out);
  return out;
}

}  // namespace glassnav::perception_detail
