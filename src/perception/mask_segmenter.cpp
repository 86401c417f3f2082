// MaskSegmenter: precomputed instance masks (the sequence layout's masks/), as the paper's simulation.
#include "glassnav/error.hpp"
#include "glassnav/perception/glass_segmenter.hpp"

#include <opencv2/core.hpp>

#include <algorithm>

namespace glassnav {

namespace {

std::string sizeText(const cv::Mat& m) {
  return detail::concat(m.cols, "x", m.rows);
}

template <typename T>
void labelBoxes(const cv::Mat& labels, std::vector<cv::Rect>& boxes) {
  // One pass: per-label row/column extents; labels are small integers (instances of one frame).
  std::vector<int> x0, x1, y0, y1;
  for (int v = 0; v < labels.rows; ++v) {
    const T* row = labels.ptr<T>(v);
    for (int u = 0; u < labels.cols; ++u) {
      const int k = row[u];
      if (k == 0) continue;
      if (k >= static_cast<int>(x0.size())) {
        const size_t n = static_cast<size_t>(k) + 1;
        x0.resize(n, labels.cols), x1.resize(n, -1), y0.resize(n, labels.rows), y1.resize(n, -1);
      }
      // Runs of one label are common: extend the run first, then update the box once.
      int e = u;
      while (e + 1 < labels.cols && row[e + 1] == row[u]) ++e;
      x0[k] = std::min(x0[k], u), x1[k] = std::max(x1[k], e);
      y0[k] = std::min(y0[k], v), y1[k] = std::max(y1[k], v);
      u = e;
    }
  }
  boxes.assign(x0.size(), cv::Rect());
  for (size_t k = 1; k < x0.size(); ++k)
    if (x1[k] >= 0) boxes[k] = cv::Rect(x0[k], y0[k], x1[k] - x0[k] + 1, y1[k] - y0[k] + 1);
}

}  // namespace

std::vector<GlassInstance> instancesFromLabels(const cv::Mat& labels, const MaskConfidence& confidence) {
  if (labels.empty()) return {};
  if (labels.type() != CV_16UC1 && labels.type() != CV_8UC1)
    fail("instance mask must be CV_8UC1 or CV_16UC1 (got OpenCV type ", labels.type(), ", ",
         labels.channels(), " channels)");
  std::vector<cv::Rect> boxes;
  if (labels.type() == CV_16UC1)
    labelBoxes<std::uint16_t>(labels, boxes);
  else
    labelBoxes<std::uint8_t>(labels, boxes);
  std::vector<GlassInstance> out;
  for (size_t k = 1; k < boxes.size(); ++k) {
    if (boxes[k].area() == 0) continue;
    GlassInstance inst;
    inst.label = static_cast<int>(k);
    inst.box = boxes[k];
    inst.mask = cv::Mat::zeros(labels.size(), CV_8UC1);
    cv::Mat roi = inst.mask(inst.box);
    cv::compare(labels(inst.box), cv::Scalar(static_cast<double>(k)), roi, cv::CMP_EQ);
    const auto it = confidence.find(inst.label);
    inst.confidence = it == confidence.end() ? 1.0 : it->second;
    out.push_back(std::move(inst));
  }
  return out;
}

std::vector<GlassInstance> MaskSegmenter::segment(const RgbdFrame& frame) {
  ++stats_.frames;
  if (frame.mask.empty()) {
    ++stats_.frames_without_mask;
    return {};
  }
  if (!frame.rgb.empty() && frame.rgb.size() != frame.mask.size())
    fail("MaskSegmenter: mask is ", sizeText(frame.mask), " but the colour image is ", sizeText(frame.rgb));
  if (!frame.depth.empty() && frame.depth.size() != frame.mask.size())
    fail("MaskSegmenter: mask is ", sizeText(frame.mask), " but the depth image is ", sizeText(frame.depth));
  for (const auto& [label, c] : frame.confidence)
    if (!(c >= 0.0 && c <= 1.0))
      fail("MaskSegmenter: confidence of label ", label, " must be in [0, 1] (got ", c, ")");
  auto out = instancesFromLabels(frame.mask, frame.confidence);
  stats_.instances += out.size();
  return out;
}

bool touchesBorder(const cv::Mat& mask, const cv::Rect& box, int margin) {
  if (box.area() == 0) return false;
  const int m = std::max(margin, 0);
  // Only the strips of the box within the margin need a look.
  const cv::Rect inner(m, m, mask.cols - 2 * m, mask.rows - 2 * m);
  if (inner.width <= 0 || inner.height <= 0) return true;
  if ((box & inner) == box) return false;
  for (const cv::Rect strip : {cv::Rect(0, 0, mask.cols, m), cv::Rect(0, mask.rows - m, mask.cols, m),
                               cv::Rect(0, 0, m, mask.rows), cv::Rect(mask.cols - m, 0, m, mask.rows)}) {
    const cv::Rect r = strip & box;
    if (r.area() > 0 && cv::countNonZero(mask(r)) > 0) return true;
  }
  return false;
}

}  // namespace glassnav
