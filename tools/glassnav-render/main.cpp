// glassnav-render: render a scene along a trajectory into a TUM-layout RGB-D sequence with glass masks,
// confidences and truth.json (docs/SEQUENCES.md).
#include "../common/progress.hpp"
#include "glassnav/error.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/io/truth.hpp"
#include "glassnav/io/tum_sequence.hpp"
#include "glassnav/sim/camera_paths.hpp"
#include "glassnav/sim/rgbd_camera.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

namespace {

struct Args {
  std::string scene, trajectory, out;
  std::vector<double> orbit, line;
  double rate = 10.0;
  bool no_noise = false, glass_holes = false, force = false, quiet = false;
};

int run(const Args& a, glassnav::RgbdCameraConfig config) {
  using namespace glassnav;
  const Scene scene = loadScene(a.scene);
  std::vector<StampedPose> poses;
  const int sources = !a.trajectory.empty() + !a.orbit.empty() + !a.line.empty();
  if (sources != 1) fail("give exactly one of --trajectory, --orbit, --line");
  if (!a.trajectory.empty()) {
    poses = readTrajectory(a.trajectory);
  } else if (!a.orbit.empty()) {
    const auto& o = a.orbit;
    if (o[5] != static_cast<int>(o[5])) fail("--orbit: N must be an integer (got ", o[5], ")");
    poses = orbitTrajectory({o[0], o[1], o[2]}, o[3], o[4], static_cast<int>(o[5]), a.rate);
  } else {
    const auto& l = a.line;
    if (l[6] != static_cast<int>(l[6])) fail("--line: N must be an integer (got ", l[6], ")");
    poses = lineTrajectory({l[0], l[1], l[2]}, {l[3], l[4], l[5]}, static_cast<int>(l[6]), a.rate);
  }
  if (poses.empty()) fail(a.trajectory, ": no poses");
  if (std::filesystem::exists(std::filesystem::path(a.out) / "rgb.txt") && !a.force)
    fail(a.out, ": already holds a sequence (use --force to overwrite)");

  config.depth_noise = !a.no_noise;
  config.glass_depth = a.glass_holes ? GlassDepth::Invalid : GlassDepth::SeeThrough;
  const RgbdCamera camera(scene, config);
  TumSequenceWriter writer(a.out, SequenceCamera{config.intrinsics, config.depth_scale});
  tools::Progress progress("render", poses.size(), a.quiet, tools::Progress::tenth(poses.size()));
  for (std::size_t i = 0; i < poses.size(); ++i) {
    RgbdFrame frame = camera.render(poses[i].T_world_camera, i);
    frame.timestamp = poses[i].timestamp;
    writer.write(frame);
    progress.update(i + 1, "render: frame " + std::to_string(i + 1) + " written");
  }
  progress.finish();
  writer.close();
  writeTruthJson(std::filesystem::path(a.out) / "truth.json", sceneTruth(scene));
  saveScene(scene, std::filesystem::path(a.out) / "scene.json");
  std::cout << "rendered " << poses.size() << " frames of '" << scene.name << "' (" << scene.panes.size()
            << " panes) into " << a.out << ", seed " << config.seed << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "glassnav-render: render a scene into a TUM-layout RGB-D sequence with glass masks and truth.json"};
  Args a;
  glassnav::RgbdCameraConfig c;
  app.add_option("scene", a.scene, "Scene file (docs/SCENES.md)")->required()->check(CLI::ExistingFile);
  app.add_option("--trajectory", a.trajectory, "Camera poses in groundtruth.txt format (optical frame)");
  app.add_option("--orbit", a.orbit,
                 "Orbit CX CY CZ RADIUS HEIGHT N: N poses circling (CX,CY,CZ) at RADIUS m, "
                 "HEIGHT m above it, looking at it")
      ->expected(6);
  app.add_option("--line", a.line,
                 "Line X0 Y0 Z0 X1 Y1 Z1 N: N poses from the first point to the second, "
                 "looking along the line")
      ->expected(7);
  app.add_option("--rate", a.rate, "Frame rate of --orbit/--line timestamps [Hz]")->capture_default_str();
  app.add_option("--out", a.out, "Output sequence directory")->required();
  app.add_option("--width", c.intrinsics.width, "Image width [px]")->capture_default_str();
  app.add_option("--height", c.intrinsics.height, "Image height [px]")->capture_default_str();
  app.add_option("--fx", c.intrinsics.fx, "Focal length x [px]")->capture_default_str();
  app.add_option("--fy", c.intrinsics.fy, "Focal length y [px]")->capture_default_str();
  app.add_option("--cx", c.intrinsics.cx, "Principal point x [px]")->capture_default_str();
  app.add_option("--cy", c.intrinsics.cy, "Principal point y [px]")->capture_default_str();
  app.add_option("--depth-scale", c.depth_scale, "Depth units per metre")->capture_default_str();
  app.add_option("--min-range", c.min_range, "Closer depth is invalid [m]")->capture_default_str();
  app.add_option("--max-range", c.max_range, "Farther depth is invalid [m]")->capture_default_str();
  app.add_flag("--no-noise", a.no_noise, "Noise-free depth");
  app.add_flag("--glass-holes", a.glass_holes, "Glass gives invalid depth instead of seeing through");
  app.add_option("--mask-dropout", c.mask_dropout,
                 "Probability that a visible instance is missing from a mask")
      ->capture_default_str();
  app.add_option("--mask-edge-noise", c.mask_edge_noise, "Mask edge displacement amplitude [px]")
      ->capture_default_str();
  app.add_option("--seed", c.seed, "Seed of depth noise and mask perturbations")->capture_default_str();
  app.add_flag("--force", a.force, "Overwrite an existing sequence in --out");
  app.add_flag("--quiet", a.quiet,
               "No progress output (bar on a terminal, a line every 10 % of frames otherwise)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a, c);
  } catch (const glassnav::Error& e) {
    std::cerr << "glassnav-render: " << e.what() << "\n";
    return 1;
  }
}
