// YoloSegSegmenter: the YOLOv8-seg ONNX model through cv::dnn, after onnx_rewrite.cpp made it runnable on
// OpenCV 4.5–4.6; decoding is in yolo_decode.cpp.
#include "glassnav/error.hpp"
#include "glassnav/perception/yolo_seg.hpp"
#include "onnx_rewrite.hpp"

#include <opencv2/dnn.hpp>

#include <algorithm>
#include <cmath>
#include <system_error>

namespace glassnav {

using perception_detail::OnnxRewrite;

struct YoloSegSegmenter::Net {
  cv::dnn::Net net;
  std::vector<std::string> outputs;  // output0, output1 (ONNX tensor names = OpenCV layer names)
  std::string raw_head;              // [1, 64 + nc, N] before the head's Split, or empty
};

YoloSegSegmenter::YoloSegSegmenter(const std::filesystem::path& model, YoloSegConfig config)
    : model_(model), config_(config), net_(std::make_unique<Net>()) {
  config_.validate();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model_, ec))
    fail("YoloSegSegmenter: model file '", model_.string(), "' does not exist or is not a file");
  if (std::filesystem::file_size(model_, ec) == 0 || ec)
    fail("YoloSegSegmenter: model file '", model_.string(), "' is empty");
  const OnnxRewrite r =
      perception_detail::rewriteForOpenCv(model_, config_.input_width, config_.input_height);
  info_.splits_to_slices = r.splits_to_slices;
  info_.constants_expanded = r.constants_expanded;
  try {
    net_->net = cv::dnn::readNetFromONNX(r.bytes.data(), r.bytes.size());
  } catch (const cv::Exception& e) {
    // OpenCV's message names the node and op it could not import.
    fail("YoloSegSegmenter: cannot serve ONNX model '", model_.string(), "' on OpenCV ", CV_VERSION, ": ",
         e.what());
  }
  if (net_->net.empty()) fail("YoloSegSegmenter: ONNX model '", model_.string(), "' has no layers");
  net_->outputs = {r.output0, r.output1};
  net_->raw_head = r.raw_head;
  try {
    if (!r.raw_head.empty()) checkHead();
    // One run on a grey frame checks the output layout now rather than on the first real frame.
    segmentImage(cv::Mat(config_.input_height, config_.input_width, CV_8UC3, cv::Scalar(114, 114, 114)));
  } catch (const Error& e) {
    fail("YoloSegSegmenter: model '", model_.string(), "': ", e.what());
  }
  stats_ = {};
}

YoloSegSegmenter::~YoloSegSegmenter() = default;
YoloSegSegmenter::YoloSegSegmenter(YoloSegSegmenter&&) noexcept = default;
YoloSegSegmenter& YoloSegSegmenter::operator=(YoloSegSegmenter&&) noexcept = default;

namespace {

cv::Mat inputBlob(const cv::Mat& bgr) {
  // Ultralytics models take RGB in [0, 1].
  return cv::dnn::blobFromImage(bgr, 1.0 / 255.0, bgr.size(), cv::Scalar(), /*swapRB=*/true, /*crop=*/false);
}

std::vector<cv::Mat> runNet(cv::dnn::Net& net, const cv::Mat& blob, const std::vector<std::string>& names,
                            const YoloSegConfig& c) {
  std::vector<cv::Mat> outs;
  try {
    net.setInput(blob);
    net.forward(outs, names);
  } catch (const cv::Exception& e) {
    fail("YoloSegSegmenter: inference failed (is ", c.input_width, "x", c.input_height,
         " the model's input size?): ", e.what());
  }
  if (outs.size() != names.size())
    fail("YoloSegSegmenter: the model returned ", outs.size(), " outputs (expected ", names.size(), ")");
  return outs;
}

// The box (cx, cy, w, h [px]) and class scores of anchor `a` decoded from the raw head as Ultralytics'
// Detect does: DFL (softmax over 16 bins, expectation), dist2bbox around the anchor centre, × stride.
void decodeRawAnchor(const float* raw, int n, int nc, int a, double ax, double ay, double stride,
                     double* out) {
  double dist[4];
  for (int side = 0; side < 4; ++side) {
    double logits[16], top = -1e300, sum = 0, mean = 0;
    for (int j = 0; j < 16; ++j)
      top = std::max(top, logits[j] = raw[static_cast<size_t>(side * 16 + j) * n + a]);
    for (int j = 0; j < 16; ++j) sum += logits[j] = std::exp(logits[j] - top);
    for (int j = 0; j < 16; ++j) mean += j * logits[j] / sum;
    dist[side] = mean;
  }
  const double x1 = ax - dist[0], y1 = ay - dist[1], x2 = ax + dist[2], y2 = ay + dist[3];
  out[0] = (x1 + x2) / 2 * stride, out[1] = (y1 + y2) / 2 * stride;
  out[2] = (x2 - x1) * stride, out[3] = (y2 - y1) * stride;
  for (int c = 0; c < nc; ++c) out[4 + c] = 1.0 / (1.0 + std::exp(-raw[static_cast<size_t>(64 + c) * n + a]));
}

}  // namespace

// output0 against the raw head on a seeded noise image: a Split or broadcast that OpenCV ran wrongly
// (boxes from class channels, scores from DFL bins) cannot pass unnoticed.
void YoloSegSegmenter::checkHead() {
  cv::Mat noise(config_.input_height, config_.input_width, CV_8UC3);
  cv::RNG(20240615).fill(noise, cv::RNG::UNIFORM, 0, 256);
  const auto outs = runNet(net_->net, inputBlob(noise), {net_->outputs[0], net_->raw_head}, config_);
  const cv::Mat& out0 = outs[0];
  const cv::Mat& raw = outs[1];
  if (out0.dims != 3 || raw.dims != 3 || out0.size[2] != raw.size[2])
    return;  // decodeYoloSeg names the layout
  const int n = out0.size[2], nc = raw.size[1] - 64;
  std::vector<double> row(static_cast<size_t>(4 + nc));
  int a = 0;
  for (int stride : {8, 16, 32}) {
    const int gw = config_.input_width / stride, gh = config_.input_height / stride;
    for (int y = 0; y < gh; ++y)
      for (int x = 0; x < gw; ++x, ++a) {
        if (a >= n) break;
        decodeRawAnchor(raw.ptr<float>(), n, nc, a, x + 0.5, y + 0.5, stride, row.data());
        for (int k = 0; k < 4 + nc; ++k) {
          const double net = out0.ptr<float>()[static_cast<size_t>(k) * n + a];
          const double err = std::abs(net - row[static_cast<size_t>(k)]);
          double& worst = k < 4 ? info_.head_box_error : info_.head_score_error;
          worst = std::max(worst, std::isfinite(err) ? err : 1e300);
        }
      }
  }
  if (a != n)
    fail("the raw head has ", n, " anchors but strides 8, 16, 32 at ", config_.input_width, "x",
         config_.input_height, " give ", a);
  if (!(info_.head_box_error <= config_.check_box_tolerance &&
        info_.head_score_error <= config_.check_score_tolerance))
    fail("load-time check failed: output0 differs from its declared layout [1, 4 + nc + 32, N] by ",
         info_.head_box_error, " px in boxes and ", info_.head_score_error,
         " in scores against the raw head decoded in C++ (OpenCV ran a Split or broadcast wrongly)");
  info_.head_checked = true;
}

YoloSegTensors YoloSegSegmenter::infer(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    fail("YoloSegSegmenter: colour image must be non-empty CV_8UC3 BGR (got ", bgr.cols, "x", bgr.rows,
         ", OpenCV type ", bgr.type(), ")");
  YoloSegTensors t;
  t.letterbox = Letterbox::compute(bgr.size(), cv::Size(config_.input_width, config_.input_height));
  auto outs = runNet(net_->net, inputBlob(letterboxImage(bgr, t.letterbox)), net_->outputs, config_);
  t.output0 = std::move(outs[0]);
  t.output1 = std::move(outs[1]);
  return t;
}

YoloSegDecoded YoloSegSegmenter::segmentImage(const cv::Mat& bgr) {
  const YoloSegTensors t = infer(bgr);
  YoloSegDecoded decoded = decodeYoloSeg(t.output0, t.output1, t.letterbox, config_);
  info_.num_classes = t.output0.dims == 3 ? t.output0.size[1] - 4 - t.output1.size[1] : 0;
  info_.anchors = t.output0.dims == 3 ? t.output0.size[2] : 0;
  ++stats_.frames;
  stats_.instances += decoded.instances.size();
  stats_.suppressed += decoded.suppressed;
  stats_.empty_masks += decoded.empty_masks;
  return decoded;
}

std::vector<GlassInstance> YoloSegSegmenter::segment(const RgbdFrame& frame) {
  return segmentImage(frame.rgb).instances;
}

}  // namespace glassnav
