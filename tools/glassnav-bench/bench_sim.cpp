// Closed-loop simulator stages: a whole run of the bundled glass_door scene (camera, detector, maps,
// navigator, flex modules) reported as simulated seconds per wall second, and the per-step ground truth.
#include "bench.hpp"

#include "glassnav/sim/simulator.hpp"

#include <filesystem>

#ifndef GLASSNAV_SOURCE_DIR
#define GLASSNAV_SOURCE_DIR "."
#endif

namespace {
using namespace glassnav;

Scene doorScene() {
  const std::filesystem::path p =
      std::filesystem::path(GLASSNAV_SOURCE_DIR) / "data" / "scenes" / "glass_door.json";
  if (std::filesystem::exists(p)) return loadScene(p);
  // Fallback for an installed tool without the source tree: a corridor with a glass door across it.
  Scene s;
  s.name = "bench_door";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(8, 1, 3.2));
  s.boxes.push_back(
      {Eigen::Vector3d(-0.5, -1.5, -0.1), Eigen::Vector3d(8.5, 1.5, 0), Eigen::Vector3d::Constant(0.5)});
  s.boxes.push_back(
      {Eigen::Vector3d(3.95, -1, 0), Eigen::Vector3d(4.05, -0.5, 2), Eigen::Vector3d::Constant(0.6)});
  s.boxes.push_back(
      {Eigen::Vector3d(3.95, 0.5, 0), Eigen::Vector3d(4.05, 1, 2), Eigen::Vector3d::Constant(0.6)});
  ScenePane door;
  door.corners = {{4, -0.45, 0.05}, {4, 0.45, 0.05}, {4, 0.45, 1.95}, {4, -0.45, 1.95}};
  s.panes.push_back(door);
  s.start = Eigen::Vector3d(1.5, 0, 1.2);
  s.goals = {Eigen::Vector3d(6.5, 0, 1.2)};
  return s;
}

bench::StageResult runStage(const bench::Options& o, SimMethod method) {
  SimulatorConfig c;
  c.method = method;
  c.seed = o.seed;
  Simulator sim(doorScene(), c);
  double sim_time = 0, wall = 0, frames = 0;
  RunTiming t;  // summed over the runs
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 3, 1), [&] {
    const RunResult run = sim.run();
    sim_time += run.sim_time_s;
    wall += run.wall_time_s;
    frames += static_cast<double>(run.frames);
    t += run.timing;
  });
  const double n = static_cast<double>(r.samples_us.size());
  r.extra.emplace_back("sim_seconds_per_wall_second", wall > 0 ? sim_time / wall : 0.0);
  r.extra.emplace_back("frames_per_run", frames / n);
  // Where a run's wall time goes (RunResult::timing), per run [s].
  for (const auto& [name, seconds] : {std::pair{"render_s", t.render},
                                      {"depth_insertion_s", t.depth_insertion},
                                      {"detection_s", t.detection},
                                      {"surface_map_s", t.surface_map},
                                      {"planning_s", t.planning},
                                      {"navigator_s", t.navigator},
                                      {"other_s", t.other}})
    r.extra.emplace_back(std::string("timing_") + name, seconds / n);
  return r;
}

GLASSNAV_BENCH_STAGE("sim/glass_door_run_proposed",
                     [](const bench::Options& o) { return runStage(o, SimMethod::Proposed); });
GLASSNAV_BENCH_STAGE("sim/glass_door_run_contact_based",
                     [](const bench::Options& o) { return runStage(o, SimMethod::ContactBased); });

// What the simulator asks the scene every step: the safety sphere and two flex modules.
GLASSNAV_BENCH_STAGE("sim/ground_truth_step", [](const bench::Options& o) {
  const SceneTruth truth(doorScene());
  double sink = 0;
  int i = 0;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 2000, 200), [&] {
    const Eigen::Vector3d p(1.0 + 0.003 * (i++ % 1000), 0.05, 1.2);
    sink += truth.nearestObstacle(p, 0.25).distance;
    sink += truth.penetration(p + Eigen::Vector3d(0.236, 0.1, 0), p + Eigen::Vector3d(0.35, 0.1, 0)).depth;
    sink += truth.penetration(p + Eigen::Vector3d(0.236, -0.1, 0), p + Eigen::Vector3d(0.35, -0.1, 0)).depth;
    sink += static_cast<double>(truth.panesCrossed(p, p + Eigen::Vector3d(0.02, 0, 0)).size());
  });
  r.extra.emplace_back("checksum", sink);
  return r;
});

}  // namespace
