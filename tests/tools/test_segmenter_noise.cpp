// SegmenterNoise: off changes nothing; on, it is seeded, grows/shrinks and jitters masks, misses frames
// and places its confident false positives only on opaque regions without glass.
#include "glassnav/error.hpp"
#include "glassnav/sim/segmenter_noise.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;

namespace {

// 640x480: a glass pane (label 1) in the middle, valid depth (an opaque wall) on the left half only.
struct Frame {
  cv::Mat labels = cv::Mat::zeros(480, 640, CV_16UC1);
  cv::Mat depth = cv::Mat::zeros(480, 640, CV_16UC1);
  Frame() {
    labels(cv::Rect(260, 140, 120, 200)).setTo(1);
    depth(cv::Rect(0, 0, 320, 480)).setTo(10000);
  }
  std::vector<GlassInstance> instances() const { return instancesFromLabels(labels, {}); }
};

}  // namespace

TEST_CASE("segmenter noise: off by default, instances unchanged") {
  Frame f;
  SegmenterNoise noise;
  const auto out = noise.apply(f.instances(), f.labels, f.depth);
  REQUIRE(out.size() == 1);
  CHECK(cv::countNonZero(out[0].mask != f.instances()[0].mask) == 0);
  CHECK(out[0].confidence == 1.0);
  CHECK(noise.stats().frames == 0);
}

TEST_CASE("segmenter noise: seeded errors of a real segmenter") {
  Frame f;
  SegmenterNoiseConfig c;
  c.enabled = true;
  c.seed = 3;
  SegmenterNoise a(c), b(c);
  const int exact = cv::countNonZero(f.instances()[0].mask);
  int grown = 0, shrunk = 0, kept = 0;
  for (int i = 0; i < 200; ++i) {
    const auto x = a.apply(f.instances(), f.labels, f.depth);
    const auto y = b.apply(f.instances(), f.labels, f.depth);
    REQUIRE(x.size() == y.size());  // same seed, same errors
    for (std::size_t k = 0; k < x.size(); ++k) {
      CHECK(cv::countNonZero(x[k].mask != y[k].mask) == 0);
      CHECK(x[k].confidence == y[k].confidence);
      if (x[k].label >= 1000) {  // a false positive: on the wall, off the glass, confident
        CHECK(cv::countNonZero(f.labels(x[k].box)) == 0);
        CHECK(x[k].box.x + x[k].box.width <= 320);
        CHECK(x[k].confidence >= 0.7);
        continue;
      }
      ++kept;
      const int n = cv::countNonZero(x[k].mask);
      grown += n > exact * 1.02, shrunk += n < exact * 0.98;
      CHECK(x[k].confidence <= 1.0);
    }
  }
  const SegmenterNoiseStats& s = a.stats();
  CHECK(s.frames == 200);
  CHECK(s.missed_frames >= 15);  // 15 % of 200 = 30
  CHECK(s.missed_frames <= 50);
  CHECK(s.false_positives >= 12);  // 12 % of 200 = 24
  CHECK(s.false_positives <= 40);
  CHECK(kept + static_cast<int>(s.missed_frames) == 200);
  CHECK(grown > 40);
  CHECK(shrunk > 40);
}

TEST_CASE("segmenter noise: fields are validated") {
  SegmenterNoiseConfig c;
  c.max_grow = -1;
  CHECK_THROWS_WITH(c.validate(), "SegmenterNoiseConfig.max_grow must be in [0, 64] px (got -1)");
  c = {};
  c.miss_rate = 1.5;
  CHECK_THROWS_WITH(c.validate(), "SegmenterNoiseConfig.miss_rate must be in [0, 1] (got 1.5)");
  c = {};
  c.false_positive_confidence_max = 0.5;
  CHECK_THROWS_WITH(c.validate(),
                    "SegmenterNoiseConfig.false_positive_confidence_max must be in "
                    "[false_positive_confidence_min, 1] (got 0.5)");
  c = {};
  c.false_positive_max_size = 10;
  CHECK_THROWS_WITH(c.validate(),
                    "SegmenterNoiseConfig.false_positive_max_size must be >= "
                    "false_positive_min_size (got 10)");
  c = {};
  c.enabled = true;
  SegmenterNoise n(c);
  CHECK_THROWS_WITH(n.apply({}, cv::Mat::zeros(10, 10, CV_8UC1), cv::Mat::zeros(20, 10, CV_16UC1)),
                    "SegmenterNoise: label image is 10x10 but depth is 10x20");
}
