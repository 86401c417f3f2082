#include "glassnav/perception/glass_detector.hpp"

#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon_ops.hpp"
#include "synthetic_views.hpp"

#include <opencv2/imgproc.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace glassnav;
using test::SynthPane;

namespace {

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return unsignedAngle(a, b) * 180.0 / M_PI;
}

FrameDetections detectFrame(GlassDetector& det, const RgbdFrame& f) {
  MaskSegmenter seg;
  return det.detect(f, seg.segment(f));
}

}  // namespace

TEST_CASE("detector: fronto-parallel pane gives centroid, normal and outline of the glass") {
  SynthPane pane;  // 1.0 x 1.2 m at x = 3, facing the camera at the origin
  const Eigen::Isometry3d T = test::lookAtPose({0, 0, 1.2}, pane.center);
  const RgbdFrame f = test::renderSynthetic({pane}, T);
  GlassDetector det{PinholeIntrinsics{}};
  const auto out = detectFrame(det, f);
  REQUIRE(out.surfaces.size() == 1);
  CHECK(out.rejected.empty());
  const GlassSurface& s = out.surfaces[0];
  CHECK(s.id == -1);
  CHECK(s.state == SurfaceState::Potential);
  CHECK((s.centroid - pane.center).norm() < 0.01);
  CHECK(angleDeg(s.normal, pane.normal) < 0.2);
  CHECK(s.normal.dot(T.translation() - s.centroid) > 0);  // toward the side it was seen from
  CHECK(s.frame.origin.isApprox(s.centroid));
  CHECK(test::outlineIou(s, pane, iou) > 0.97);
  CHECK(s.area() == Approx(1.2).epsilon(0.03));
  CHECK_FALSE(s.truncated);
  CHECK(s.confidence == 1.0);
  CHECK(out.labels == std::vector<int>{1});
  // C_i: on the plane, inside the polygon, about area / res² points.
  CHECK(s.cloud.size() > 100);
  for (const auto& p : s.cloud) {
    CHECK(std::abs(s.plane().signedDistance(p)) < 1e-9);
    CHECK(distanceToPolygon(s.polygon, s.frame.to2d(p)) < 1e-9);
  }
  // The plane fit's inliers: a count of ring points, at most max_boundary_points.
  CHECK(s.support_points >= 30);
  CHECK(s.support_points <= det.config().max_boundary_points);
  CHECK(det.stats().frames == 1);
  CHECK(det.stats().accepted == 1);
}

TEST_CASE("detector: an instance seen through an opening is counted, never fitted, and rings ignore it") {
  SynthPane pane;
  const Eigen::Isometry3d T = test::lookAtPose({0, 0, 1.2}, pane.center);
  const RgbdFrame f = test::renderSynthetic({pane}, T);
  MaskSegmenter seg;
  const std::vector<GlassInstance> plain = seg.segment(f);
  REQUIRE(plain.size() == 1);
  GlassDetector reference{PinholeIntrinsics{}};
  const FrameDetections alone = reference.detect(f, plain);
  REQUIRE(alone.surfaces.size() == 1);
  // The same mask, dilated over the pane's ring and marked as seen through an opening, beside it.
  std::vector<GlassInstance> with = plain;
  GlassInstance behind = plain[0];
  behind.mask = cv::Mat();  // its own image, not a view of the pane's
  cv::dilate(plain[0].mask, behind.mask, cv::Mat::ones(25, 25, CV_8U));
  behind.box = cv::boundingRect(behind.mask);
  behind.label = 2;
  behind.behind_opening = true;
  with.push_back(behind);
  GlassDetector det{PinholeIntrinsics{}};
  const FrameDetections out = det.detect(f, with);
  REQUIRE(out.surfaces.size() == 1);
  CHECK(out.rejected.empty());
  CHECK(out.labels == std::vector<int>{1});
  CHECK(out.surfaces[0].centroid.isApprox(alone.surfaces[0].centroid));
  CHECK(out.surfaces[0].support_points == alone.surfaces[0].support_points);
  CHECK(det.stats().instances == 1);
  CHECK(det.stats().behind_opening == 1);
}

TEST_CASE("detector: the paper's ring hull overestimates the glass by the ring width") {
  SynthPane pane;
  pane.frame = 0.1;
  const Eigen::Isometry3d T = test::lookAtPose({0, 0, 1.2}, pane.center);
  const RgbdFrame f = test::renderSynthetic({pane}, T);
  GlassDetectorConfig cfg;
  cfg.outline = OutlineSource::RingHull;
  GlassDetector paper{PinholeIntrinsics{}, cfg};
  GlassDetector ours{PinholeIntrinsics{}};
  const auto a = detectFrame(paper, f), b = detectFrame(ours, f);
  REQUIRE(a.surfaces.size() == 1);
  REQUIRE(b.surfaces.size() == 1);
  // Ring of 4 px at 3 m: ~2.3 cm on each side.
  const double ring_m = 4 * 3.0 / 525.0;
  CHECK(a.surfaces[0].area() == Approx((1.0 + 2 * ring_m) * (1.2 + 2 * ring_m)).epsilon(0.03));
  CHECK(test::outlineIou(a.surfaces[0], pane, iou) < test::outlineIou(b.surfaces[0], pane, iou));
}

TEST_CASE("detector: seeded sweep of poses, tilts and depth noise") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(-1, 1);
  test::SynthOptions o;
  o.noise_sigma = 0.001;
  o.noise_quadratic = 0.002;  // the D435 model of the simulated camera
  GlassDetector det{o.intrinsics};
  int detected = 0;
  for (int trial = 0; trial < 20; ++trial) {
    SynthPane pane;
    pane.center = {3.0 + U(rng), U(rng), 1.2 + 0.3 * U(rng)};
    pane.normal = Eigen::Vector3d(-1, 0.4 * U(rng), 0.2 * U(rng)).normalized();
    pane.width = 0.8 + 0.3 * U(rng);
    pane.height = 1.0 + 0.3 * U(rng);
    const Eigen::Vector3d eye(0.3 * U(rng), 0.3 * U(rng), 1.2 + 0.2 * U(rng));
    o.seed = static_cast<std::uint64_t>(trial) + 1;
    const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose(eye, pane.center), o);
    const auto out = detectFrame(det, f);
    INFO("trial " << trial);
    REQUIRE(out.surfaces.size() == 1);
    ++detected;
    const auto& s = out.surfaces[0];
    // The ring lies on the frame, which is on the pane's plane here: centroid within 2 cm.
    CHECK((s.centroid - pane.center).norm() < 0.02);
    CHECK(angleDeg(s.normal, pane.normal) < 1.0);
    CHECK(test::outlineIou(s, pane, iou) > 0.95);
  }
  CHECK(detected == 20);
}

TEST_CASE("detector: two panes side by side keep their own rings") {
  SynthPane a, b;
  a.center = {3, 0.55, 1.2};
  b.center = {3, -0.55, 1.2};
  a.frame = b.frame = 0.05;  // a 10 cm mullion between the glass areas
  test::SynthOptions o;
  o.wall = true;
  const RgbdFrame f = test::renderSynthetic({a, b}, test::lookAtPose({0, 0, 1.2}, {3, 0, 1.2}), o);
  GlassDetector det{o.intrinsics};
  const auto out = detectFrame(det, f);
  REQUIRE(out.surfaces.size() == 2);
  for (size_t i = 0; i < 2; ++i) {
    const SynthPane& p = out.labels[i] == 1 ? a : b;
    CHECK((out.surfaces[i].centroid - p.center).norm() < 0.01);
    CHECK(test::outlineIou(out.surfaces[i], p, iou) > 0.95);
  }
}

TEST_CASE("detector: glass with invalid depth is found from its frame") {
  SynthPane pane;
  pane.glass_depth_invalid = true;
  test::SynthOptions o;
  o.background_distance = 0;
  const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), o);
  GlassDetector det{o.intrinsics};
  const auto out = detectFrame(det, f);
  REQUIRE(out.surfaces.size() == 1);
  CHECK((out.surfaces[0].centroid - pane.center).norm() < 0.01);
}

TEST_CASE("detector: a mask on the image border is a truncated partial view") {
  SynthPane pane;
  pane.center = {3, 1.7, 1.2};  // partly left of the image
  const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, {3, 0, 1.2}));
  GlassDetector det{PinholeIntrinsics{}};
  const auto out = detectFrame(det, f);
  REQUIRE(out.surfaces.size() == 1);
  const auto& s = out.surfaces[0];
  CHECK(s.truncated);
  CHECK(det.stats().truncated == 1);
  CHECK(s.area() < 1.0 * 1.2 * 0.9);
  // The visible part lies inside the true glass.
  Polygon2 truth;
  for (const auto& c : pane.cornersWorld()) truth.push_back(s.frame.to2d(c));
  CHECK(intersectionArea(s.polygon, counterClockwise(truth)) / s.area() > 0.97);
}

TEST_CASE("detector: rejections are counted by reason") {
  SynthPane pane;
  const Eigen::Isometry3d T = test::lookAtPose({0, 0, 1.2}, pane.center);
  RgbdFrame f = test::renderSynthetic({pane}, T);
  MaskSegmenter seg;
  auto inst = seg.segment(f);
  REQUIRE(inst.size() == 1);

  SECTION("low confidence") {
    GlassDetector det{PinholeIntrinsics{}};
    inst[0].confidence = 0.74;
    const auto out = det.detect(f, inst);
    CHECK(out.surfaces.empty());
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::LowConfidence);
    CHECK(out.rejected[0].label == 1);
    CHECK(det.stats().rejected[static_cast<size_t>(DetectionRejection::LowConfidence)] == 1);
    CHECK(det.stats().rejectedTotal() == 1);
  }
  SECTION("depth all invalid") {
    GlassDetector det{PinholeIntrinsics{}};
    f.depth.setTo(0);
    const auto out = det.detect(f, inst);
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::TooFewBoundaryPoints);
    CHECK_THAT(out.rejected[0].detail, Catch::StartsWith("0 boundary points with valid depth"));
  }
  SECTION("a ring that is not planar") {
    GlassDetector det{PinholeIntrinsics{}};
    cv::RNG rng(7);
    cv::Mat noise(f.depth.size(), CV_16UC1);
    rng.fill(noise, cv::RNG::UNIFORM, 5000, 35000);
    noise.copyTo(f.depth);
    const auto out = det.detect(f, inst);
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::LowInlierRatio);
  }
  SECTION("a thin strip: the plane's tilt about it is unobservable") {
    GlassDetector det{PinholeIntrinsics{}};
    inst[0].mask.setTo(0);
    inst[0].mask(cv::Rect(300, 100, 3, 250)).setTo(255);
    inst[0].box = cv::Rect(300, 100, 3, 250);
    f.depth.setTo(15000);
    const auto out = det.detect(f, inst);
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::NarrowSupport);
    CHECK_THAT(out.rejected[0].detail, Catch::StartsWith("inliers spread 0.0"));
  }
  SECTION("a tiny mask") {
    GlassDetectorConfig cfg;
    cfg.min_support_spread = 0;
    GlassDetector det{PinholeIntrinsics{}, cfg};
    inst[0].mask.setTo(0);
    inst[0].mask(cv::Rect(320, 240, 2, 2)).setTo(255);
    inst[0].box = cv::Rect(320, 240, 2, 2);
    f.depth.setTo(15000);  // a wall at 3 m
    const auto out = det.detect(f, inst);
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::DegeneratePolygon);
  }
  SECTION("an empty mask") {
    GlassDetector det{PinholeIntrinsics{}};
    inst[0].mask.setTo(0);
    const auto out = det.detect(f, inst);
    REQUIRE(out.rejected.size() == 1);
    CHECK(out.rejected[0].reason == DetectionRejection::EmptyMask);
  }
}

namespace {

// A 3 m pane 83° from the view axis.
SynthPane grazingPane() {
  SynthPane pane;
  pane.center = {3, 0, 1.2};
  pane.normal = Eigen::Vector3d(-std::cos(1.45), std::sin(1.45), 0).normalized();
  pane.width = 3.0;
  return pane;
}

// Its detections with a wall round its frame and a backing plane `behind` [m] behind it.
FrameDetections detectGrazing(double behind) {
  const SynthPane pane = grazingPane();
  test::SynthOptions o;
  o.wall = true;
  o.background_distance = behind;
  const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), o);
  GlassDetector det{o.intrinsics};
  return detectFrame(det, f);
}

}  // namespace

TEST_CASE("detector: a pane seen at a grazing angle is rejected") {
  const SynthPane pane = grazingPane();
  const auto out = detectGrazing(test::SynthOptions{}.background_distance);
  CHECK(out.surfaces.empty());
  REQUIRE(out.rejected.size() == 1);
  CHECK(out.rejected[0].reason == DetectionRejection::GrazingView);
  // Its ring was measured: the nearest frame point's range is reported (the depth bounds rely on it).
  const double near_end =
      (pane.center - 0.5 * pane.width * Eigen::Vector3d(pane.normal.y(), -pane.normal.x(), 0) -
       Eigen::Vector3d(0, 0, 1.2))
          .norm();
  CHECK(std::isfinite(out.rejected[0].nearest_support));
  CHECK(out.rejected[0].nearest_support > 1.0);
  CHECK(out.rejected[0].nearest_support < std::max(near_end, 4.5));
}

TEST_CASE("detector: edge-on glass is a grazing view, never a solid surface") {
  // Seen edge-on, the rays through a pane meet what stands on its own plane (here a backing 2 cm behind
  // it; in an enclosure the far frame post), so the interior test alone would call it solid, and the
  // navigator lets a solid surface's rays clear space (held-out enclosure seed 5063).
  const auto out = detectGrazing(0.02);
  CHECK(out.surfaces.empty());
  REQUIRE(out.rejected.size() == 1);
  CHECK(out.rejected[0].reason == DetectionRejection::GrazingView);
  // Seen head-on, the same backing is a solid surface (the false-positive test of issue 15).
  SynthPane front;
  front.center = {3, 0, 1.2};
  front.normal = {-1, 0, 0};
  test::SynthOptions o;
  o.wall = true;
  o.background_distance = 0.02;
  const RgbdFrame g = test::renderSynthetic({front}, test::lookAtPose({0, 0, 1.2}, front.center), o);
  GlassDetector det{o.intrinsics};
  const auto out2 = detectFrame(det, g);
  CHECK(out2.surfaces.empty());
  REQUIRE(out2.rejected.size() == 1);
  CHECK(out2.rejected[0].reason == DetectionRejection::SolidSurface);
}

TEST_CASE("detector: bad input raises glassnav::Error naming the problem") {
  SynthPane pane;
  RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center));
  MaskSegmenter seg;
  auto inst = seg.segment(f);
  GlassDetector det{PinholeIntrinsics{}};

  Eigen::Isometry3d nan_pose = *f.T_world_camera;
  nan_pose.translation().x() = std::nan("");
  CHECK_THROWS_WITH(det.detect(f.depth, f.depth_scale, nan_pose, inst),
                    "GlassDetector: T_world_camera is not finite (NaN or inf in the pose)");
  RgbdFrame no_pose = f;
  no_pose.T_world_camera.reset();
  CHECK_THROWS_WITH(det.detect(no_pose, inst), Catch::Contains("has no camera pose"));

  std::vector<GlassInstance> small = inst;
  small[0].mask = cv::Mat::zeros(240, 320, CV_8UC1);
  CHECK_THROWS_WITH(det.detect(f, small), Catch::StartsWith("GlassDetector: mask of instance 1 is 320x240"));
  cv::Mat half;
  cv::Mat(f.depth, cv::Rect(0, 0, 320, 240)).copyTo(half);
  CHECK_THROWS_WITH(det.detect(half, f.depth_scale, *f.T_world_camera, inst),
                    "GlassDetector: depth image is 320x240 but the camera is 640x480");
  cv::Mat rgb_depth(480, 640, CV_8UC3);
  CHECK_THROWS_WITH(det.detect(rgb_depth, *f.T_world_camera, inst),
                    Catch::StartsWith("GlassDetector: depth must be CV_16UC1 or CV_32FC1"));

  RgbdFrame wrong_mask = f;
  wrong_mask.mask = cv::Mat::zeros(100, 100, CV_16UC1);
  CHECK_THROWS_WITH(seg.segment(wrong_mask),
                    "MaskSegmenter: mask is 100x100 but the colour image is 640x480");

  GlassDetectorConfig cfg;
  cfg.ring_width = 0;
  CHECK_THROWS_WITH(GlassDetector(PinholeIntrinsics{}, cfg),
                    "GlassDetectorConfig.ring_width must be in [1, 64] px (got 0)");
  cfg = {};
  cfg.confidence_threshold = 1.5;
  CHECK_THROWS_WITH(GlassDetector(PinholeIntrinsics{}, cfg),
                    "GlassDetectorConfig.confidence_threshold must be in [0, 1] (got 1.5)");
  cfg = {};
  cfg.max_depth = 0.05;
  CHECK_THROWS_AS(GlassDetector(PinholeIntrinsics{}, cfg), Error);
}

TEST_CASE("detector: metric CV_32F depth gives the same result as scaled CV_16U") {
  SynthPane pane;
  const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center));
  MaskSegmenter seg;
  const auto inst = seg.segment(f);
  GlassDetector det{PinholeIntrinsics{}};
  const auto a = det.detect(f.depth, f.depth_scale, *f.T_world_camera, inst);
  const auto b = det.detect(f.depthMetres(), *f.T_world_camera, inst);
  REQUIRE(a.surfaces.size() == 1);
  REQUIRE(b.surfaces.size() == 1);
  CHECK((a.surfaces[0].centroid - b.surfaces[0].centroid).norm() < 1e-6);
  CHECK(a.surfaces[0].support_points == b.surfaces[0].support_points);
}

TEST_CASE("detector: 16-bit depth carries its own scale; a bad scale is an Error naming it") {
  SynthPane pane;  // at x = 3, 3 m in front of the camera
  const Eigen::Isometry3d T = test::lookAtPose({0, 0, 1.2}, pane.center);
  test::SynthOptions o;
  o.depth_scale = 1000.0;  // RealSense
  const RgbdFrame realsense = test::renderSynthetic({pane}, T, o);
  o.depth_scale = 5000.0;  // TUM
  const RgbdFrame tum = test::renderSynthetic({pane}, T, o);
  REQUIRE(realsense.depth.at<std::uint16_t>(240, 320) * 5 == tum.depth.at<std::uint16_t>(240, 320));
  MaskSegmenter seg;
  const auto inst = seg.segment(tum);
  GlassDetector det{PinholeIntrinsics{}};
  // Each frame's own scale: the pane at its true depth from both.
  for (const RgbdFrame* f : {&realsense, &tum}) {
    INFO("depth_scale " << f->depth_scale);
    const auto out = det.detect(*f, inst);
    REQUIRE(out.surfaces.size() == 1);
    CHECK((out.surfaces[0].centroid - pane.center).norm() < 0.01);
    // The same image as a cv::Mat with its scale.
    const auto mat = det.detect(f->depth, f->depth_scale, T, inst);
    REQUIRE(mat.surfaces.size() == 1);
    CHECK((mat.surfaces[0].centroid - out.surfaces[0].centroid).norm() < 1e-9);
  }
  // The 1000-unit image read with scale 5000 puts everything 5 times nearer: the pane at 0.6 m.
  const auto wrong = det.detect(realsense.depth, 5000.0, T, inst);
  REQUIRE(wrong.surfaces.size() == 1);
  const Eigen::Vector3d eye = T.translation();
  CHECK((wrong.surfaces[0].centroid - (eye + 0.2 * (pane.center - eye))).norm() < 0.01);

  CHECK_THROWS_WITH(det.detect(tum.depth, 0.0, T, inst),
                    "GlassDetector: depth_scale must be finite and > 0 units/m (got 0)");
  CHECK_THROWS_WITH(det.detect(tum.depth, -1000.0, T, inst),
                    "GlassDetector: depth_scale must be finite and > 0 units/m (got -1000)");
  CHECK_THROWS_WITH(det.detect(tum.depth, std::nan(""), T, inst),
                    Catch::StartsWith("GlassDetector: depth_scale must be finite and > 0 units/m (got "));
  RgbdFrame bad = tum;
  bad.depth_scale = 0.0;
  CHECK_THROWS_WITH(det.detect(bad, inst),
                    "GlassDetector: frame depth_scale must be finite and > 0 units/m (got 0)");
  // 16-bit depth never goes without its scale, and metres take none.
  CHECK_THROWS_WITH(det.detect(tum.depth, T, inst),
                    Catch::StartsWith("GlassDetector: CV_16UC1 depth needs its depth_scale"));
  CHECK_THROWS_WITH(det.detect(tum.depthMetres(), 5000.0, T, inst),
                    Catch::StartsWith("GlassDetector: depth with a depth_scale must be CV_16UC1"));
  CHECK(det.stats().frames == 5);
}

TEST_CASE("detector: a proposal whose interior depth lies on its ring's plane is a solid surface") {
  SynthPane pane;
  test::SynthOptions o;
  o.wall = true;  // the pane's plane continues as a wall around the frame
  o.noise_sigma = 0.003, o.noise_quadratic = 0.002;
  const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0.4, 1.2}, pane.center), o);
  MaskSegmenter seg;
  std::vector<GlassInstance> inst = seg.segment(f);
  REQUIRE(inst.size() == 1);
  // A confident false positive on the wall beside the pane (as a segmenter fires on a textured wall).
  GlassInstance blob;
  blob.mask = cv::Mat::zeros(f.depth.size(), CV_8UC1);
  blob.box = cv::Rect(20, 120, 110, 160);
  blob.mask(blob.box).setTo(255);
  blob.confidence = 0.95;
  blob.label = 7;
  inst.push_back(blob);
  GlassDetector det{o.intrinsics};
  const auto out = det.detect(f, inst);
  REQUIRE(out.surfaces.size() == 1);  // the pane, its background 3 m behind the glass
  CHECK(out.labels[0] == 1);
  REQUIRE(out.rejected.size() == 1);
  CHECK(out.rejected[0].label == 7);
  CHECK(out.rejected[0].reason == DetectionRejection::SolidSurface);
  CHECK_THAT(out.rejected[0].detail, Catch::Contains("interior depth samples on the ring's plane"));
  CHECK(det.stats().rejected[static_cast<size_t>(DetectionRejection::SolidSurface)] == 1);
  CHECK(std::string(toString(DetectionRejection::SolidSurface)) == "solid_surface");

  // An opaque panel in the frame (depth 1 cm behind its plane) is no glass either; furniture 0.3 m
  // behind a pane and glass with invalid depth stay glass.
  for (double behind : {0.01, 0.3}) {
    test::SynthOptions near = o;
    near.wall = false;
    near.background_distance = behind;
    const RgbdFrame g = test::renderSynthetic({pane}, test::lookAtPose({0, 0.4, 1.2}, pane.center), near);
    GlassDetector d{near.intrinsics};
    const auto r = detectFrame(d, g);
    CHECK(r.surfaces.size() == (behind > 0.1 ? 1u : 0u));
  }
  SynthPane invalid = pane;
  invalid.glass_depth_invalid = true;
  GlassDetector d{o.intrinsics};
  CHECK(detectFrame(d, test::renderSynthetic({invalid}, test::lookAtPose({0, 0.4, 1.2}, pane.center), o))
            .surfaces.size() == 1);
}

TEST_CASE("detector: solid-surface fields are validated") {
  GlassDetectorConfig c;
  c.solid_plane_distance = 0;
  CHECK_THROWS_WITH(c.validate(), "GlassDetectorConfig.solid_plane_distance must be > 0 m (got 0)");
  c = {};
  c.max_on_plane_share = 1.5;
  CHECK_THROWS_WITH(c.validate(),
                    "GlassDetectorConfig.max_on_plane_share must be in (0, 1] (1: only "
                    "all-solid interiors are rejected) (got 1.5)");
  c = {};
  c.min_interior_points = 0;
  CHECK_THROWS_WITH(c.validate(), "GlassDetectorConfig.min_interior_points must be >= 1 (got 0)");
  c = {};
  c.max_interior_points = 10;
  CHECK_THROWS_WITH(c.validate(),
                    "GlassDetectorConfig.max_interior_points must be >= min_interior_points (got 10)");
  c = {};
  c.split_ring_share = -0.1;
  CHECK_THROWS_WITH(c.validate(), "GlassDetectorConfig.split_ring_share must be in [0, 1] (got -0.1)");
}

TEST_CASE("detector: a mask grown onto the frame is trimmed back to the glass") {
  SynthPane pane;
  pane.frame = 0.15;  // wider than the grown rim, so the ring still lies on the frame
  test::SynthOptions o;
  o.wall = true;
  o.noise_sigma = 0.002, o.noise_quadratic = 0.002;
  const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0.3, 1.2}, pane.center), o);
  MaskSegmenter seg;
  std::vector<GlassInstance> exact = seg.segment(f);
  REQUIRE(exact.size() == 1);
  // The exact mask: the trim takes at most a hair (mixed pixels at the glass edge).
  GlassDetector det{o.intrinsics};
  const auto e = det.detect(f, exact);
  REQUIRE(e.surfaces.size() == 1);
  CHECK(det.stats().rim_trimmed_pixels < 0.02 * cv::countNonZero(exact[0].mask));
  const double exact_iou = test::outlineIou(e.surfaces[0], pane, iou);
  CHECK(exact_iou > 0.97);
  // Grown by 6 px onto the frame, as a network's mask often is (3.4 cm per side at 3 m).
  std::vector<GlassInstance> grown = exact;
  cv::dilate(grown[0].mask, grown[0].mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(13, 13)));
  grown[0].box = cv::boundingRect(grown[0].mask);
  GlassDetectorConfig off;
  off.max_rim_trim = 0;
  GlassDetector untrimmed{o.intrinsics, off};
  const auto u = untrimmed.detect(f, grown);
  REQUIRE(u.surfaces.size() == 1);
  const double grown_iou = test::outlineIou(u.surfaces[0], pane, iou);
  CHECK(grown_iou < 0.92);
  GlassDetector trimmed{o.intrinsics};
  const auto t = trimmed.detect(f, grown);
  REQUIRE(t.surfaces.size() == 1);
  CHECK(test::outlineIou(t.surfaces[0], pane, iou) > 0.97);
  CHECK(t.surfaces[0].area() == Approx(1.2).epsilon(0.04));
  CHECK(trimmed.stats().rim_trimmed == 1);
  CHECK(trimmed.stats().rim_trimmed_pixels > 0);
  // A wall-to-wall mask error deeper than max_rim_trim is left as it is beyond that depth.
  GlassDetectorConfig shallow;
  shallow.max_rim_trim = 2;
  GlassDetector two{o.intrinsics, shallow};
  const auto s = two.detect(f, grown);
  REQUIRE(s.surfaces.size() == 1);
  CHECK(test::outlineIou(s.surfaces[0], pane, iou) < test::outlineIou(t.surfaces[0], pane, iou));
  // Glass with invalid depth is not peeled (nothing there lies on the plane).
  SynthPane invalid = pane;
  invalid.glass_depth_invalid = true;
  const RgbdFrame g = test::renderSynthetic({invalid}, test::lookAtPose({0, 0.3, 1.2}, pane.center), o);
  GlassDetector d{o.intrinsics};
  const auto r = d.detect(g, seg.segment(g));
  REQUIRE(r.surfaces.size() == 1);
  CHECK(d.stats().rim_trimmed_pixels < 0.02 * cv::countNonZero(exact[0].mask));
  GlassDetectorConfig bad;
  bad.max_rim_trim = -1;
  CHECK_THROWS_WITH(bad.validate(), "GlassDetectorConfig.max_rim_trim must be in [0, 256] px (got -1)");
  bad = {};
  bad.border_strip_jump = -0.1;
  CHECK_THROWS_WITH(bad.validate(), "GlassDetectorConfig.border_strip_jump must be >= 0 m (got -0.1)");
}
