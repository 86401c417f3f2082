// Planning and volumetric-map stages: minimum-snap solves with fixed durations (10, 100 and 1000 segments),
// depth-frame insertion (640×480 at 0.1 m), the sphere collision check, and a full replan (A* +
// minimum-snap + collision check + glass safety check) to a goal 15 m away behind a wall in a
// 20 × 20 × 3 m map built from synthetic depth frames rendered here.
#include "bench.hpp"

#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/navigation/committed_safety.hpp"
#include "glassnav/planning/replanner.hpp"
#include "glassnav/planning/safety_check.hpp"
#include "glassnav/planning/touch_action.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

namespace {
using namespace glassnav;

struct Box {
  Eigen::Vector3d min, max;
};

// The room: floor, ceiling, four outer walls and the wall at x = 10 between start and goal.
const std::vector<Box> kRoom{{{-0.2, -0.2, -0.2}, {20.2, 20.2, 0.0}}, {{-0.2, -0.2, 3.0}, {20.2, 20.2, 3.2}},
                             {{-0.2, -0.2, 0.0}, {0.0, 20.2, 3.0}},   {{20.0, -0.2, 0.0}, {20.2, 20.2, 3.0}},
                             {{-0.2, -0.2, 0.0}, {20.2, 0.0, 3.0}},   {{-0.2, 20.0, 0.0}, {20.2, 20.2, 3.0}},
                             {{9.9, 3.0, 0.0}, {10.1, 17.0, 3.0}}};
const Eigen::Vector3d kStart(2.5, 10.0, 1.5), kGoal(17.5, 10.0, 1.5);

Eigen::Isometry3d cameraPose(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d t = TouchActionPlanner::bodyPose(position, yaw) * TouchActionConfig::defaultBodyCamera();
  t.translation() = position;
  return t;
}

// Depth along the optical axis of the boxes, 16-bit at 1000 units per metre (0: nothing within 30 m).
std::vector<std::uint16_t> render(const PinholeIntrinsics& k, const Eigen::Isometry3d& T_world_camera) {
  std::vector<std::uint16_t> depth(static_cast<size_t>(k.width) * k.height, 0);
  const Eigen::Vector3d o = T_world_camera.translation();
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d =
          T_world_camera.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double best = 30.0;
      for (const auto& b : kRoom) {
        const auto t = AxisAlignedBox{b.min, b.max}.rayEntry(o, d, best);
        if (t && *t > 0) best = *t;
      }
      if (best < 30.0)
        depth[static_cast<size_t>(v) * k.width + u] = static_cast<std::uint16_t>(std::lround(best * 1000));
    }
  return depth;
}

struct Frame {
  Eigen::Isometry3d pose;
  std::vector<std::uint16_t> depth;
};

// A survey of the room: 8 headings at 6 places on both sides of the wall.
const std::vector<Frame>& frames() {
  static const std::vector<Frame> f = [] {
    std::vector<Frame> out;
    const PinholeIntrinsics k;
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(2.5, 10, 1.5), Eigen::Vector3d(5, 4, 1.5), Eigen::Vector3d(5, 16, 1.5),
          Eigen::Vector3d(17.5, 10, 1.5), Eigen::Vector3d(15, 4, 1.5), Eigen::Vector3d(15, 16, 1.5)})
      for (int h = 0; h < 8; ++h) {
        const auto pose = cameraPose(p, h * M_PI / 4);
        out.push_back({pose, render(k, pose)});
      }
    return out;
  }();
  return f;
}

VolumetricMapConfig roomConfig() {
  VolumetricMapConfig c;
  c.resolution = 0.1;
  c.max_range = 8.0;
  c.bounds = AxisAlignedBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20, 20, 3)};
  return c;
}

const VolumetricMap& roomMap() {
  static const std::unique_ptr<VolumetricMap> map = [] {
    auto m = std::make_unique<VolumetricMap>(roomConfig());
    const PinholeIntrinsics k;
    for (const auto& f : frames()) m->insertDepth(f.depth, 1000.0, k, f.pose);
    return m;
  }();
  return *map;
}

// `samples` solves (`quick` with --quick) of a random walk with `segments` pieces.
bench::StageResult minSnap(const bench::Options& o, int segments, int samples, int quick) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> step(-1, 1), dur(0.5, 1.5);
  std::vector<Eigen::Vector3d> w{Eigen::Vector3d::Zero()};
  std::vector<double> d;
  for (int i = 0; i < segments; ++i) {
    w.push_back(w.back() + Eigen::Vector3d(step(rng), step(rng), 0.3 * step(rng)));
    d.push_back(dur(rng));
  }
  double sink = 0;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, samples, quick),
                               [&] { sink += MinSnapTrajectory::solve(w, d).duration(); });
  std::vector<double> sorted = r.samples_us;
  std::sort(sorted.begin(), sorted.end());
  r.extra.emplace_back("segments", segments);
  r.extra.emplace_back("median_us_per_segment", sorted[sorted.size() / 2] / segments);
  r.extra.emplace_back("checksum", sink > 0 ? 1.0 : 0.0);
  return r;
}

GLASSNAV_BENCH_STAGE("planning/min_snap_10_segments",
                     [](const bench::Options& o) { return minSnap(o, 10, 2000, 100); });
GLASSNAV_BENCH_STAGE("planning/min_snap_100_segments",
                     [](const bench::Options& o) { return minSnap(o, 100, 2000, 100); });
GLASSNAV_BENCH_STAGE("planning/min_snap_1000_segments",
                     [](const bench::Options& o) { return minSnap(o, 1000, 300, 20); });

GLASSNAV_BENCH_STAGE("planning/time_allocation_10m_leg", [](const bench::Options& o) {
  bench::StageResult r;
  TrajectoryResult last;
  r.samples_us = bench::timeIt(bench::count(o, 50, 5), [&] {
    last = generateTrajectory({{0, 0, 1}, {10, 0, 1}}, {}, {}, DynamicLimits{});
  });
  r.extra.emplace_back("duration_s", last.trajectory.duration());
  r.extra.emplace_back("trapezoid_s", last.initial_duration);
  r.extra.emplace_back("nlopt_evaluations", last.evaluations);
  return r;
});

// Potential panes in the room (none on the way round), so the safety checks have work to do.
std::vector<GlassSurface> roomPanes() {
  std::vector<GlassSurface> panes;
  for (int i = 0; i < 4; ++i) {
    GlassSurface s;
    s.id = i;
    s.centroid = Eigen::Vector3d(4.0 + 3.0 * i, 1.0, 1.5);
    s.normal = Eigen::Vector3d::UnitY();
    s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(s.centroid, s.normal), s.centroid);
    s.polygon = {{-0.6, -0.5}, {0.6, -0.5}, {0.6, 0.5}, {-0.6, 0.5}};
    panes.push_back(s);
  }
  return panes;
}

GLASSNAV_BENCH_STAGE("planning/replan_wall_15m", [](const bench::Options& o) {
  const VolumetricMap& map = roomMap();
  PlanningConfig config;
  Replanner planner(map, config);
  const std::vector<GlassSurface> panes = roomPanes();
  VehicleState start;
  start.position = kStart;
  ReplanResult last;
  bool crossing = false;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 30, 3), [&] {
    last = planner.plan(start, kGoal);
    crossing = last.ok() && findFirstGlassCrossing(last.trajectory, panes, config).has_value();
  });
  r.extra.emplace_back("ok", last.ok() ? 1 : 0);
  r.extra.emplace_back("crossing", crossing ? 1 : 0);
  r.extra.emplace_back("expansions", static_cast<double>(last.expansions));
  r.extra.emplace_back("insertions", last.insertions);
  r.extra.emplace_back("waypoints", static_cast<double>(last.waypoints.size()));
  r.extra.emplace_back("nlopt_evaluations", last.evaluations);
  r.extra.emplace_back("duration_s", last.trajectory.empty() ? 0.0 : last.trajectory.duration());
  r.extra.emplace_back("length_m", last.trajectory.empty() ? 0.0 : last.trajectory.length());
  r.extra.emplace_back("map_frames", static_cast<double>(frames().size()));
  return r;
});

// The same replan, then the committed-safe rule on its result (issue 14): the backup from the commit
// horizon (0.2 s check interval + 0.1 s latency) checked against observed free space and the panes, as
// at every decision; plus the check where the trajectory is fastest, as at a collision check in flight.
GLASSNAV_BENCH_STAGE("planning/replan_with_backup_15m", [](const bench::Options& o) {
  const VolumetricMap& map = roomMap();
  PlanningConfig config;
  Replanner planner(map, config);
  const std::vector<GlassSurface> panes = roomPanes();
  CommittedSafety rule(map, config, CommittedSafetyConfig{});
  rule.markSwept(kStart);
  VehicleState start;
  start.position = kStart;
  ReplanResult last;
  BackupVerdict at_start, fastest;
  double tau_fast = 0.0;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 30, 3), [&] {
    last = planner.plan(start, kGoal);
    if (!last.ok()) return;
    findFirstGlassCrossing(last.trajectory, panes, config);
    at_start = rule.check(last.trajectory, 0.0, 0.3, panes);
  });
  if (last.ok()) {
    double v_max = 0.0;
    for (double t = 0.0; t < last.trajectory.duration(); t += 0.1)
      if (last.trajectory.velocity(t).norm() > v_max) v_max = last.trajectory.velocity(t).norm(), tau_fast = t;
    const auto check_us = bench::timeIt(bench::count(o, 30, 3), [&] {
      fastest = rule.check(last.trajectory, tau_fast, 0.3, panes);
    });
    std::vector<double> sorted(check_us.begin(), check_us.end());
    std::sort(sorted.begin(), sorted.end());
    r.extra.emplace_back("check_in_flight_median_us", sorted[sorted.size() / 2]);
  }
  r.extra.emplace_back("ok", last.ok() ? 1 : 0);
  r.extra.emplace_back("backup_safe_at_start", at_start.safe ? 1 : 0);
  r.extra.emplace_back("backup_safe_in_flight", fastest.safe ? 1 : 0);
  r.extra.emplace_back("in_flight_time_s", tau_fast);
  r.extra.emplace_back("swept_voxels", static_cast<double>(rule.sweptVoxelCount()));
  return r;
});

// Each frame of the survey once into a fresh map, as in exploration (nothing saturated yet).
bench::StageResult depthInsert(const bench::Options& o, int stride, double max_range) {
  VolumetricMapConfig c = roomConfig();
  c.pixel_stride = stride;
  c.max_range = max_range;
  VolumetricMap map(c);
  const PinholeIntrinsics k;
  const auto& f = frames();
  size_t next = 0;
  InsertStats last;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, static_cast<int>(f.size()), 6), [&] {
    last = map.insertDepth(f[next].depth, 1000.0, k, f[next].pose);
    next = (next + 1) % f.size();
  });
  r.extra.emplace_back("pixel_stride", stride);
  r.extra.emplace_back("max_range_m", max_range);
  r.extra.emplace_back("hit_voxels_last", static_cast<double>(last.hit_voxels));
  r.extra.emplace_back("free_voxels_last", static_cast<double>(last.free_voxels));
  return r;
}

GLASSNAV_BENCH_STAGE("map/depth_insert_640x480", [](const bench::Options& o) {
  return depthInsert(o, 1, VolumetricMapConfig{}.max_range);
});
GLASSNAV_BENCH_STAGE("map/depth_insert_640x480_stride2", [](const bench::Options& o) {
  return depthInsert(o, 2, VolumetricMapConfig{}.max_range);
});
GLASSNAV_BENCH_STAGE("map/depth_insert_640x480_range8m",
                     [](const bench::Options& o) { return depthInsert(o, 1, 8.0); });

// Reference for the stage above: OctoMap's own insertPointCloud with discretize = true on the same
// frames (5 m range), without the glass layer and the inflation cache.
GLASSNAV_BENCH_STAGE("map/octomap_reference_insert_640x480", [](const bench::Options& o) {
  octomap::OcTree tree(0.1);
  const PinholeIntrinsics k;
  const auto& f = frames();
  std::vector<octomap::Pointcloud> clouds(f.size());
  for (size_t i = 0; i < f.size(); ++i)
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const double z = f[i].depth[static_cast<size_t>(v) * k.width + u] / 1000.0;
        if (z <= 0) continue;
        const Eigen::Vector3d p = f[i].pose * k.backProject(u, v, z);
        clouds[i].push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      }
  size_t next = 0;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, static_cast<int>(f.size()), 6), [&] {
    const Eigen::Vector3d c = f[next].pose.translation();
    tree.insertPointCloud(
        clouds[next],
        octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())),
        VolumetricMapConfig{}.max_range, false, true);
    next = (next + 1) % f.size();
  });
  return r;
});

GLASSNAV_BENCH_STAGE("map/sphere_check_100k", [](const bench::Options& o) {
  const VolumetricMap& map = roomMap();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> x(0, 20), z(0, 3);
  std::vector<Eigen::Vector3d> pts(100000);
  for (auto& p : pts) p = Eigen::Vector3d(x(rng), x(rng), z(rng));
  long blocked = 0;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 20, 3), [&] {
    for (const auto& p : pts) blocked += !map.isFree(p);
  });
  r.extra.emplace_back("queries", 100000);
  r.extra.emplace_back("occupied_voxels", static_cast<double>(map.occupiedVoxelCount()));
  return r;
});

}  // namespace
