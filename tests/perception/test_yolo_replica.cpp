// YOLOv8n-seg replicas (scripts/make_yolov8_seg_replica.py): the Ultralytics export op for op, at opsets 12,
// 17, 18 and 19, 1 and 80 classes, 640x640, seeded weights. glassnav's loader must run each on OpenCV 4.6 and
// return what the generator's own numpy forward pass computed: the detections' boxes within 1e-3 px and
// scores within 1e-5 (every anchor within 5e-3 px / 5e-5), masks with IoU >= 0.99, and the same
// detections on the crafted image.
#ifdef GLASSNAV_YOLO_REPLICA_DIR

#include "glassnav/error.hpp"
#include "glassnav/perception/yolo_seg.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>

using namespace glassnav;

namespace {

const std::filesystem::path kDir = GLASSNAV_YOLO_REPLICA_DIR;

std::vector<int> replicaClassCounts() {
  std::vector<int> out;
  std::stringstream ss(GLASSNAV_YOLO_REPLICAS);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(std::stoi(item));
  return out;
}

nlohmann::json readMeta(const std::string& name) {
  std::ifstream in(kDir / (name + ".json"));
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

std::vector<float> readFloats(const std::filesystem::path& file, std::size_t count) {
  std::vector<float> v(count);
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(count * sizeof(float)));
  REQUIRE(static_cast<std::size_t>(in.gcount()) == count * sizeof(float));
  return v;
}

double replicaMaskIou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

}  // namespace

TEST_CASE("YOLOv8n-seg replicas: every opset and class count equals the numpy forward pass") {
  for (int nc : replicaClassCounts()) {
    const std::string name = "yolov8n_seg_nc" + std::to_string(nc);
    const nlohmann::json meta = readMeta(name);
    const int channels = 4 + nc + 32, n = 8400;
    const auto expected0 = readFloats(kDir / (name + ".output0.f32"), static_cast<std::size_t>(channels) * n);
    const cv::Mat image = cv::imread((kDir / (name + ".ppm")).string());
    REQUIRE(image.size() == cv::Size(640, 640));
    for (int opset : {12, 17, 18, 19}) {
      DYNAMIC_SECTION(name << " opset " << opset) {
        YoloSegConfig cfg;
        cfg.num_classes = nc;
        cfg.confidence_threshold = meta.at("confidence_threshold").get<double>();
        YoloSegSegmenter seg(kDir / (name + "_op" + std::to_string(opset) + ".onnx"), cfg);
        const YoloSegModelInfo& info = seg.modelInfo();
        // 8 C2f halves, the head's [64, nc], dist2bbox's [2, 2]; from opset 18 the equal ones carry
        // num_outputs, which OpenCV 4.6 runs as written
        CHECK(info.splits_to_slices == (opset >= 18 ? 1 : 10));
        CHECK(info.constants_expanded == 1);  // the strides [1, N]; the anchors are [1, 2, N] already
        CHECK(info.head_checked);
        const YoloSegTensors t = seg.infer(image);
        REQUIRE(t.output0.total() == expected0.size());
        double box_err = 0, score_err = 0, coef_err = 0;
        for (int k = 0; k < channels; ++k)
          for (int a = 0; a < n; ++a) {
            const std::size_t i = static_cast<std::size_t>(k) * n + a;
            const double e = std::abs(t.output0.ptr<float>()[i] - expected0[i]);
            double& worst = k < 4 ? box_err : k < 4 + nc ? score_err : coef_err;
            worst = std::max(worst, e);
          }
        std::printf(
            "replica %s opset %d: max |box error| %.3g px, |score error| %.3g, |coefficient error| %.3g,"
            " head check %.3g px / %.3g\n",
            name.c_str(), opset, box_err, score_err, coef_err, info.head_box_error, info.head_score_error);
        // Over all 8400 anchors the float32 network differs from float64 numpy by rounding alone, which this
        // random-weight replica amplifies to ~1e-3 px: bounded at 5x the detections' tolerance.
        CHECK(box_err <= 5e-3);
        CHECK(score_err <= 5e-5);
        // The detections' anchors: boxes within 1e-3 px, scores within 1e-5.
        double det_box = 0, det_score = 0;
        for (const auto& d : meta.at("detections")) {
          const int a = d.at("anchor").get<int>();
          for (int k = 0; k < 4 + nc; ++k) {
            const std::size_t i = static_cast<std::size_t>(k) * n + a;
            const double e = std::abs(t.output0.ptr<float>()[i] - expected0[i]);
            (k < 4 ? det_box : det_score) = std::max(k < 4 ? det_box : det_score, e);
          }
        }
        std::printf("replica %s opset %d: detections' anchors: max |box error| %.3g px, |score error| %.3g\n",
                    name.c_str(), opset, det_box, det_score);
        CHECK(det_box <= 1e-3);
        CHECK(det_score <= 1e-5);

        const YoloSegDecoded d = seg.segmentImage(image);
        const auto& truth = meta.at("detections");
        REQUIRE(d.instances.size() == truth.size());
        double worst_iou = 1.0, worst_score = 0.0;
        for (std::size_t k = 0; k < truth.size(); ++k) {
          const cv::Mat want =
              cv::imread((kDir / truth[k].at("mask").get<std::string>()).string(), cv::IMREAD_GRAYSCALE);
          worst_iou = std::min(worst_iou, replicaMaskIou(d.instances[k].mask, want > 0));
          worst_score =
              std::max(worst_score, std::abs(d.instances[k].confidence - truth[k].at("score").get<double>()));
        }
        std::printf(
            "replica %s opset %d: %zu detections as the truth, worst mask IoU %.4f, worst score error %.3g\n",
            name.c_str(), opset, d.instances.size(), worst_iou, worst_score);
        CHECK(worst_iou >= 0.99);
        CHECK(worst_score <= 1e-5);
      }
    }
  }
}

TEST_CASE("YOLOv8n-seg replicas: a Split-18 into unequal parts runs as its ONNX meaning") {
  // num_outputs = 2 on the head's 65 channels: ONNX's parts are 33 and 32, OpenCV 4.6 asks for equal ones.
  YoloSegConfig cfg;
  cfg.num_classes = 1;
  YoloSegSegmenter seg(kDir / "yolov8n_seg_uneven_split_op18.onnx", cfg);
  const YoloSegModelInfo& info = seg.modelInfo();
  CHECK(info.splits_to_slices == 2);  // the uneven identity and the head's [64, 1]
  CHECK(info.constants_expanded == 1);
  CHECK(info.head_checked);
  // Same weights as the 1-class replica, so the same output0 as its numpy pass and its opset-18 model.
  if (!std::filesystem::exists(kDir / "yolov8n_seg_nc1_op18.onnx")) return;
  const cv::Mat image = cv::imread((kDir / "yolov8n_seg_nc1.ppm").string());
  const int n = 8400, channels = 4 + 1 + 32;
  const auto expected0 =
      readFloats(kDir / "yolov8n_seg_nc1.output0.f32", static_cast<std::size_t>(channels) * n);
  const YoloSegTensors t = seg.infer(image);
  const YoloSegTensors ok = YoloSegSegmenter(kDir / "yolov8n_seg_nc1_op18.onnx", cfg).infer(image);
  REQUIRE(t.output0.total() == expected0.size());
  REQUIRE(ok.output0.total() == expected0.size());
  double box_err = 0, score_err = 0, vs_ok = 0;
  for (std::size_t i = 0; i < expected0.size(); ++i) {
    const double e = std::abs(t.output0.ptr<float>()[i] - expected0[i]);
    if (i < 4u * n) box_err = std::max(box_err, e);
    if (i >= 4u * n && i < 5u * n) score_err = std::max(score_err, e);
    const double a = t.output0.ptr<float>()[i], b = ok.output0.ptr<float>()[i];
    vs_ok = std::max(vs_ok, std::abs(a - b));
  }
  std::printf("replica uneven split opset 18: max |box error| %.3g px, |score error| %.3g, vs the export"
              " %.3g\n", box_err, score_err, vs_ok);
  CHECK(box_err <= 5e-3);
  CHECK(score_err <= 5e-5);
  CHECK(vs_ok <= 1e-6);
}

TEST_CASE("YOLOv8n-seg replicas: what OpenCV cannot run or ran wrongly is an error naming it") {
  // Scores left as logits: output0 breaks its layout, which the load-time check on the raw head sees.
  CHECK_THROWS_WITH(YoloSegSegmenter(kDir / "yolov8n_seg_no_sigmoid_op17.onnx"),
                    Catch::Contains("load-time check failed: output0 differs from its declared layout") &&
                        Catch::Contains("in scores"));
  // Strides as a computed tensor: a broadcast of two computed tensors, which OpenCV 4.6 cannot run.
  CHECK_THROWS_WITH(
      YoloSegSegmenter(kDir / "yolov8n_seg_computed_broadcast_op17.onnx"),
      Catch::Matches("YoloSegSegmenter: node '/Mul_[0-9]+' \\(op Mul\\) of '.*computed_broadcast_op17.onnx' "
                     "broadcasts \\[1, 4, 8400\\] with \\[1, 1, 8400\\], two computed tensors, which "
                     "OpenCV 4.6 cannot run"));
  YoloSegConfig small;
  small.input_width = small.input_height = 320;
  CHECK_THROWS_WITH(YoloSegSegmenter(kDir / "yolov8n_seg_nc1_op17.onnx", small),
                    Catch::Contains("is [1, 3, 640, 640] but YoloSegConfig asks for [1, 3, 320, 320]"));
  YoloSegConfig tolerance;
  tolerance.check_box_tolerance = 0;
  CHECK_THROWS_WITH(tolerance.validate(), "YoloSegConfig.check_box_tolerance must be > 0 px (got 0)");
  tolerance = {};
  tolerance.check_score_tolerance = -1;
  CHECK_THROWS_WITH(tolerance.validate(), "YoloSegConfig.check_score_tolerance must be > 0 (got -1)");
}

#endif  // GLASSNAV_YOLO_REPLICA_DIR
