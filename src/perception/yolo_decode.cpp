// YOLOv8-seg decoding (letterbox, candidates, NMS, prototype masks) on plain tensors, no cv::dnn.
#include "glassnav/error.hpp"
#include "glassnav/perception/yolo_seg.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace glassnav {

void YoloSegConfig::validate() const {
  require(input_width >= 8 && input_width <= 8192, "YoloSegConfig.input_width", input_width,
          "must be in [8, 8192] px");
  require(input_height >= 8 && input_height <= 8192, "YoloSegConfig.input_height", input_height,
          "must be in [8, 8192] px");
  require(glass_class_id >= 0, "YoloSegConfig.glass_class_id", glass_class_id, "must be >= 0");
  require(num_classes >= 0, "YoloSegConfig.num_classes", num_classes, "must be >= 0 (0: infer)");
  require(num_classes == 0 || glass_class_id < num_classes, "YoloSegConfig.glass_class_id", glass_class_id,
          "must be < num_classes");
  require(confidence_threshold >= 0 && confidence_threshold <= 1, "YoloSegConfig.confidence_threshold",
          confidence_threshold, "must be in [0, 1]");
  require(nms_iou_threshold > 0 && nms_iou_threshold <= 1, "YoloSegConfig.nms_iou_threshold",
          nms_iou_threshold, "must be in (0, 1]");
  require(mask_threshold > 0 && mask_threshold < 1, "YoloSegConfig.mask_threshold", mask_threshold,
          "must be in (0, 1)");
  require(max_detections >= 1, "YoloSegConfig.max_detections", max_detections, "must be >= 1");
  require(std::isfinite(check_box_tolerance) && check_box_tolerance > 0, "YoloSegConfig.check_box_tolerance",
          check_box_tolerance, "must be > 0 px");
  require(std::isfinite(check_score_tolerance) && check_score_tolerance > 0,
          "YoloSegConfig.check_score_tolerance", check_score_tolerance, "must be > 0");
}

Letterbox Letterbox::compute(cv::Size original, cv::Size input) {
  if (original.width <= 0 || original.height <= 0 || input.width <= 0 || input.height <= 0)
    fail("Letterbox: image sizes must be positive (original ", original.width, "x", original.height,
         ", input ", input.width, "x", input.height, ")");
  Letterbox lb;
  lb.original = original;
  lb.input = input;
  lb.scale = std::min(static_cast<double>(input.width) / original.width,
                      static_cast<double>(input.height) / original.height);
  lb.resized_width = std::clamp(static_cast<int>(std::lround(original.width * lb.scale)), 1, input.width);
  lb.resized_height = std::clamp(static_cast<int>(std::lround(original.height * lb.scale)), 1, input.height);
  // As Ultralytics: round(d / 2 − 0.1) before, the rest after.
  lb.pad_left = static_cast<int>(std::lround((input.width - lb.resized_width) / 2.0 - 0.1));
  lb.pad_top = static_cast<int>(std::lround((input.height - lb.resized_height) / 2.0 - 0.1));
  return lb;
}

cv::Mat letterboxImage(const cv::Mat& bgr, const Letterbox& lb) {
  if (bgr.type() != CV_8UC3 || bgr.size() != lb.original)
    fail("letterboxImage: expected a CV_8UC3 image of ", lb.original.width, "x", lb.original.height, " (got ",
         bgr.cols, "x", bgr.rows, ", OpenCV type ", bgr.type(), ")");
  cv::Mat out(lb.input, CV_8UC3, cv::Scalar(114, 114, 114));
  cv::Mat inner = out(cv::Rect(lb.pad_left, lb.pad_top, lb.resized_width, lb.resized_height));
  if (bgr.size() == inner.size())
    bgr.copyTo(inner);
  else
    cv::resize(bgr, inner, inner.size(), 0, 0, cv::INTER_LINEAR);
  return out;
}

namespace {

std::string shapeText(const cv::Mat& m) {
  std::ostringstream os;
  os << "[";
  for (int i = 0; i < m.dims; ++i) os << (i ? ", " : "") << m.size[i];
  os << "]";
  return os.str();
}

struct Candidate {
  cv::Rect2d box;  // input pixels, x0 y0 w h
  double score;
  int anchor;
};

double boxIou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

// Tensor sizes of a YOLOv8-seg output pair.
struct YoloLayout {
  int n, nc, nm, mh, mw;  // anchors, classes, mask coefficients, prototype rows and columns
};

// The layout of output0 and output1 (continuous); throws glassnav::Error naming what does not fit.
YoloLayout checkLayout(const cv::Mat& output0, const cv::Mat& output1, const Letterbox& lb,
                       const YoloSegConfig& config) {
  const std::string expected = "expected output0 [1, 4+nc+nm, N] and output1 [1, nm, H/4, W/4], float";
  if (output0.type() != CV_32F || output1.type() != CV_32F || output0.dims != 3 || output1.dims != 4 ||
      output0.size[0] != 1 || output1.size[0] != 1)
    fail("YOLOv8-seg: unknown output layout: output0 ", shapeText(output0), ", output1 ", shapeText(output1),
         " (", expected, ")");
  const int channels = output0.size[1], n = output0.size[2];
  const int nm = output1.size[1], mh = output1.size[2], mw = output1.size[3];
  const int nc = channels - 4 - nm;
  if (nm < 1 || mh < 1 || mw < 1 || n < 1 || nc < 1 || (config.num_classes == 0 && nc > 1000) ||
      (config.num_classes > 0 && nc != config.num_classes))
    fail("YOLOv8-seg: unknown output layout: output0 ", shapeText(output0), ", output1 ", shapeText(output1),
         " gives ", nc, " classes with ", nm, " mask coefficients (", expected,
         config.num_classes > 0 ? detail::concat(", nc = ", config.num_classes) : std::string(", nc <= 1000"),
         ")");
  if (config.glass_class_id >= nc)
    fail("YOLOv8-seg: glass_class_id ", config.glass_class_id, " but the model has ", nc, " classes");
  if (lb.input.width <= 0 || lb.original.width <= 0) fail("YOLOv8-seg: letterbox is not set");
  return {n, nc, nm, mh, mw};
}

// output0 row `row` at anchor `anchor`.
double tensorAt(const float* data, const YoloLayout& l, int row, int anchor) {
  return static_cast<double>(data[static_cast<size_t>(row) * l.n + anchor]);
}

// Anchors whose best class is glass at or above the threshold, with a box of positive area.
std::vector<Candidate> glassCandidates(const float* data, const YoloLayout& l, const YoloSegConfig& config,
                                       YoloSegDecoded& out) {
  std::vector<Candidate> cand;
  for (int a = 0; a < l.n; ++a) {
    const double s = tensorAt(data, l, 4 + config.glass_class_id, a);
    if (!(s >= config.confidence_threshold)) continue;
    bool best = true;
    for (int c = 0; c < l.nc && best; ++c)
      if (c != config.glass_class_id && tensorAt(data, l, 4 + c, a) > s) best = false;
    if (!best) continue;
    const double cx = tensorAt(data, l, 0, a), cy = tensorAt(data, l, 1, a), w = tensorAt(data, l, 2, a),
                 h = tensorAt(data, l, 3, a);
    if (!(std::isfinite(cx) && std::isfinite(cy) && w > 0 && h > 0 && std::isfinite(w) && std::isfinite(h))) {
      ++out.empty_masks;  // a box without area has no mask
      continue;
    }
    cand.push_back({cv::Rect2d(cx - w / 2, cy - h / 2, w, h), s, a});
  }
  return cand;
}

// Greedy non-maximum suppression, best score first, up to max_detections.
std::vector<Candidate> suppressOverlaps(std::vector<Candidate> cand, const YoloSegConfig& config,
                                        YoloSegDecoded& out) {
  std::stable_sort(cand.begin(), cand.end(),
                   [](const Candidate& x, const Candidate& y) { return x.score > y.score; });
  std::vector<Candidate> kept;
  for (const auto& c : cand) {
    bool keep = static_cast<int>(kept.size()) < config.max_detections;
    for (const auto& k : kept)
      if (keep && boxIou(c.box, k.box) > config.nms_iou_threshold) keep = false;
    if (keep)
      kept.push_back(c);
    else
      ++out.suppressed;
  }
  return kept;
}

// Candidate c's mask probability in the original image: prototypes (nm × mh·mw) times its
// coefficients, a sigmoid, cropped to its box and mapped back through the letterbox.
cv::Mat candidateMask(const float* data, const YoloLayout& l, const cv::Mat& protos, const Candidate& c,
                      const Letterbox& lb) {
  const cv::Rect input_rect(0, 0, lb.input.width, lb.input.height);
  const cv::Rect inner(lb.pad_left, lb.pad_top, lb.resized_width, lb.resized_height);
  cv::Mat coeff(1, l.nm, CV_32F);
  for (int k = 0; k < l.nm; ++k)
    coeff.at<float>(0, k) = static_cast<float>(tensorAt(data, l, 4 + l.nc + k, c.anchor));
  cv::Mat logits = coeff * protos;
  cv::Mat prob;
  cv::exp(-logits.reshape(1, l.mh), prob);
  prob = 1.0 / (1.0 + prob);
  cv::Mat up;
  cv::resize(prob, up, lb.input, 0, 0, cv::INTER_LINEAR);
  // Crop to the box: zero outside it.
  const cv::Rect box_px(
      cv::Point(static_cast<int>(std::floor(c.box.x)), static_cast<int>(std::floor(c.box.y))),
      cv::Point(static_cast<int>(std::ceil(c.box.x + c.box.width)),
                static_cast<int>(std::ceil(c.box.y + c.box.height))));
  cv::Mat cropped = cv::Mat::zeros(up.size(), CV_32F);
  const cv::Rect keep_rect = box_px & input_rect & inner;
  if (keep_rect.area() > 0) up(keep_rect).copyTo(cropped(keep_rect));
  cv::Mat orig;
  cv::resize(cropped(inner), orig, lb.original, 0, 0, cv::INTER_LINEAR);
  return orig;
}

}  // namespace

YoloSegDecoded decodeYoloSeg(const cv::Mat& output0_in, const cv::Mat& output1_in, const Letterbox& lb,
                             const YoloSegConfig& config) {
  config.validate();
  // Raw indexing below needs continuous tensors (cv::dnn's are; views of them may not be).
  const cv::Mat output0 = output0_in.isContinuous() ? output0_in : output0_in.clone();
  const cv::Mat output1 = output1_in.isContinuous() ? output1_in : output1_in.clone();
  const YoloLayout l = checkLayout(output0, output1, lb, config);

  YoloSegDecoded out;
  const float* data = output0.ptr<float>();
  std::vector<Candidate> cand = glassCandidates(data, l, config, out);
  out.candidates = cand.size();
  const std::vector<Candidate> kept = suppressOverlaps(std::move(cand), config, out);

  // Prototypes as an nm × (mh·mw) matrix; each mask is one row-vector product.
  const cv::Mat protos = output1.reshape(1, std::vector<int>{l.nm, l.mh * l.mw});
  for (const auto& c : kept) {
    GlassInstance inst;
    inst.mask = candidateMask(data, l, protos, c, lb) > config.mask_threshold;
    inst.box = cv::boundingRect(inst.mask);
    if (inst.box.area() == 0) {
      ++out.empty_masks;
      continue;
    }
    inst.confidence = c.score;
    inst.label = static_cast<int>(out.instances.size());
    out.instances.push_back(std::move(inst));
  }
  return out;
}

}  // namespace glassnav
