// Geometry stages: FitPlaneRANSAC on boundary point sets and the polygon backend's union and IoU.
#include "bench.hpp"

#include "glassnav/geometry/polygon_ops.hpp"
#include "glassnav/geometry/ransac.hpp"

#include <cmath>
#include <random>

namespace {
using namespace glassnav;

// Boundary ring of a 1.2 × 1.5 m window with 1 cm noise and 10% outliers, as a detector sees it.
std::vector<Eigen::Vector3d> boundaryPoints(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> t(0, 1), coin(0, 1), box(-1, 1);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) {
    const double s = t(rng) * 5.4;
    Eigen::Vector2d q = s < 1.2   ? Eigen::Vector2d(s, 0)
                        : s < 2.7 ? Eigen::Vector2d(1.2, s - 1.2)
                        : s < 3.9 ? Eigen::Vector2d(3.9 - s, 1.5)
                                  : Eigen::Vector2d(0, 5.4 - s);
    if (coin(rng) < 0.1)
      pts.emplace_back(3 + box(rng), q.x() + box(rng), q.y() + box(rng));
    else
      pts.emplace_back(3 + noise(rng), q.x(), q.y() + 0.5);
  }
  return pts;
}

Polygon2 regular(int n, double r, const Eigen::Vector2d& c, double phase) {
  Polygon2 p;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2 * M_PI * i / n;
    p.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return p;
}

bench::StageResult ransac(const bench::Options& o, int n) {
  const auto pts = boundaryPoints(n, o.seed);
  RansacConfig cfg;
  cfg.seed = o.seed;
  bench::StageResult r;
  double sink = 0;
  r.samples_us = bench::timeIt(bench::count(o, 200, 20), [&] { sink += fitPlaneRansac(pts, cfg).rms; });
  r.extra.emplace_back("points", n);
  return r;
}

// Two 16-gons offset by half a radius: the overlapping case the map's update step unites.
const Polygon2 kA = regular(16, 1.0, {0, 0}, 0.0);
const Polygon2 kB = regular(16, 1.0, {0.5, 0.2}, 0.1);

GLASSNAV_BENCH_STAGE("geometry/ransac_500", [](const bench::Options& o) { return ransac(o, 500); });
GLASSNAV_BENCH_STAGE("geometry/ransac_5000", [](const bench::Options& o) { return ransac(o, 5000); });
GLASSNAV_BENCH_STAGE("geometry/union_16gon", [](const bench::Options& o) {
  bench::StageResult r;
  double sink = 0;
  r.samples_us = bench::timeIt(bench::count(o, 2000, 100), [&] { sink += polygonUnion(kA, kB).size(); });
  return r;
});
GLASSNAV_BENCH_STAGE("geometry/iou_16gon", [](const bench::Options& o) {
  bench::StageResult r;
  double sink = 0;
  r.samples_us = bench::timeIt(bench::count(o, 2000, 100), [&] { sink += iou(kA, kB); });
  return r;
});
// Non-convex operands force the backend's exact intersection instead of convex clipping.
GLASSNAV_BENCH_STAGE("geometry/iou_16gon_nonconvex", [](const bench::Options& o) {
  Polygon2 a = kA, b = kB;
  a[3] *= 0.5;
  b[7] = 0.5 * b[7] + 0.5 * Eigen::Vector2d(0.5, 0.2);
  bench::StageResult r;
  double sink = 0;
  r.samples_us = bench::timeIt(bench::count(o, 2000, 100), [&] { sink += iou(a, b); });
  return r;
});
}  // namespace
