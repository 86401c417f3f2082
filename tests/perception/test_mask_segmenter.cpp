#include "glassnav/error.hpp"
#include "glassnav/perception/glass_segmenter.hpp"

#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

using namespace glassnav;

TEST_CASE("mask segmenter: one instance per label with its box and confidence") {
  RgbdFrame f;
  f.rgb = cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(0));
  f.depth = cv::Mat::zeros(120, 160, CV_16UC1);
  f.mask = cv::Mat::zeros(120, 160, CV_16UC1);
  f.mask(cv::Rect(10, 20, 30, 40)).setTo(3);
  f.mask(cv::Rect(100, 0, 60, 10)).setTo(1);
  f.confidence = {{3, 0.8}};
  MaskSegmenter seg;
  const auto inst = seg.segment(f);
  REQUIRE(inst.size() == 2);
  CHECK(inst[0].label == 1);
  CHECK(inst[0].box == cv::Rect(100, 0, 60, 10));
  CHECK(inst[0].confidence == 1.0);
  CHECK(cv::countNonZero(inst[0].mask) == 600);
  CHECK(inst[1].label == 3);
  CHECK(inst[1].box == cv::Rect(10, 20, 30, 40));
  CHECK(inst[1].confidence == 0.8);
  CHECK(inst[1].mask.type() == CV_8UC1);
  CHECK(inst[1].mask.at<std::uint8_t>(20, 10) == 255);
  CHECK(touchesBorder(inst[0].mask, inst[0].box));
  CHECK_FALSE(touchesBorder(inst[1].mask, inst[1].box));
  CHECK(seg.stats().instances == 2);
  CHECK(seg.name() == "masks");
}

TEST_CASE("mask segmenter: 8-bit labels, no mask, bad masks") {
  cv::Mat labels = cv::Mat::zeros(50, 50, CV_8UC1);
  cv::circle(labels, {25, 25}, 10, cv::Scalar(2), -1);
  const auto inst = instancesFromLabels(labels, {});
  REQUIRE(inst.size() == 1);
  CHECK(inst[0].label == 2);
  CHECK(inst[0].box == cv::Rect(15, 15, 21, 21));

  MaskSegmenter seg;
  RgbdFrame none;
  none.rgb = cv::Mat(50, 50, CV_8UC3);
  CHECK(seg.segment(none).empty());
  CHECK(seg.stats().frames_without_mask == 1);

  RgbdFrame colour;
  colour.mask = cv::Mat::zeros(50, 50, CV_8UC3);
  CHECK_THROWS_WITH(seg.segment(colour), Catch::StartsWith("instance mask must be CV_8UC1 or CV_16UC1"));
  RgbdFrame depth_size;
  depth_size.mask = cv::Mat::zeros(50, 50, CV_16UC1);
  depth_size.depth = cv::Mat::zeros(40, 50, CV_16UC1);
  CHECK_THROWS_WITH(seg.segment(depth_size), "MaskSegmenter: mask is 50x50 but the depth image is 50x40");
  RgbdFrame bad_conf;
  bad_conf.mask = labels;
  bad_conf.confidence = {{2, 1.5}};
  CHECK_THROWS_WITH(seg.segment(bad_conf),
                    "MaskSegmenter: confidence of label 2 must be in [0, 1] (got 1.5)");
}

TEST_CASE("touchesBorder honours the margin") {
  cv::Mat m = cv::Mat::zeros(20, 20, CV_8UC1);
  m(cv::Rect(2, 5, 5, 5)).setTo(255);
  const cv::Rect box(2, 5, 5, 5);
  CHECK_FALSE(touchesBorder(m, box, 1));
  CHECK_FALSE(touchesBorder(m, box, 2));
  CHECK(touchesBorder(m, box, 3));
}
