// Navigation stages: the decision of one Navigator::step (standard plan + safety check + touch
// planning; Smart with its detour plans), the SurfaceObstacles check the planner calls per A* node,
// and a whole flight with a touch (perfect tracking, no camera) as simulated seconds per wall second.
#include "bench.hpp"

#include "glassnav/navigation/navigator.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"

#include <chrono>
#include <random>

namespace {
using namespace glassnav;

GlassSurface paneAtX(double x, double y0, double y1, double z0, double z1) {
  const std::vector<Eigen::Vector3d> c{{x, y0, z0}, {x, y1, z0}, {x, y1, z1}, {x, y0, z1}};
  GlassSurface s;
  s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(c[0], Eigen::Vector3d::UnitX()), c[0]);
  s.normal = s.frame.normal;
  s.polygon = counterClockwise(s.frame.to2d(c));
  s.centroid = s.frame.to3d(areaCentroid(s.polygon));
  s.cloud = samplePolygonCloud(s.frame, s.polygon, 0.1);
  s.confidence = 0.9;
  return s;
}

PinholeIntrinsics smallCamera() {
  return {50.0, 50.0, 39.5, 29.5, 80, 60};
}

// A 14 × 6 × 2.4 m hall whose wall at x = 5 has one window (a potential surface) and a door far aside.
Navigator hall(TouchPolicy policy) {
  NavigatorConfig c;
  c.policy = policy;
  c.planning.touch.target = defaultTouchTarget(policy);
  c.volumetric.bounds = {Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(13, 3, 2.4)};
  Navigator nav(smallCamera(), c);
  std::vector<Eigen::Vector3d> wall;
  for (double y = -3; y <= 3.001; y += 0.05)
    for (double z = 0; z <= 2.401; z += 0.05) {
      const bool window = std::abs(y) < 1.0 && z > 0.3 && z < 2.1;
      const bool door = y > 2.2 && z < 2.0;
      if (!window && !door) wall.push_back({5.0, y, z});
    }
  nav.volumetricMap().insertGlassPoints(wall);
  nav.addDetections({paneAtX(5.0, -1.0, 1.0, 0.3, 2.1)});
  return nav;
}

bench::StageResult decision(const bench::Options& o, TouchPolicy policy) {
  Navigator nav = hall(policy);
  VehicleState s;
  s.position = {0, 0, 1.2};
  bench::StageResult r;
  NavigatorCommand cmd;
  double t = 0.0;
  r.samples_us = bench::timeIt(bench::count(o, 20, 3), [&] {
    nav.setGoal({10, 0, 1.2});
    cmd = nav.step(t += 0.01, s);
  });
  r.extra.emplace_back("approaching", cmd.mode == NavigatorMode::Approaching ? 1 : 0);
  r.extra.emplace_back("replans_per_decision",
                       static_cast<double>(nav.stats().replans) / r.samples_us.size());
  return r;
}

}  // namespace

GLASSNAV_BENCH_STAGE("navigation/decide_touch_paper",
                     [](const bench::Options& o) { return decision(o, TouchPolicy::Paper); });
GLASSNAV_BENCH_STAGE("navigation/decide_touch_smart",
                     [](const bench::Options& o) { return decision(o, TouchPolicy::Smart); });

GLASSNAV_BENCH_STAGE("navigation/surface_obstacles_20_panes", [](const bench::Options& o) {
  BoxWorld base(AxisAlignedBox{Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 3)});
  SurfaceObstacles obstacles(base, 0.3);
  std::mt19937 rng(static_cast<unsigned>(o.seed));
  std::uniform_real_distribution<double> u(-9, 9), h(0.5, 2.5);
  for (int i = 0; i < 20; ++i) {
    GlassSurface s = paneAtX(u(rng), -0.7, 0.7, 0.5, 2.0);
    s.id = i;
    obstacles.add(s);
  }
  std::vector<Eigen::Vector3d> points(100000);
  for (auto& p : points) p = {u(rng), u(rng), h(rng)};
  long free = 0;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 20, 3), [&] {
    for (const auto& p : points) free += obstacles.isFree(p);
  });
  r.extra.emplace_back("checks_per_sample", static_cast<double>(points.size()));
  r.extra.emplace_back("free_share", static_cast<double>(free) / (points.size() * r.samples_us.size()));
  return r;
});

GLASSNAV_BENCH_STAGE("navigation/flight_with_touch", [](const bench::Options& o) {
  bench::StageResult r;
  double simulated = 0.0;
  int touches = 0;
  r.samples_us = bench::timeIt(bench::count(o, 5, 1), [&] {
    Navigator nav = hall(TouchPolicy::Paper);
    VehicleState s;
    s.position = {0, 0, 1.2};
    nav.setGoal({10, 0, 1.2});
    const double dt = 0.02;
    double t = 0.0;
    for (; t < 120.0; t += dt) {
      const NavigatorCommand cmd = nav.step(t, s);
      if (cmd.mode == NavigatorMode::Reached || !cmd.trajectory) break;
      const double tau = t + dt - cmd.start_time;
      s.position = cmd.trajectory->position(tau);
      s.velocity = cmd.trajectory->velocity(tau);
      s.acceleration = cmd.trajectory->acceleration(tau);
      s.yaw = cmd.trajectory->yaw(tau);
    }
    simulated += t;
    touches += static_cast<int>(nav.stats().touches.size());
  });
  double wall_s = 0.0;
  for (double us : r.samples_us) wall_s += us * 1e-6;
  r.extra.emplace_back("simulated_s_per_wall_s", simulated / wall_s);
  r.extra.emplace_back("touches_per_flight", static_cast<double>(touches) / r.samples_us.size());
  return r;
});
