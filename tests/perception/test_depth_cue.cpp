#include "glassnav/error.hpp"
#include "glassnav/perception/depth_cue_segmenter.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "synthetic_views.hpp"

#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

using namespace glassnav;
using test::SynthPane;

namespace {

double maskIou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

cv::Mat labelMask(const RgbdFrame& f, int label) {
  return f.mask == label;
}

}  // namespace

TEST_CASE("depth cue: a framed pane with background behind it is proposed") {
  SynthPane pane;
  test::SynthOptions o;
  o.wall = true;
  o.noise_sigma = 0.001;
  o.noise_quadratic = 0.002;
  const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0.2, 1.3}, pane.center), o);
  DepthCueSegmenter seg(o.intrinsics);
  CHECK(seg.name() == "depth-cue");
  const auto inst = seg.segment(f);
  REQUIRE(inst.size() == 1);
  CHECK(maskIou(inst[0].mask, labelMask(f, 1)) > 0.97);
  CHECK(inst[0].confidence >= 0.8);
  CHECK(inst[0].confidence <= 1.0);
  CHECK(inst[0].box == cv::boundingRect(inst[0].mask));
  // And the detector turns it into the pane.
  GlassDetector det{o.intrinsics};
  const auto out = det.detect(f, inst);
  REQUIRE(out.surfaces.size() == 1);
  CHECK((out.surfaces[0].centroid - pane.center).norm() < 0.02);
}

TEST_CASE("depth cue: glass that returns no depth, two panes, a frame without a wall") {
  SECTION("invalid depth on the glass") {
    SynthPane pane;
    pane.glass_depth_invalid = true;
    test::SynthOptions o;
    o.wall = true;
    const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), o);
    const auto inst = DepthCueSegmenter(o.intrinsics).segment(f);
    REQUIRE(inst.size() == 1);
    CHECK(maskIou(inst[0].mask, labelMask(f, 1)) > 0.97);
  }
  SECTION("two panes in one wall") {
    SynthPane a, b;
    a.center = {3, 0.6, 1.2};
    b.center = {3, -0.6, 1.2};
    test::SynthOptions o;
    o.wall = true;
    const RgbdFrame f = test::renderSynthetic({a, b}, test::lookAtPose({0, 0, 1.2}, {3, 0, 1.2}), o);
    const auto inst = DepthCueSegmenter(o.intrinsics).segment(f);
    REQUIRE(inst.size() == 2);
    const double best_a =
        std::max(maskIou(inst[0].mask, labelMask(f, 1)), maskIou(inst[1].mask, labelMask(f, 1)));
    const double best_b =
        std::max(maskIou(inst[0].mask, labelMask(f, 2)), maskIou(inst[1].mask, labelMask(f, 2)));
    CHECK(best_a > 0.97);
    CHECK(best_b > 0.97);
  }
  SECTION("a free-standing frame") {
    SynthPane pane;
    pane.frame = 0.08;
    test::SynthOptions o;  // background plane behind, no wall
    const RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, pane.center), o);
    const auto inst = DepthCueSegmenter(o.intrinsics).segment(f);
    REQUIRE(inst.size() == 1);
    CHECK(maskIou(inst[0].mask, labelMask(f, 1)) > 0.97);
  }
}

TEST_CASE("depth cue: walls, objects in front of walls and non-planar rims are not glass") {
  const PinholeIntrinsics k;
  RgbdFrame f;
  f.depth_scale = 1000;
  f.depth = cv::Mat(k.height, k.width, CV_16UC1, cv::Scalar(3000));  // a wall at 3 m
  DepthCueSegmenter seg(k);
  CHECK(seg.segment(f).empty());
  // A box 1 m in front of the wall: nearer than its surroundings, so not enclosed.
  f.depth(cv::Rect(200, 150, 200, 150)).setTo(2000);
  CHECK(seg.segment(f).empty());
  // A hole whose rim spans two planes meeting at a corner: not a planar frame.
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double z = u < 320 ? 2.0 + 0.01 * u : 5.2 - 0.01 * (u - 320);
      f.depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(z * 1000);
    }
  f.depth(cv::Rect(250, 150, 140, 150)).setTo(0);
  CHECK(seg.segment(f).empty());
  CHECK(seg.stats().rejected_candidates >= 1);
  CHECK(seg.stats().frames == 3);
}

TEST_CASE("depth cue: bad input and config") {
  const PinholeIntrinsics k;
  DepthCueSegmenter seg(k);
  RgbdFrame f;
  CHECK_THROWS_WITH(seg.segment(f), "DepthCueSegmenter: depth image is empty");
  f.depth = cv::Mat::zeros(10, 10, CV_16UC1);
  CHECK_THROWS_WITH(seg.segment(f), "DepthCueSegmenter: depth image is 10x10 but the camera is 640x480");
  f.depth = cv::Mat::zeros(k.height, k.width, CV_8UC1);
  CHECK_THROWS_WITH(seg.segment(f),
                    Catch::StartsWith("DepthCueSegmenter: depth must be CV_16UC1 or CV_32FC1"));
  // All invalid: one invalid piece with no valid neighbour, never enclosed.
  f.depth = cv::Mat::zeros(k.height, k.width, CV_16UC1);
  CHECK(seg.segment(f).empty());
  DepthCueConfig c;
  c.min_enclosure = 0;
  CHECK_THROWS_WITH(DepthCueSegmenter(k, c), "DepthCueConfig.min_enclosure must be in (0, 1] (got 0)");
}
