// Perception stages (issue targets, 640×480): the GlassDetector with given masks and two panes in view
// (≤ 1 ms median, and at most a tenth of what OctoMap takes to insert the same frame at 0.1 m:
// "ratio_to_octomap"), and one GlassSurfaceMap update with 100 surfaces in the map (≤ 50 µs per detection
// with the Boost backend; the backend is the JSON's top-level "backend").
#include "bench.hpp"

#include "glassnav/map/glass_surface_map.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/perception/yolo_seg.hpp"
#include "glassnav/sim/camera_paths.hpp"
#include "glassnav/sim/rgbd_camera.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>

namespace {
using namespace glassnav;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// A wall at y = 3 with two framed 1.2 × 1.4 m windows; the room behind them is 4 m deeper.
Scene twoPaneScene() {
  Scene s;
  s.name = "bench_two_panes";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-4, -1, 0), Eigen::Vector3d(4, 8, 3));
  const Eigen::Vector3d grey(0.7, 0.7, 0.7);
  s.boxes.push_back({{-4, -1, -0.1}, {4, 8, 0}, grey});  // floor
  s.boxes.push_back({{-4, 7, 0}, {4, 7.2, 3}, grey});    // back wall of the room behind
  // Window wall: pieces around two openings x ∈ [-1.55, -0.25] and [0.25, 1.55], z ∈ [0.75, 2.25].
  s.boxes.push_back({{-4, 3, 0}, {4, 3.1, 0.75}, grey});
  s.boxes.push_back({{-4, 3, 2.25}, {4, 3.1, 3}, grey});
  s.boxes.push_back({{-4, 3, 0.75}, {-1.55, 3.1, 2.25}, grey});
  s.boxes.push_back({{-0.25, 3, 0.75}, {0.25, 3.1, 2.25}, grey});
  s.boxes.push_back({{1.55, 3, 0.75}, {4, 3.1, 2.25}, grey});
  for (double x0 : {-1.5, 0.3}) {
    ScenePane p;
    p.corners = {{x0, 3.05, 0.8}, {x0 + 1.2, 3.05, 0.8}, {x0 + 1.2, 3.05, 2.2}, {x0, 3.05, 2.2}};
    p.frame = 0.05;
    s.panes.push_back(p);
  }
  s.start = Eigen::Vector3d(0, 0, 1.5);
  return s;
}

struct Frame {
  RgbdCamera camera;
  RgbdFrame frame;
};

const Frame& benchFrame() {
  static const Frame f = [] {
    RgbdCamera cam(twoPaneScene(), RgbdCameraConfig{});
    RgbdFrame fr = cam.render(lookAt({0, 0, 1.5}, {0, 3, 1.5}), 0);
    return Frame{std::move(cam), std::move(fr)};
  }();
  return f;
}

double octomapMedianUs(int n) {
  const Frame& f = benchFrame();
  VolumetricMapConfig vc;
  vc.resolution = 0.1;
  VolumetricMap map(vc);
  const cv::Mat& d = f.frame.depth;
  const auto view = DepthImageView::fromU16(d.ptr<std::uint16_t>(), d.cols, d.rows, f.frame.depth_scale);
  return median(bench::timeIt(
      n, [&] { map.insertDepth(view, f.camera.config().intrinsics, *f.frame.T_world_camera); }));
}

GLASSNAV_BENCH_STAGE("perception/detect_given_masks_640x480_2_panes", [](const bench::Options& o) {
  const Frame& f = benchFrame();
  GlassDetector det(f.camera.config().intrinsics);
  MaskSegmenter seg;
  std::size_t surfaces = 0;
  // Segmenting the label image into instance masks is part of "given masks".
  bench::StageResult r;
  r.samples_us = bench::timeIt(bench::count(o, 200, 20), [&] {
    surfaces += det.detect(f.frame, seg.segment(f.frame)).surfaces.size();
  });
  const auto instances = seg.segment(f.frame);
  const std::vector<double> detect_only = bench::timeIt(
      bench::count(o, 200, 20), [&] { surfaces += det.detect(f.frame, instances).surfaces.size(); });
  const double octomap = octomapMedianUs(bench::count(o, 10, 3));
  r.extra.emplace_back("panes_detected", static_cast<double>(det.detect(f.frame, instances).surfaces.size()));
  r.extra.emplace_back("detect_only_median_us", median(detect_only));
  r.extra.emplace_back("octomap_insert_median_us", octomap);
  r.extra.emplace_back("ratio_to_octomap", octomap > 0 ? median(r.samples_us) / octomap : 0.0);
  return r;
});

// 100 surfaces: 1.0 × 1.2 m panes, 10 per wall on 10 walls facing ±x and ±y; each detection re-observes
// one of them with 1 cm noise (the update path: IoU with its gated neighbours, union, cloud).
GLASSNAV_BENCH_STAGE("perception/map_update_100_surfaces", [](const bench::Options& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0, 0.01);
  auto pane = [&](int k, double jitter) {
    const int wall = k / 10, slot = k % 10;
    const double offset = 6.0 * wall;
    const Eigen::Vector3d normal = wall % 2 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(1, 0, 0);
    const Eigen::Vector3d along = wall % 2 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, 1, 0);
    const Eigen::Vector3d c = offset * normal + (1.4 * slot) * along + Eigen::Vector3d(0, 0, 1.5);
    GlassSurface s;
    s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(c, normal), c);
    for (const auto& q : {Eigen::Vector2d(-0.5, -0.6), Eigen::Vector2d(0.5, -0.6), Eigen::Vector2d(0.5, 0.6),
                          Eigen::Vector2d(-0.5, 0.6)})
      s.polygon.push_back(q + jitter * Eigen::Vector2d(noise(rng), noise(rng)));
    s.polygon = convexHull(s.polygon);
    s.centroid = s.frame.origin;
    s.normal = s.frame.normal;
    s.confidence = 0.9;
    return s;
  };
  GlassSurfaceMap map;
  for (int k = 0; k < 100; ++k) map.integrate(pane(k, 0.0));
  std::uniform_int_distribution<int> pick(0, 99);
  std::vector<GlassSurface> detections;
  const int n = bench::count(o, 2000, 100);
  for (int i = 0; i < n; ++i) detections.push_back(pane(pick(rng), 1.0));
  int i = 0;
  bench::StageResult r;
  r.samples_us = bench::timeIt(n, [&] { map.integrate(detections[static_cast<size_t>(i++)]); });
  r.extra.emplace_back("surfaces", static_cast<double>(map.size()));
  r.extra.emplace_back("updated", static_cast<double>(map.stats().updated));
  return r;
});

// The YOLO path per 640x480 frame: a YOLOv8n-seg export at 640x640 (default: the tests' replica) through
// YoloSegSegmenter, then the GlassDetector. Samples are the whole path; "inference_median_us" is the
// letterbox + cv::dnn forward, "glassnav_median_us" the rest (decode: candidates, NMS, masks; detector).
GLASSNAV_BENCH_STAGE("perception/yolo_seg_640x640_per_640x480_frame", [](const bench::Options& o) {
  const std::string model = o.yolo_model.empty() ? std::string(GLASSNAV_BENCH_YOLO_MODEL) : o.yolo_model;
  bench::StageResult r;
  if (!std::filesystem::exists(model)) {  // no replica built (no python3-onnx): reported, not timed
    r.extra.emplace_back("skipped_no_model", 1.0);
    return r;
  }
  const Frame& f = benchFrame();
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  YoloSegSegmenter seg(model);
  const double load_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  GlassDetector det(f.camera.config().intrinsics);
  std::vector<double> infer_us, own_us;
  std::size_t instances = 0;
  r.samples_us = bench::timeIt(bench::count(o, 20, 3), [&] {
    const auto a = clock::now();
    const YoloSegTensors t = seg.infer(f.frame.rgb);
    const auto b = clock::now();
    const YoloSegDecoded d = decodeYoloSeg(t.output0, t.output1, t.letterbox, seg.config());
    instances += det.detect(f.frame, d.instances).surfaces.size() + d.instances.size();
    const auto c = clock::now();
    infer_us.push_back(std::chrono::duration<double, std::micro>(b - a).count());
    own_us.push_back(std::chrono::duration<double, std::micro>(c - b).count());
  });
  r.extra.emplace_back("load_ms", load_ms);
  r.extra.emplace_back("inference_median_us", median(infer_us));
  r.extra.emplace_back("glassnav_median_us", median(own_us));
  r.extra.emplace_back("splits_to_slices", seg.modelInfo().splits_to_slices);
  r.extra.emplace_back("constants_expanded", seg.modelInfo().constants_expanded);
  r.extra.emplace_back("instances_total", static_cast<double>(instances));
  return r;
});

}  // namespace
