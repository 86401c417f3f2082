#include "glassnav/error.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/perception/yolo_seg.hpp"
#include "synthetic_views.hpp"

#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace glassnav;

namespace {

// Synthetic YOLOv8-seg tensors: output0 [1, 4 + nc + 32, n], output1 [1, 32, mh, mw].
struct Tensors {
  int nc, n;
  cv::Mat out0, out1;
  Tensors(int nc_, int n_, int mh, int mw) : nc(nc_), n(n_) {
    const int s0[] = {1, 4 + nc + 32, n};
    out0 = cv::Mat(3, s0, CV_32F, cv::Scalar(0));
    const int s1[] = {1, 32, mh, mw};
    out1 = cv::Mat(4, s1, CV_32F, cv::Scalar(0));
  }
  float& at(int row, int anchor) { return out0.ptr<float>()[row * n + anchor]; }
  float& proto(int k, int y, int x) { return out1.ptr<float>()[(k * out1.size[2] + y) * out1.size[3] + x]; }
  void anchor(int a, float cx, float cy, float w, float h, std::vector<float> scores, float coeff0) {
    at(0, a) = cx, at(1, a) = cy, at(2, a) = w, at(3, a) = h;
    for (int c = 0; c < nc; ++c) at(4 + c, a) = scores[static_cast<size_t>(c)];
    at(4 + nc, a) = coeff0;
  }
};

cv::Rect near(const cv::Rect& r, int tol) {
  return cv::Rect(r.x - tol, r.y - tol, r.width + 2 * tol, r.height + 2 * tol);
}

}  // namespace

TEST_CASE("letterbox: Ultralytics geometry, grey padding") {
  const Letterbox a = Letterbox::compute({640, 480}, {640, 640});
  CHECK(a.scale == 1.0);
  CHECK(a.resized_width == 640);
  CHECK(a.resized_height == 480);
  CHECK(a.pad_left == 0);
  CHECK(a.pad_top == 80);
  const Letterbox b = Letterbox::compute({160, 80}, {64, 64});
  CHECK(b.scale == Approx(0.4));
  CHECK(b.resized_height == 32);
  CHECK(b.pad_top == 16);
  CHECK(b.toOriginal({32, 32}).x == Approx(80));
  CHECK(b.toOriginal({32, 32}).y == Approx(40));
  const Letterbox odd = Letterbox::compute({100, 99}, {64, 64});
  CHECK(odd.resized_height == 63);
  CHECK(odd.pad_top == 0);  // round(0.5 − 0.1): the odd pixel goes to the bottom
  cv::Mat img(80, 160, CV_8UC3, cv::Scalar(0, 0, 255));
  const cv::Mat lb = letterboxImage(img, b);
  CHECK(lb.size() == cv::Size(64, 64));
  CHECK(lb.at<cv::Vec3b>(0, 0) == cv::Vec3b(114, 114, 114));
  CHECK(lb.at<cv::Vec3b>(32, 32) == cv::Vec3b(0, 0, 255));
  CHECK_THROWS_AS(Letterbox::compute({0, 10}, {64, 64}), Error);
  CHECK_THROWS_WITH(letterboxImage(cv::Mat(10, 10, CV_8UC1), b),
                    Catch::StartsWith("letterboxImage: expected"));
}

TEST_CASE("decode: candidates, class argmax, NMS, masks cropped to boxes and mapped back") {
  // 64 × 64 input of a 128 × 64 image: scale 0.5, 16 px padding above and below.
  const Letterbox lb = Letterbox::compute({128, 64}, {64, 64});
  REQUIRE(lb.pad_top == 16);
  Tensors t(2, 6, 16, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) t.proto(0, y, x) = x < 8 ? 10.f : -10.f;  // glass on the left half
  t.anchor(0, 20, 30, 16, 12, {0.9f, 0.1f}, 1.f);                          // kept
  t.anchor(1, 21, 30, 16, 12, {0.8f, 0.1f}, 1.f);                          // overlaps 0: suppressed
  t.anchor(2, 10, 40, 8, 8, {0.85f, 0.95f}, 1.f);                          // another class wins
  t.anchor(3, 10, 20, 8, 8, {0.7f, 0.1f}, 1.f);                            // below τ_s
  t.anchor(4, 48, 30, 8, 8, {0.88f, 0.1f}, 1.f);                           // right half: mask empty
  t.anchor(5, 8, 24, 8, 8, {0.76f, 0.0f}, 1.f);                            // kept, second
  const auto d = decodeYoloSeg(t.out0, t.out1, lb, YoloSegConfig{});
  CHECK(d.candidates == 4);
  CHECK(d.suppressed == 1);
  CHECK(d.empty_masks == 1);
  REQUIRE(d.instances.size() == 2);
  const auto& a = d.instances[0];
  CHECK(a.confidence == Approx(0.9));
  CHECK(a.label == 0);
  CHECK(a.mask.size() == cv::Size(128, 64));
  CHECK(a.mask.type() == CV_8UC1);
  // Box x 12..28, y 24..36 in the input → x 24..56, y 16..40 in the original.
  const cv::Rect expect(24, 16, 32, 24);
  CHECK((a.box & near(expect, 1)) == a.box);
  CHECK((expect & near(a.box, 1)) == expect);
  CHECK(a.mask.at<std::uint8_t>(28, 40) == 255);
  CHECK(a.mask.at<std::uint8_t>(28, 60) == 0);
  CHECK(d.instances[1].confidence == Approx(0.76));

  YoloSegConfig max1;
  max1.max_detections = 1;
  const auto one = decodeYoloSeg(t.out0, t.out1, lb, max1);
  CHECK(one.instances.size() == 1);
  CHECK(one.suppressed == 3);
  YoloSegConfig other_class;
  other_class.glass_class_id = 1;
  CHECK(decodeYoloSeg(t.out0, t.out1, lb, other_class).candidates == 1);
}

TEST_CASE("decode: unknown layouts raise glassnav::Error naming the shapes") {
  const Letterbox lb = Letterbox::compute({64, 64}, {64, 64});
  Tensors t(2, 4, 16, 16);
  cv::Mat flat(38, 4, CV_32F, cv::Scalar(0));
  CHECK_THROWS_WITH(
      decodeYoloSeg(flat, t.out1, lb, {}),
      Catch::StartsWith("YOLOv8-seg: unknown output layout: output0 [38, 4], output1 [1, 32, 16, 16]"));
  // [1, N, C] (transposed): 4 − 4 − 32 classes.
  const int st[] = {1, 4, 38};
  cv::Mat transposed(3, st, CV_32F, cv::Scalar(0));
  CHECK_THROWS_WITH(decodeYoloSeg(transposed, t.out1, lb, {}),
                    Catch::Contains("gives -32 classes with 32 mask"));
  YoloSegConfig three;
  three.num_classes = 3;
  CHECK_THROWS_WITH(decodeYoloSeg(t.out0, t.out1, lb, three), Catch::Contains("gives 2 classes"));
  YoloSegConfig cls;
  cls.glass_class_id = 2;
  CHECK_THROWS_WITH(decodeYoloSeg(t.out0, t.out1, lb, cls),
                    "YOLOv8-seg: glass_class_id 2 but the model has 2 classes");
  cv::Mat ints;
  t.out0.convertTo(ints, CV_32S);
  CHECK_THROWS_AS(decodeYoloSeg(ints, t.out1, lb, {}), Error);
  YoloSegConfig bad;
  bad.nms_iou_threshold = 0;
  CHECK_THROWS_WITH(decodeYoloSeg(t.out0, t.out1, lb, bad),
                    "YoloSegConfig.nms_iou_threshold must be in (0, 1] (got 0)");
}

#ifdef GLASSNAV_TINY_YOLO_DIR
namespace {
const std::filesystem::path kModels = GLASSNAV_TINY_YOLO_DIR;

YoloSegConfig tinyConfig() {
  YoloSegConfig c;
  c.input_width = c.input_height = 160;
  return c;
}
}  // namespace

TEST_CASE("tiny YOLOv8-seg through cv::dnn: detections follow the image") {
  YoloSegSegmenter seg(kModels / "tiny_yolov8_seg.onnx", tinyConfig());
  CHECK(seg.name() == "yolo-seg");
  // Square image: a blue (glass) square top-left, then bottom-right, then a red one.
  cv::Mat a(320, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(a, cv::Rect(40, 60, 80, 60), cv::Scalar(255, 0, 0), cv::FILLED);
  cv::Mat b(320, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(b, cv::Rect(200, 180, 100, 100), cv::Scalar(255, 0, 0), cv::FILLED);
  cv::Mat red(320, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(red, cv::Rect(40, 60, 80, 60), cv::Scalar(0, 0, 255), cv::FILLED);
  const auto da = seg.segmentImage(a), db = seg.segmentImage(b), dr = seg.segmentImage(red);
  REQUIRE(da.instances.size() == 1);
  REQUIRE(db.instances.size() == 1);
  CHECK(dr.instances.empty());
  CHECK(da.instances[0].confidence >= 0.75);
  // Masks are the blue pixels of the cell at prototype resolution (8 original px here).
  CHECK((da.instances[0].box & near(cv::Rect(40, 60, 80, 60), 8)) == da.instances[0].box);
  CHECK((cv::Rect(48, 68, 64, 44) & da.instances[0].box) == cv::Rect(48, 68, 64, 44));
  CHECK((db.instances[0].box & near(cv::Rect(200, 180, 100, 100), 8)) == db.instances[0].box);
  CHECK(da.instances[0].box != db.instances[0].box);
  CHECK(seg.stats().frames == 3);
}

TEST_CASE("tiny YOLOv8-seg: a non-square image goes through the letterbox and back") {
  YoloSegSegmenter seg(kModels / "tiny_yolov8_seg.onnx", tinyConfig());
  // 640 × 320 → scale 0.25, 40 px of grey above and below, which is never glass.
  cv::Mat img(320, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Rect glass(360, 180, 240, 120);  // in the bottom-right cell (input y > 80 ⇔ original y > 160)
  cv::rectangle(img, glass, cv::Scalar(255, 0, 0), cv::FILLED);
  const auto d = seg.segmentImage(img);
  REQUIRE(d.instances.size() == 1);
  const auto& m = d.instances[0];
  CHECK(m.mask.size() == img.size());
  CHECK((m.box & near(glass, 16)) == m.box);
  CHECK((cv::Rect(376, 196, 208, 88) & m.box) == cv::Rect(376, 196, 208, 88));
}

TEST_CASE("tiny YOLOv8-seg feeds the detector: one surface for a blue pane") {
  test::SynthPane pane;
  pane.center = {3, 1.0, 1.9};  // inside the upper-left cell of the tiny model
  pane.width = 1.4;
  pane.height = 1.0;
  test::SynthOptions o;
  o.wall = true;
  RgbdFrame f = test::renderSynthetic({pane}, test::lookAtPose({0, 0, 1.2}, {3, 0, 1.2}), o);
  f.rgb.setTo(cv::Scalar(40, 40, 40));
  f.rgb.setTo(cv::Scalar(255, 0, 0), f.mask > 0);
  YoloSegSegmenter seg(kModels / "tiny_yolov8_seg.onnx", tinyConfig());
  const auto inst = seg.segment(f);
  REQUIRE(inst.size() == 1);
  GlassDetector det{PinholeIntrinsics{}};
  const auto out = det.detect(f, inst);
  REQUIRE(out.surfaces.size() == 1);
  CHECK((out.surfaces[0].centroid - pane.center).norm() < 0.1);
  CHECK(unsignedAngle(out.surfaces[0].normal, pane.normal) < 2.0 * M_PI / 180);
}

TEST_CASE("YOLO model files: missing, empty, corrupt, wrong layout") {
  const auto dir = std::filesystem::temp_directory_path() / "glassnav_test_yolo_files";
  std::filesystem::create_directories(dir);
  CHECK_THROWS_WITH(YoloSegSegmenter(dir / "missing.onnx"), Catch::Contains("does not exist"));
  { std::ofstream(dir / "empty.onnx"); }
  CHECK_THROWS_WITH(YoloSegSegmenter(dir / "empty.onnx"), Catch::EndsWith("empty.onnx' is empty"));
  {
    std::ofstream f(dir / "corrupt.onnx", std::ios::binary);
    for (int i = 0; i < 1000; ++i) f.put(static_cast<char>((i * 7919) & 0xff));
  }
  CHECK_THROWS_WITH(YoloSegSegmenter(dir / "corrupt.onnx"), Catch::Contains("cannot read ONNX model"));
  CHECK_THROWS_WITH(YoloSegSegmenter(kModels / "tiny_yolov8_seg_transposed.onnx", tinyConfig()),
                    Catch::Contains("unknown output layout: output0 [1, 4, 38]"));
  CHECK_THROWS_WITH(YoloSegSegmenter(kModels / "tiny_yolov8_seg_one_output.onnx", tinyConfig()),
                    Catch::Contains("has 1 outputs; a YOLOv8-seg export has 2"));
  // A wrong input size is reported as such.
  CHECK_THROWS_WITH(YoloSegSegmenter(kModels / "tiny_yolov8_seg.onnx"),
                    Catch::Contains("the model's input size?"));
  YoloSegSegmenter ok(kModels / "tiny_yolov8_seg.onnx", tinyConfig());
  RgbdFrame grey;
  grey.rgb = cv::Mat(10, 10, CV_8UC1);
  CHECK_THROWS_WITH(ok.segment(grey),
                    Catch::StartsWith("YoloSegSegmenter: colour image must be non-empty CV_8UC3"));
  std::filesystem::remove_all(dir);
}
#endif
