// Rendering and sequence I/O stages: the synthetic RGB-D camera on a 50-box scene (target: a 640×480
// frame in ≤ 20 ms on one core) and writing/reading one TUM-layout frame.
#include "bench.hpp"

#include "glassnav/io/tum_sequence.hpp"
#include "glassnav/sim/camera_paths.hpp"
#include "glassnav/sim/rgbd_camera.hpp"

#include <filesystem>
#include <random>

#include <unistd.h>

namespace {
using namespace glassnav;

// A 12 × 8 × 3 m room (6 boxes) with 44 seeded random boxes and 4 framed panes: 50 boxes in all.
Scene benchScene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  Scene s;
  s.name = "bench_50_boxes";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12, 8, 3));
  const auto box = [&](Eigen::Vector3d lo, Eigen::Vector3d hi) {
    s.boxes.push_back({lo, hi, Eigen::Vector3d(0.3 + 0.6 * U(rng), 0.3 + 0.6 * U(rng), 0.3 + 0.6 * U(rng))});
  };
  box({-0.2, -0.2, -0.2}, {12.2, 8.2, 0}), box({-0.2, -0.2, 3}, {12.2, 8.2, 3.2});
  box({-0.2, -0.2, 0}, {0, 8.2, 3}), box({12, -0.2, 0}, {12.2, 8.2, 3});
  box({0, -0.2, 0}, {12, 0, 3}), box({0, 8, 0}, {12, 8.2, 3});
  while (s.boxes.size() < 50) {
    const Eigen::Vector3d c(0.5 + 11 * U(rng), 0.5 + 7 * U(rng), 0);
    if ((c - Eigen::Vector3d(6, 4, 0)).norm() < 1.5) continue;  // keep the camera's spot free
    const Eigen::Vector3d half(0.1 + 0.5 * U(rng), 0.1 + 0.5 * U(rng), 0.2 + 0.6 * U(rng));
    box(c - Eigen::Vector3d(half.x(), half.y(), 0), c + Eigen::Vector3d(half.x(), half.y(), 2 * half.z()));
  }
  for (int k = 0; k < 4; ++k) {
    const double x = 2 + 2.5 * k;
    ScenePane p;
    p.corners = {{x, 7.9, 0.8}, {x + 1.5, 7.9, 0.8}, {x + 1.5, 7.9, 2.2}, {x, 7.9, 2.2}};
    p.glass = k != 2;
    s.panes.push_back(p);
  }
  s.start = Eigen::Vector3d(6, 4, 1.5);
  return s;
}

std::vector<Eigen::Isometry3d> benchPoses() {
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * M_PI * k / 8;
    const Eigen::Vector3d eye(6, 4, 1.5);
    poses.push_back(lookAt(eye, eye + Eigen::Vector3d(std::cos(a), std::sin(a), -0.1)));
  }
  return poses;
}

enum class Mode { IntoFrame, FreshFrame, TrueDepth };

bench::StageResult renderStage(const bench::Options& o, Mode mode) {
  RgbdCameraConfig c;
  c.seed = o.seed;
  const RgbdCamera cam(benchScene(o.seed), c);
  const auto poses = benchPoses();
  std::size_t i = 0;
  double sink = 0;
  RgbdFrame frame;
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 80, 8), [&] {
    const auto& T = poses[i % poses.size()];
    if (mode == Mode::IntoFrame) {
      cam.render(T, i, frame);
      sink += frame.depth.at<std::uint16_t>(240, 320);
    } else if (mode == Mode::FreshFrame) {
      sink += cam.render(T, i).depth.at<std::uint16_t>(240, 320);
    } else {
      sink += cam.renderTrueDepth(T).at<float>(240, 320);
    }
    ++i;
  });
  r.extra.emplace_back("boxes", 50);
  r.extra.emplace_back("solids", static_cast<double>(cam.raycaster().solids().size()));
  r.extra.emplace_back("pixels", 640.0 * 480.0);
  r.extra.emplace_back("checksum", sink);
  return r;
}

std::filesystem::path scratchDir(const char* what) {
  return std::filesystem::temp_directory_path() /
         ("glassnav_bench_" + std::string(what) + "_" + std::to_string(::getpid()));
}

// The simulator loop: rgb, noisy depth, masks into a reused frame.
GLASSNAV_BENCH_STAGE("render/rgbd_640x480_50_boxes",
                     [](const bench::Options& o) { return renderStage(o, Mode::IntoFrame); });
// The same with a newly allocated frame per call (glassnav-render, tests).
GLASSNAV_BENCH_STAGE("render/rgbd_640x480_50_boxes_new_frame",
                     [](const bench::Options& o) { return renderStage(o, Mode::FreshFrame); });
GLASSNAV_BENCH_STAGE("render/true_depth_640x480_50_boxes",
                     [](const bench::Options& o) { return renderStage(o, Mode::TrueDepth); });

GLASSNAV_BENCH_STAGE("io/tum_write_read_frame_640x480", [](const bench::Options& o) {
  const RgbdCamera cam(benchScene(o.seed));
  RgbdFrame frame = cam.render(benchPoses()[0]);
  const auto dir = scratchDir("tum");
  std::filesystem::remove_all(dir);
  const int n = bench::count(o, 20, 3);
  bench::StageResult r;
  double sink = 0;
  {
    TumSequenceWriter w(dir, {RgbdCameraConfig{}.intrinsics, 5000.0});
    r.samples_us = bench::timeIt(n, [&] {
      frame.timestamp += 0.1;
      w.write(frame);
    });
  }
  TumSequenceReader reader(dir);
  const auto read = bench::timeIt(n, [&] { sink += reader.next()->depth.at<std::uint16_t>(240, 320); });
  double read_total = 0, write_total = 0;
  for (double v : read) read_total += v;
  for (double v : r.samples_us) write_total += v;
  r.extra.emplace_back("read_mean_us", read_total / n);
  r.extra.emplace_back("write_mean_us", write_total / n);
  r.extra.emplace_back("checksum", sink);
  for (std::size_t k = 0; k < read.size(); ++k) r.samples_us[k] += read[k];  // samples: write + read
  std::filesystem::remove_all(dir);
  return r;
});

}  // namespace
