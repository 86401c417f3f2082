// Fault injection for GlassDetector (docs/RELIABILITY.md): dropped depth frames, NaN / zero / inf depth,
// pose jumps, masks covering the whole image, a segmenter reporting 50 instances, panes seen exactly
// edge-on, random garbage. The detector stays bounded (every instance accepted or rejected with a
// reason, counters consistent), its detections finite and correct; bad frames raise glassnav::Error
// and leave the counters untouched. With the map part, the fused map stays correct too.
#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon_ops.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "synthetic_views.hpp"

#ifdef GLASSNAV_TEST_WITH_MAP
#include "glassnav/map/glass_surface_map.hpp"
#endif

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace glassnav;
using test::SynthPane;

namespace {

// A quarter-VGA camera keeps the sanitized build fast.
PinholeIntrinsics smallCamera() {
  PinholeIntrinsics k;
  k.fx = k.fy = 262.5;
  k.cx = 159.5;
  k.cy = 119.5;
  k.width = 320;
  k.height = 240;
  return k;
}

test::SynthOptions smallOptions(std::uint64_t seed = 1) {
  test::SynthOptions o;
  o.intrinsics = smallCamera();
  o.seed = seed;
  return o;
}

// Counters add up and every output is finite and non-degenerate.
void checkConsistent(const GlassDetector& det, const FrameDetections& out, std::size_t instances) {
  CHECK(out.surfaces.size() == out.labels.size());
  CHECK(out.surfaces.size() + out.rejected.size() == instances);
  const auto& st = det.stats();
  CHECK(st.accepted + st.rejectedTotal() == st.instances);
  for (const auto& s : out.surfaces) {
    CHECK(s.centroid.allFinite());
    CHECK(std::abs(s.normal.norm() - 1.0) < 1e-9);
    CHECK_FALSE(isDegenerate(s.polygon));
    CHECK(s.cloud.size() <= 200000 + s.polygon.size());
    for (const auto& p : s.cloud) CHECK(p.allFinite());
  }
}

std::size_t rejectedFor(const GlassDetector& det, DetectionRejection r) {
  return det.stats().rejected[static_cast<std::size_t>(r)];
}

}  // namespace

TEST_CASE("faults: dropped depth frames raise Error, count nothing, and the next frame works") {
  SynthPane pane;
  const RgbdFrame good =
      test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), smallOptions());
  MaskSegmenter seg;
  const auto inst = seg.segment(good);
  GlassDetector det{smallCamera()};
  std::mt19937_64 rng(17);
  std::size_t dropped = 0, processed = 0;
  for (int frame = 0; frame < 30; ++frame) {
    RgbdFrame f = good;
    const bool drop = rng() % 3 == 0;
    if (drop) f.depth = cv::Mat();
    try {
      const auto out = det.detect(f, inst);
      ++processed;
      REQUIRE(out.surfaces.size() == 1);
      CHECK((out.surfaces[0].centroid - pane.center).norm() < 0.02);
    } catch (const Error& e) {
      CHECK(drop);
      CHECK(std::string(e.what()) == "GlassDetector: depth image is empty");
      ++dropped;
    }
  }
  CHECK(dropped > 5);
  CHECK(dropped + processed == 30);
  CHECK(det.stats().frames == processed);
  CHECK(det.stats().accepted == processed);
  CHECK(det.stats().instances == processed);
}

TEST_CASE("faults: NaN, inf, negative and zero depth are invalid pixels, never points") {
  SynthPane pane;
  const RgbdFrame good =
      test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), smallOptions());
  MaskSegmenter seg;
  const auto inst = seg.segment(good);
  const cv::Mat metres = good.depthMetres();
  const float bad_values[] = {std::numeric_limits<float>::quiet_NaN(),
                              std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(),
                              -1.0f,
                              0.0f,
                              1e30f};
  for (float bad : bad_values) {
    INFO("bad depth value " << bad);
    {  // everywhere
      GlassDetector det{smallCamera()};
      const cv::Mat d(metres.size(), CV_32FC1, cv::Scalar(bad));
      const auto out = det.detect(d, *good.T_world_camera, inst);
      REQUIRE(out.rejected.size() == 1);
      CHECK(out.rejected[0].reason == DetectionRejection::TooFewBoundaryPoints);
      CHECK_THAT(out.rejected[0].detail, Catch::StartsWith("0 boundary points with valid depth"));
      checkConsistent(det, out, 1);
    }
    {  // in a seeded 40 % of the pixels
      GlassDetector det{smallCamera()};
      cv::Mat d = metres.clone();
      std::mt19937_64 rng(23);
      int corrupted = 0;
      for (int v = 0; v < d.rows; ++v)
        for (int u = 0; u < d.cols; ++u)
          if (rng() % 5 < 2) {
            d.at<float>(v, u) = bad;
            ++corrupted;
          }
      CHECK(corrupted > d.rows * d.cols / 3);
      const auto out = det.detect(d, *good.T_world_camera, inst);
      REQUIRE(out.surfaces.size() == 1);
      CHECK((out.surfaces[0].centroid - pane.center).norm() < 0.02);
      CHECK(unsignedAngle(out.surfaces[0].normal, pane.normal) < 0.02);
      CHECK(test::outlineIou(out.surfaces[0], pane, iou) > 0.95);
      checkConsistent(det, out, 1);
    }
  }
  {  // 16-bit depth: zero and the saturated value 65535 (13 m, beyond max_depth) in 40 %
    GlassDetector det{smallCamera()};
    cv::Mat d = good.depth.clone();
    std::mt19937_64 rng(29);
    for (int v = 0; v < d.rows; ++v)
      for (int u = 0; u < d.cols; ++u)
        if (rng() % 5 < 2) d.at<std::uint16_t>(v, u) = rng() % 2 ? 0 : 65535;
    const auto out = det.detect(d, good.depth_scale, *good.T_world_camera, inst);
    REQUIRE(out.surfaces.size() == 1);
    CHECK((out.surfaces[0].centroid - pane.center).norm() < 0.02);
    checkConsistent(det, out, 1);
  }
}

TEST_CASE("faults: masks covering the whole image are rejected, never a giant surface") {
  SynthPane pane;
  const RgbdFrame good =
      test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), smallOptions());
  GlassDetector det{smallCamera()};
  SECTION("one instance with every pixel set") {
    GlassInstance all;
    all.mask = cv::Mat(good.depth.size(), CV_8UC1, cv::Scalar(255));
    all.box = cv::Rect(0, 0, good.depth.cols, good.depth.rows);
    all.label = 1;
    const auto out = det.detect(good, {all});
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::TooFewBoundaryPoints);
    CHECK(out.rejected[0].detail == "0 boundary points with valid depth of 0 ring pixels (< 30)");
    checkConsistent(det, out, 1);
  }
  SECTION("a label image that is one label everywhere, through MaskSegmenter") {
    RgbdFrame f = good;
    f.mask = cv::Mat(f.depth.size(), CV_16UC1, cv::Scalar(7));
    MaskSegmenter seg;
    const auto inst = seg.segment(f);
    REQUIRE(inst.size() == 1);
    CHECK(inst[0].label == 7);
    CHECK(inst[0].box == cv::Rect(0, 0, f.depth.cols, f.depth.rows));
    const auto out = det.detect(f, inst);
    CHECK(out.surfaces.empty());
    checkConsistent(det, out, 1);
  }
  SECTION("a box that lies outside the image is measured again from the mask") {
    GlassInstance all;
    all.mask = cv::Mat(good.depth.size(), CV_8UC1, cv::Scalar(255));
    all.box = cv::Rect(-100, -100, 10000, 10000);
    const auto out = det.detect(good, {all});
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::TooFewBoundaryPoints);
  }
}

TEST_CASE("faults: a segmenter reporting 50 instances stays bounded and correct") {
  // A 10 x 5 grid of small panes on a wall: 50 labels in one frame.
  std::vector<SynthPane> panes;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 10; ++c) {
      SynthPane p;
      p.center = {3, -1.8 + 0.4 * c, 0.4 + 0.4 * r};
      p.width = p.height = 0.26;
      p.frame = 0.04;
      panes.push_back(p);
    }
  test::SynthOptions o = smallOptions();
  o.wall = true;
  const RgbdFrame f = test::renderSynthetic(panes, test::lookAtPose({-1.5, 0, 1.2}, {3, 0, 1.2}), o);
  MaskSegmenter seg;
  const auto inst = seg.segment(f);
  REQUIRE(inst.size() == 50);
  GlassDetector det{smallCamera()};
  const auto out = det.detect(f, inst);
  checkConsistent(det, out, 50);
  CHECK(out.surfaces.size() == 50);
  for (size_t i = 0; i < out.surfaces.size(); ++i) {
    const SynthPane& p = panes[static_cast<size_t>(out.labels[i] - 1)];
    INFO("label " << out.labels[i]);
    CHECK((out.surfaces[i].centroid - p.center).norm() < 0.03);
    CHECK(unsignedAngle(out.surfaces[i].normal, p.normal) < 0.05);
  }
#ifdef GLASSNAV_TEST_WITH_MAP
  // Twice the same frame: the map holds one surface per accepted pane, each seen twice.
  GlassSurfaceMap map;
  map.integrate(out.surfaces);
  map.integrate(det.detect(f, inst).surfaces);
  CHECK(map.size() == out.surfaces.size());
  for (const auto& s : map.surfaces()) CHECK(s.observations == 2);
#endif
  SECTION("50 copies of one instance") {
    std::vector<GlassInstance> copies(50, inst[22]);
    GlassDetector d2{smallCamera()};
    const auto o2 = d2.detect(f, copies);
    checkConsistent(d2, o2, 50);
    REQUIRE(o2.surfaces.size() == 50);
    for (const auto& s : o2.surfaces) CHECK((s.centroid - o2.surfaces[0].centroid).norm() < 1e-12);
  }
}

TEST_CASE("faults: panes seen nearly and exactly edge-on are rejected with a reason") {
  // Angle between the pane's normal and the view axis: 85° .. 90°. At 90° the camera lies in the pane's
  // plane and no pixel sees the glass.
  for (double deg : {85.0, 88.0, 89.5, 90.0}) {
    INFO(deg << " deg");
    const double a = deg * M_PI / 180.0;
    SynthPane pane;
    pane.normal = Eigen::Vector3d(-std::cos(a), std::sin(a), 0).normalized();
    pane.width = 3.0;
    test::SynthOptions o = smallOptions();
    o.wall = true;
    const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), o);
    MaskSegmenter seg;
    const auto inst = seg.segment(f);
    CHECK(inst.size() == (deg == 90.0 ? 0u : 1u));
    GlassDetector det{smallCamera()};
    const auto out = det.detect(f, inst);
    CHECK(out.surfaces.empty());
    checkConsistent(det, out, inst.size());
    for (const auto& r : out.rejected) {
      INFO(toString(r.reason) << ": " << r.detail);
      CHECK(r.reason == DetectionRejection::GrazingView);
    }
  }
}

TEST_CASE("faults: pose jumps move the detection with the pose; a bad rotation is an Error") {
  SynthPane pane;
  const Eigen::Isometry3d T = test::lookAtPose({0, 0, 1.2}, pane.center);
  const RgbdFrame f = test::renderSynthetic({pane}, T, smallOptions());
  MaskSegmenter seg;
  const auto inst = seg.segment(f);
  GlassDetector det{smallCamera()};
  const auto base = det.detect(f, inst);
  REQUIRE(base.surfaces.size() == 1);
  // The same images with a pose jumped by 2 m and 0.3 rad: the detection is the rigid image of the first.
  Eigen::Isometry3d jump = Eigen::Isometry3d::Identity();
  jump.translate(Eigen::Vector3d(0.5, 2.0, -0.3));
  jump.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const auto moved = det.detect(f.depth, f.depth_scale, jump * T, inst);
  REQUIRE(moved.surfaces.size() == 1);
  CHECK((moved.surfaces[0].centroid - jump * base.surfaces[0].centroid).norm() < 1e-6);
  CHECK(unsignedAngle(moved.surfaces[0].normal, jump.linear() * base.surfaces[0].normal) < 1e-6);
  CHECK(moved.surfaces[0].area() == Approx(base.surfaces[0].area()).epsilon(1e-6));
  // Scaled or sheared rotations are not poses.
  Eigen::Isometry3d scaled = T;
  scaled.linear() *= 1.01;
  CHECK_THROWS_WITH(det.detect(f.depth, f.depth_scale, scaled, inst),
                    Catch::StartsWith("GlassDetector: T_world_camera rotation is not orthonormal"));
  Eigen::Isometry3d inf_pose = T;
  inf_pose.translation().z() = INFINITY;
  CHECK_THROWS_AS(det.detect(f.depth, f.depth_scale, inf_pose, inst), Error);
  CHECK(det.stats().frames == 2);
#ifdef GLASSNAV_TEST_WITH_MAP
  // A sequence with two jumped frames: the true surface keeps every other observation and its place.
  GlassSurfaceMap map;
  for (int frame = 0; frame < 20; ++frame)
    map.integrate(
        det.detect(f.depth, f.depth_scale, frame == 7 || frame == 13 ? jump * T : T, inst).surfaces);
  REQUIRE(map.size() == 2);
  CHECK(map.surface(0).observations == 18);
  CHECK((map.surface(0).centroid - pane.center).norm() < 0.02);
  CHECK(map.surface(1).observations == 2);
#endif
}

TEST_CASE("faults: seeded garbage frames (random depth, random masks) never crash") {
  std::mt19937_64 rng(99);
  const PinholeIntrinsics K = smallCamera();
  GlassDetector det{K};
  std::size_t instances = 0;
  for (int frame = 0; frame < 25; ++frame) {
    cv::Mat depth(K.height, K.width, CV_16UC1);
    cv::RNG cvrng(static_cast<std::uint64_t>(rng()));
    cvrng.fill(depth, cv::RNG::UNIFORM, 0, 65536);
    if (frame % 5 == 0) depth.setTo(20000);  // a flat wall at 4 m: random masks on it are planar
    std::vector<GlassInstance> inst;
    const int n = static_cast<int>(rng() % 12);
    for (int k = 0; k < n; ++k) {
      GlassInstance g;
      g.mask = cv::Mat::zeros(K.height, K.width, CV_8UC1);
      const int x = static_cast<int>(rng() % K.width), y = static_cast<int>(rng() % K.height);
      const int w = 1 + static_cast<int>(rng() % 200), h = 1 + static_cast<int>(rng() % 200);
      const cv::Rect r = cv::Rect(x, y, w, h) & cv::Rect(0, 0, K.width, K.height);
      if (rng() % 2)
        g.mask(r).setTo(255);
      else
        cv::ellipse(g.mask, cv::Point(x, y), cv::Size(w / 2 + 1, h / 3 + 1), double(rng() % 180), 0, 360,
                    cv::Scalar(255), -1);
      g.box = rng() % 4 == 0 ? cv::Rect() : r;  // sometimes no box, or a wrong one
      g.confidence = static_cast<double>(rng() % 1001) / 1000.0;
      g.label = k + 1;
      inst.push_back(std::move(g));
    }
    instances += inst.size();
    const auto out = det.detect(depth, 5000.0, test::lookAtPose({0, 0, 1.2}, {3, 0, 1.2}), inst);
    INFO("frame " << frame);
    checkConsistent(det, out, inst.size());
  }
  CHECK(det.stats().frames == 25);
  CHECK(det.stats().instances == instances);
  // Blobs on the flat wall pass every geometric test (they were the accepted ones before the solid-surface
  // test) and are now rejected at the last one, as the solid surfaces they are.
  CHECK(det.stats().accepted == 0);
  CHECK(rejectedFor(det, DetectionRejection::SolidSurface) > 0);
  CHECK(rejectedFor(det, DetectionRejection::LowConfidence) > 0);
}
