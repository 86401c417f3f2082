#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon.hpp"
#include "sim_scenes.hpp"

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

using namespace glassnav;
using test::lookingAlongX;
using test::noiseless;
using test::paneScene;
using test::pixelRay;
using test::wallScene;

namespace {
// Random camera pose near the origin looking roughly along +x.
Eigen::Isometry3d randomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  const Eigen::Vector3d eye(0.5 * U(rng), 0.5 * U(rng), 0.5 * U(rng));
  Eigen::Isometry3d T = lookAt(eye, eye + Eigen::Vector3d(1, 0.5 * U(rng), 0.4 * U(rng)));
  T.linear() =
      T.linear() * Eigen::AngleAxisd(0.5 * U(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();  // roll
  return T;
}
}  // namespace

TEST_CASE("camera: ray-cast depth equals the analytic depth of a box face") {
  const RgbdCameraConfig c = noiseless();
  const RgbdCamera cam(wallScene(3.0), c);
  const RgbdFrame f = cam.render(lookingAlongX());
  REQUIRE(f.depth.type() == CV_16UC1);
  REQUIRE(f.depth.size() == cv::Size(640, 480));
  double lo = 0, hi = 0;
  cv::minMaxLoc(f.depth, &lo, &hi);
  CHECK(lo == 15000);  // 3 m × 5000 per metre: a fronto-parallel plane has the same z everywhere
  CHECK(hi == 15000);

  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d T = randomPose(rng);
    const cv::Mat z = cam.renderTrueDepth(T);
    int compared = 0;
    for (int v = 0; v < 480; v += 7)
      for (int u = 0; u < 640; u += 7) {
        const Eigen::Vector3d d = pixelRay(c, T, u, v);
        const double t = d.x() > 0 ? (3.0 - T.translation().x()) / d.x() : 0.0;  // = z, as d has z_camera = 1
        const double expected = t >= c.min_range && t <= c.max_range ? t : 0.0;
        CHECK(z.at<float>(v, u) == Approx(expected).margin(1e-5));
        ++compared;
      }
    CHECK(compared > 5000);
  }
}

TEST_CASE("camera: glass is see-through in depth and present in the mask") {
  const RgbdCameraConfig c = noiseless();
  const RgbdFrame f = RgbdCamera(paneScene(true), c).render(lookingAlongX());
  const RgbdFrame open = RgbdCamera(paneScene(false), c).render(lookingAlongX());
  const RgbdFrame none = RgbdCamera(wallScene(3.0), c).render(lookingAlongX());
  // Centre pixel: through the pane to the wall.
  CHECK(f.depth.at<std::uint16_t>(240, 320) == 15000);
  CHECK(f.mask.at<std::uint16_t>(240, 320) == 1);
  CHECK(f.confidence == MaskConfidence{{1, 0.8}});
  // An opening is in the mask too, but nothing is drawn; glass tints the image.
  CHECK(open.mask.at<std::uint16_t>(240, 320) == 1);
  CHECK(open.depth.at<std::uint16_t>(240, 320) == 15000);
  CHECK(open.rgb.at<cv::Vec3b>(240, 320) == none.rgb.at<cv::Vec3b>(240, 320));
  CHECK(f.rgb.at<cv::Vec3b>(240, 320) != none.rgb.at<cv::Vec3b>(240, 320));
  CHECK(cv::countNonZero(none.mask) == 0);
  CHECK(none.confidence.empty());

  RgbdCameraConfig holes = c;
  holes.glass_depth = GlassDepth::Invalid;
  const RgbdFrame h = RgbdCamera(paneScene(true), holes).render(lookingAlongX());
  CHECK(h.depth.at<std::uint16_t>(240, 320) == 0);
  CHECK(h.mask.at<std::uint16_t>(240, 320) == 1);
  // Openings never block depth.
  CHECK(RgbdCamera(paneScene(false), holes).render(lookingAlongX()).depth.at<std::uint16_t>(240, 320) ==
        15000);
}

TEST_CASE("camera: the frame is solid in depth and absent from the mask") {
  const RgbdCameraConfig c = noiseless();
  const auto T = lookingAlongX();
  const RgbdCamera cam(paneScene(true), c);
  const RgbdFrame f = cam.render(T);
  const cv::Mat z = cam.renderTrueDepth(T);
  // Classify each pixel's ray where it crosses the frame's front face, mid-plane and back face; where
  // all three agree the answer is unambiguous.
  enum Cls { Wall, Frame, Glass };
  const auto classify = [](double y, double zz) {
    const bool in_glass = std::abs(y) <= 0.5 && std::abs(zz) <= 0.4;
    const bool in_outer = std::abs(y) <= 0.55 && std::abs(zz) <= 0.45;
    return in_glass ? Glass : in_outer ? Frame : Wall;
  };
  int frame_pixels = 0, glass_pixels = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d = pixelRay(c, T, u, v);
      Cls cls[3];
      const double xs[3] = {1.98, 2.0, 2.02};
      for (int k = 0; k < 3; ++k) cls[k] = classify(d.y() * xs[k] / d.x(), d.z() * xs[k] / d.x());
      if (cls[0] != cls[1] || cls[1] != cls[2]) continue;
      const float depth = z.at<float>(v, u);
      const int label = f.mask.at<std::uint16_t>(v, u);
      if (cls[1] == Frame) {
        ++frame_pixels;
        CHECK(depth == Approx(1.98).margin(1e-5));
        CHECK(label == 0);
      } else if (cls[1] == Glass) {
        ++glass_pixels;
        CHECK(depth == Approx(3.0).margin(1e-5));
        CHECK(label == 1);
      } else {
        CHECK(depth == Approx(3.0).margin(1e-5));
        CHECK(label == 0);
      }
    }
  CHECK(frame_pixels > 5000);
  CHECK(glass_pixels > 40000);
}

TEST_CASE("camera: a pane's mask is its projected polygon (seeded random panes and poses)") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  RgbdCameraConfig c = noiseless();
  c.intrinsics.width = 320;
  c.intrinsics.height = 240;
  c.intrinsics.fx = c.intrinsics.fy = 260;
  c.intrinsics.cx = 159.5;
  c.intrinsics.cy = 119.5;
  for (int trial = 0; trial < 20; ++trial) {
    Scene s = wallScene(6.0);
    ScenePane p;
    p.frame = 0;  // no frame: nothing but the pane itself in front of the wall
    const int n = 3 + trial % 5;
    const Eigen::Vector3d center(2.5 + U(rng), 0.4 * U(rng), 0.3 * U(rng));
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.6 * U(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                              Eigen::AngleAxisd(0.6 * U(rng), Eigen::Vector3d::UnitY()).toRotationMatrix();
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * (k + 0.3 * U(rng)) / n;
      p.corners.push_back(center + R * Eigen::Vector3d(0, 0.8 * std::cos(a), 0.6 * std::sin(a)));
    }
    s.panes.push_back(p);
    const Eigen::Isometry3d T = randomPose(rng);
    const RgbdFrame f = RgbdCamera(s, c).render(T);
    Polygon2 image;
    for (const auto& q : p.corners) image.push_back(*c.intrinsics.project(T.inverse() * q));
    image = counterClockwise(image);
    int inside = 0, mismatched = 0;
    for (int v = 0; v < c.intrinsics.height; ++v)
      for (int u = 0; u < c.intrinsics.width; ++u) {
        const Eigen::Vector2d px(u, v);
        const bool expected = contains(image, px);
        inside += expected;
        if (expected != (f.mask.at<std::uint16_t>(v, u) == 1) && distanceToBoundary(image, px) > 1e-3)
          ++mismatched;
      }
    INFO("trial " << trial << ", " << inside << " pixels inside");
    CHECK(mismatched == 0);
    CHECK(inside > 100);
  }
}

TEST_CASE("camera: occluders hide the mask; the nearest pane wins") {
  const RgbdCameraConfig c = noiseless();
  Scene s = paneScene(true);
  s.boxes.push_back(
      {Eigen::Vector3d(1.0, -0.05, -0.05), Eigen::Vector3d(1.2, 0.05, 0.05), Eigen::Vector3d(1, 0, 0)});
  ScenePane back;  // a second glass pane behind the first, larger
  back.corners = {{2.5, -1, -1}, {2.5, 1, -1}, {2.5, 1, 1}, {2.5, -1, 1}};
  back.confidence = 0.6;
  back.frame = 0;
  s.panes.push_back(back);
  const RgbdFrame f = RgbdCamera(s, c).render(lookingAlongX());
  CHECK(f.depth.at<std::uint16_t>(240, 320) == 5000);  // the box at 1 m
  CHECK(f.mask.at<std::uint16_t>(240, 320) == 0);
  CHECK(f.mask.at<std::uint16_t>(240, 380) == 1);  // through both panes: the nearer is labelled
  CHECK(f.mask.at<std::uint16_t>(240, 470) == 2);  // only the back pane
  CHECK(f.confidence == MaskConfidence{{1, 0.8}, {2, 0.6}});
  const RgbdFrame one = RgbdCamera(paneScene(true), c).render(lookingAlongX());
  // Two glass panes tint more than one.
  CHECK(cv::norm(f.rgb.at<cv::Vec3b>(240, 380)) != cv::norm(one.rgb.at<cv::Vec3b>(240, 380)));
}

TEST_CASE("camera: an opening hides nothing: the pane seen through it is in the overlap layer") {
  // An opening (no glass) at x = 2 in front of a larger glass pane at x = 2.5: through the opening both
  // are seen, the opening in `mask` and the pane in `mask_overlap`; behind glass nothing is overlapped
  // (the nearer pane wins, as above).
  const RgbdCameraConfig c = noiseless();
  Scene s = paneScene(false);
  ScenePane back;
  back.corners = {{2.5, -1, -1}, {2.5, 1, -1}, {2.5, 1, 1}, {2.5, -1, 1}};
  back.confidence = 0.6;
  back.frame = 0;
  s.panes.push_back(back);
  const RgbdFrame f = RgbdCamera(s, c).render(lookingAlongX());
  CHECK(f.mask.at<std::uint16_t>(240, 380) == 1);          // the opening
  CHECK(f.mask_overlap.at<std::uint16_t>(240, 380) == 2);  // the pane through it
  CHECK(f.mask.at<std::uint16_t>(240, 470) == 2);          // only the back pane
  CHECK(f.mask_overlap.at<std::uint16_t>(240, 470) == 0);
  // Only inside the opening, and over nearly all of it (not where its ray meets the opening's frame).
  CHECK(cv::countNonZero((f.mask_overlap > 0) & (f.mask != 1)) == 0);
  CHECK(cv::countNonZero(f.mask_overlap) > 0.95 * cv::countNonZero(f.mask == 1));
  CHECK(f.confidence == MaskConfidence{{1, 0.8}, {2, 0.6}});
  // Dropped, an instance leaves both layers.
  RgbdCameraConfig d = c;
  d.mask_dropout = 1.0;
  const RgbdFrame none = RgbdCamera(s, d).render(lookingAlongX());
  CHECK(cv::countNonZero(none.mask) == 0);
  CHECK(cv::countNonZero(none.mask_overlap) == 0);
  // Behind glass the nearer pane hides the farther one from the segmenter.
  Scene g = s;
  g.panes[0].glass = true;
  CHECK(cv::countNonZero(RgbdCamera(g, c).render(lookingAlongX()).mask_overlap) == 0);
}

TEST_CASE("camera: depth noise follows sigma(z) = 0.001 + 0.002 z^2 and is seeded") {
  RgbdCameraConfig c;
  const RgbdCamera cam(wallScene(3.0), c);
  const RgbdFrame a = cam.render(lookingAlongX(), 7);
  cv::Mat m = a.depthMetres();
  cv::Scalar mean, stddev;
  cv::meanStdDev(m, mean, stddev);
  const double sigma = 0.001 + 0.002 * 9.0;
  CHECK(mean[0] == Approx(3.0).margin(4 * sigma / std::sqrt(640.0 * 480.0)));
  CHECK(stddev[0] == Approx(sigma).epsilon(0.03));
  CHECK(cv::norm(a.depth, cam.render(lookingAlongX(), 7).depth, cv::NORM_INF) == 0);
  CHECK(cv::norm(a.depth, cam.render(lookingAlongX(), 8).depth, cv::NORM_INF) > 0);
  c.seed = 2;
  CHECK(cv::norm(a.depth, RgbdCamera(wallScene(3.0), c).render(lookingAlongX(), 7).depth, cv::NORM_INF) > 0);
}

TEST_CASE("camera: range limits give invalid depth but RGB still sees") {
  const RgbdCameraConfig c = noiseless();
  const RgbdFrame far = RgbdCamera(wallScene(9.0), c).render(lookingAlongX());
  CHECK(cv::countNonZero(far.depth) == 0);
  const RgbdFrame empty = RgbdCamera(wallScene(-5.0), c).render(lookingAlongX());  // wall behind
  CHECK(far.rgb.at<cv::Vec3b>(240, 320) != empty.rgb.at<cv::Vec3b>(240, 320));
  CHECK(cv::countNonZero(RgbdCamera(wallScene(0.05), c).render(lookingAlongX()).depth) == 0);
  RgbdCameraConfig longer = c;
  longer.max_range = 10.0;
  CHECK(RgbdCamera(wallScene(9.0), longer).render(lookingAlongX()).depth.at<std::uint16_t>(240, 320) ==
        45000);
}

TEST_CASE("camera: mask dropout and edge noise are seeded perturbations") {
  RgbdCameraConfig c = noiseless();
  c.intrinsics = {60, 60, 31.5, 23.5, 64, 48};
  c.mask_dropout = 1.0;
  const RgbdFrame all_dropped = RgbdCamera(paneScene(true), c).render(lookingAlongX());
  CHECK(cv::countNonZero(all_dropped.mask) == 0);
  CHECK(all_dropped.confidence.empty());
  c.mask_dropout = 0.5;
  const RgbdCamera half(paneScene(true), c);
  int kept = 0;
  for (std::uint64_t i = 0; i < 400; ++i) kept += !half.render(lookingAlongX(), i).confidence.empty();
  CHECK(kept > 150);
  CHECK(kept < 250);

  RgbdCameraConfig e = noiseless();
  e.mask_edge_noise = 3.0;
  const cv::Mat clean = RgbdCamera(paneScene(true), noiseless()).render(lookingAlongX()).mask;
  const cv::Mat noisy = RgbdCamera(paneScene(true), e).render(lookingAlongX(), 1).mask;
  CHECK(cv::norm(clean, noisy, cv::NORM_L1) > 0);
  CHECK(std::abs(cv::countNonZero(noisy) - cv::countNonZero(clean)) < 0.05 * cv::countNonZero(clean));
  // Pixels more than the amplitude away from an edge keep their label.
  cv::Mat eroded, dilated;
  const cv::Mat kernel = cv::Mat::ones(9, 9, CV_8U);
  cv::Mat bin = clean > 0;
  cv::erode(bin, eroded, kernel);
  cv::dilate(bin, dilated, kernel);
  CHECK(cv::countNonZero(eroded & (noisy == 0)) == 0);
  CHECK(cv::countNonZero(~dilated & (noisy > 0)) == 0);
}

TEST_CASE("camera: configuration is validated") {
  RgbdCameraConfig c;
  c.max_range = 20.0;
  CHECK_THROWS_WITH(RgbdCamera(wallScene(3), c),
                    "RgbdCameraConfig.max_range times depth_scale must fit 16 bits (<= 65535) (got 20)");
  c = RgbdCameraConfig{};
  c.mask_dropout = -0.1;
  CHECK_THROWS_WITH(RgbdCamera(wallScene(3), c),
                    "RgbdCameraConfig.mask_dropout must be in [0, 1] (got -0.1)");
  c = RgbdCameraConfig{};
  c.intrinsics.fx = 0;
  CHECK_THROWS_WITH(RgbdCamera(wallScene(3), c), "PinholeIntrinsics.fx must be finite and > 0 px (got 0)");
  Scene bad = paneScene();
  bad.panes[0].confidence = 2;
  CHECK_THROWS_WITH(RgbdCamera(bad), "panes[0].confidence: must be in [0, 1] (got 2)");
}

TEST_CASE("camera: without RGB shading depth, mask and confidences are the same; rgb is empty") {
  RgbdCameraConfig c;
  c.mask_edge_noise = 2.0;  // every stream of the camera's noise in play
  c.mask_dropout = 0.2;
  RgbdCameraConfig no_rgb = c;
  no_rgb.render_rgb = false;
  const Scene s = paneScene(true);
  for (std::uint64_t frame = 0; frame < 5; ++frame) {
    const RgbdFrame a = RgbdCamera(s, c).render(lookingAlongX(), frame);
    const RgbdFrame b = RgbdCamera(s, no_rgb).render(lookingAlongX(), frame);
    CHECK(!a.rgb.empty());
    CHECK(b.rgb.empty());
    CHECK(cv::norm(a.depth, b.depth, cv::NORM_INF) == 0);
    CHECK(cv::norm(a.mask, b.mask, cv::NORM_INF) == 0);
    CHECK(a.confidence == b.confidence);
  }
}

TEST_CASE("camera: the tiled tracer equals one ray cast per pixel (seeded random boxes, framed panes, poses)") {
  // The tracer bins solids into tiles and skips those its per-tile depth bound puts behind a nearer hit;
  // a brute-force cast per pixel over every solid and pane is the truth it must reproduce.
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> U(-1, 1);
  Scene s;
  s.name = "clutter";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-6, -6, -6), Eigen::Vector3d(6, 6, 6));
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d c(5 * U(rng), 5 * U(rng), 5 * U(rng));
    const Eigen::Vector3d h(0.05 + 1.5 * std::fabs(U(rng)), 0.05 + 1.5 * std::fabs(U(rng)),
                            0.05 + 1.5 * std::fabs(U(rng)));
    s.boxes.push_back({c - h, c + h, Eigen::Vector3d::Constant(0.5)});
  }
  for (int i = 0; i < 6; ++i) {  // tilted quads: their frames are general (not axis-aligned) solids
    const Eigen::Vector3d c(4 * U(rng), 4 * U(rng), 4 * U(rng));
    const Eigen::Vector3d a = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const Eigen::Vector3d b = a.cross(Eigen::Vector3d(U(rng), U(rng), U(rng))).normalized();
    ScenePane p;
    p.corners = {c - 0.6 * a - 0.4 * b, c + 0.6 * a - 0.4 * b, c + 0.6 * a + 0.4 * b, c - 0.6 * a + 0.4 * b};
    p.glass = i % 2 == 0;
    p.frame = 0.08;
    s.panes.push_back(p);
  }
  RgbdCameraConfig c = noiseless();
  c.intrinsics = PinholeIntrinsics{};
  c.intrinsics.width = 320;
  c.intrinsics.height = 240;
  c.intrinsics.cx = 159.5;
  c.intrinsics.cy = 119.5;
  c.intrinsics.fx = c.intrinsics.fy = 168.0;
  c.max_range = 13.0;  // 65535 / 5000 per metre
  c.glass_depth = GlassDepth::SeeThrough;
  const RgbdCamera cam(s, c);
  const SceneRaycaster rc(s);
  long compared = 0, hits = 0, labelled = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Vector3d eye(4 * U(rng), 4 * U(rng), 4 * U(rng));
    const Eigen::Isometry3d T = lookAt(eye, eye + Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized());
    const cv::Mat z = cam.renderTrueDepth(T);
    const RgbdFrame f = cam.render(T);
    for (int v = 0; v < c.intrinsics.height; ++v)
      for (int u = 0; u < c.intrinsics.width; ++u) {
        const Eigen::Vector3d d = pixelRay(c, T, u, v);
        const OpaqueHit hit = rc.castOpaque(T.translation(), d);
        const double expected = hit.hit() && hit.t >= c.min_range && hit.t <= c.max_range ? hit.t : 0.0;
        const float got = z.at<float>(v, u);
        if (std::fabs(got - expected) > 1e-5 * (1 + expected)) {
          FAIL_CHECK("pixel (" << u << ", " << v << ") of pose " << trial << ": traced " << got
                               << " m, cast " << expected << " m");
        }
        const auto pane = rc.castPane(T.translation(), d, 0.0, hit.t);
        const int label = pane ? pane->pane + 1 : 0;
        if (f.mask.at<std::uint16_t>(v, u) != label) {
          FAIL_CHECK("pixel (" << u << ", " << v << ") of pose " << trial << ": mask "
                               << f.mask.at<std::uint16_t>(v, u) << ", cast " << label);
        }
        ++compared;
        hits += expected > 0;
        labelled += label > 0;
      }
  }
  CHECK(compared == 12L * 320 * 240);
  CHECK(hits > compared / 4);  // the poses look into the clutter
  CHECK(labelled > 1000);      // and see panes
}
