// YoloSegSegmenter: the YOLOv8-seg ONNX model through cv::dnn; decoding is in yolo_decode.cpp.
#include "glassnav/error.hpp"
#include "glassnav/perception/yolo_seg.hpp"

#include <opencv2/dnn.hpp>

#include <system_error>

namespace glassnav {

struct YoloSegSegmenter::Net {
  cv::dnn::Net net;
  std::vector<std::string> outputs;
};

YoloSegSegmenter::YoloSegSegmenter(const std::filesystem::path& model, YoloSegConfig config)
    : model_(model), config_(config), net_(std::make_unique<Net>()) {
  config_.validate();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model_, ec))
    fail("YoloSegSegmenter: model file '", model_.string(), "' does not exist or is not a file");
  if (std::filesystem::file_size(model_, ec) == 0 || ec)
    fail("YoloSegSegmenter: model file '", model_.string(), "' is empty");
  try {
    net_->net = cv::dnn::readNetFromONNX(model_.string());
  } catch (const cv::Exception& e) {
    fail("YoloSegSegmenter: cannot read ONNX model '", model_.string(), "': ", e.what());
  }
  if (net_->net.empty()) fail("YoloSegSegmenter: ONNX model '", model_.string(), "' has no layers");
  net_->outputs = net_->net.getUnconnectedOutLayersNames();
  if (net_->outputs.size() != 2)
    fail("YoloSegSegmenter: model '", model_.string(), "' has ", net_->outputs.size(),
         " outputs; a YOLOv8-seg export has 2 (output0 boxes/scores/coefficients, output1 prototypes)");
  // One run on a grey frame checks the output layout now rather than on the first real frame.
  try {
    segmentImage(cv::Mat(config_.input_height, config_.input_width, CV_8UC3, cv::Scalar(114, 114, 114)));
  } catch (const Error& e) {
    fail("YoloSegSegmenter: model '", model_.string(), "': ", e.what());
  }
  stats_ = {};
}

YoloSegSegmenter::~YoloSegSegmenter() = default;
YoloSegSegmenter::YoloSegSegmenter(YoloSegSegmenter&&) noexcept = default;
YoloSegSegmenter& YoloSegSegmenter::operator=(YoloSegSegmenter&&) noexcept = default;

YoloSegDecoded YoloSegSegmenter::segmentImage(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    fail("YoloSegSegmenter: colour image must be non-empty CV_8UC3 BGR (got ", bgr.cols, "x", bgr.rows,
         ", OpenCV type ", bgr.type(), ")");
  const Letterbox lb = Letterbox::compute(bgr.size(), cv::Size(config_.input_width, config_.input_height));
  const cv::Mat input = letterboxImage(bgr, lb);
  // Ultralytics models take RGB in [0, 1].
  const cv::Mat blob = cv::dnn::blobFromImage(input, 1.0 / 255.0, input.size(), cv::Scalar(), /*swapRB=*/true,
                                              /*crop=*/false);
  std::vector<cv::Mat> outs;
  try {
    net_->net.setInput(blob);
    net_->net.forward(outs, net_->outputs);
  } catch (const cv::Exception& e) {
    fail("YoloSegSegmenter: inference failed (is ", config_.input_width, "x", config_.input_height,
         " the model's input size?): ", e.what());
  }
  if (outs.size() != 2) fail("YoloSegSegmenter: the model returned ", outs.size(), " outputs (expected 2)");
  // Boxes are the 3-D output, prototypes the 4-D one, whatever the exporter named them.
  const bool swapped = outs[0].dims == 4 && outs[1].dims == 3;
  YoloSegDecoded decoded =
      decodeYoloSeg(swapped ? outs[1] : outs[0], swapped ? outs[0] : outs[1], lb, config_);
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
