#pragma once
/// @file
/// YoloSegSegmenter: an Ultralytics YOLOv8-seg model exported to ONNX, run through OpenCV's DNN module
/// (the paper's segmentation, subsec:glass_detection). docs/PERCEPTION.md explains how to export one.
///
/// Tensor layout of a YOLOv8-seg export (and what decodeYoloSeg() checks):
///  - input  [1, 3, H, W]: RGB / 255, the image letterboxed (aspect kept, padded with grey 114);
///  - output0 [1, 4 + nc + nm, N]: per anchor cx, cy, w, h in letterboxed input pixels, nc class scores
///    (already sigmoid), nm mask coefficients (nm = 32);
///  - output1 [1, nm, H/4, W/4]: mask prototypes.
/// An anchor is a glass candidate when the glass class has the highest score and it is ≥ τ_s; candidates
/// go through non-maximum suppression; each mask is sigmoid(coefficients · prototypes), cropped to its
/// box, mapped back to the original image and thresholded.

#include "glassnav/perception/glass_segmenter.hpp"

#include <opencv2/core.hpp>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace glassnav {

/// Parameters of YoloSegSegmenter and decodeYoloSeg().
struct YoloSegConfig {
  int input_width = 640;   ///< network input width (the export's imgsz) [px]
  int input_height = 640;  ///< network input height [px]
  int glass_class_id = 0;  ///< class index of glass in the trained model [-]
  int num_classes = 0;     ///< nc of the model; 0: inferred as channels − 4 − nm (≤ 1000) [-]
  double confidence_threshold = 0.75;  ///< τ_s [-]
  double nms_iou_threshold = 0.45;  ///< boxes overlapping a better one by more than this IoU are dropped [-]
  double mask_threshold = 0.5;      ///< sigmoid mask value above which a pixel is glass [-]
  int max_detections = 100;         ///< instances kept per image at most [-]
  /// Load-time check: output0's boxes may differ from the raw head decoded in C++ by this much [px] and
  /// its scores by check_score_tolerance [-]; more means OpenCV ran the head wrongly (e.g. a mis-split).
  double check_box_tolerance = 0.01;
  double check_score_tolerance = 1e-4;  ///< see check_box_tolerance [-]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Letterbox geometry (Ultralytics LetterBox, centred, auto=False): the original image is scaled by
/// `scale` to resized_width × resized_height and padded to the input size.
struct Letterbox {
  cv::Size original;                          ///< original image size [px]
  cv::Size input;                             ///< network input size [px]
  double scale = 1.0;                         ///< input px per original px [-]
  int resized_width = 0, resized_height = 0;  ///< the scaled image inside the input [px]
  int pad_left = 0, pad_top = 0;              ///< padding before it [px]

  /// Throws glassnav::Error for an empty size.
  static Letterbox compute(cv::Size original, cv::Size input);
  /// Original-image coordinates of an input-image point [px].
  cv::Point2d toOriginal(const cv::Point2d& input_px) const {
    return {(input_px.x - pad_left) / scale, (input_px.y - pad_top) / scale};
  }
};

/// The letterboxed image (BGR, CV_8UC3 of lb.input), padding grey (114, 114, 114).
cv::Mat letterboxImage(const cv::Mat& bgr, const Letterbox& lb);

/// Result of decoding one image's output tensors.
struct YoloSegDecoded {
  std::vector<GlassInstance> instances;  ///< label = rank after NMS (0 best), mask in the original image
  std::size_t candidates = 0;            ///< anchors whose best class is glass with score ≥ τ_s [-]
  std::size_t suppressed = 0;            ///< candidates removed by NMS or max_detections [-]
  std::size_t empty_masks = 0;           ///< kept candidates whose mask had no pixel above the threshold [-]
};

/// Decodes YOLOv8-seg outputs (CV_32F tensors as cv::dnn returns them) without any network, so that it
/// can be tested on synthetic tensors. Throws glassnav::Error naming the shapes for any other layout.
YoloSegDecoded decodeYoloSeg(const cv::Mat& output0, const cv::Mat& output1, const Letterbox& lb,
                             const YoloSegConfig& config);

/// What YoloSegSegmenter's loader did to the graph and what its load-time check measured.
struct YoloSegModelInfo {
  int splits_to_slices = 0;    ///< Split nodes with sizes rewritten as one Slice per part [-]
  int constants_expanded = 0;  ///< broadcast constants written out at the full output shape [-]
  int num_classes = 0;         ///< nc of the output layout [-]
  int anchors = 0;             ///< N of output0 [1, 4 + nc + 32, N] [-]
  /// True when the graph has the raw head [1, 64 + nc, N] (every YOLOv8 export) and output0 was
  /// compared with it, decoded in C++ (DFL softmax, dist2bbox, strides 8/16/32, sigmoid).
  bool head_checked = false;
  double head_box_error = 0.0;    ///< largest box difference in that check [px]
  double head_score_error = 0.0;  ///< largest score difference in that check [-]
};

/// The network's outputs for one image, before decoding.
struct YoloSegTensors {
  cv::Mat output0;      ///< [1, 4 + nc + nm, N], CV_32F
  cv::Mat output1;      ///< [1, nm, H/4, W/4], CV_32F
  Letterbox letterbox;  ///< how the image was fitted to the input
};

/// YOLOv8-seg through cv::dnn. Not thread-safe (one network per instance).
class YoloSegSegmenter : public GlassSegmenter {
 public:
  /// Loads `model` (.onnx, an Ultralytics export as written), rewrites what OpenCV 4.5–4.6 cannot run
  /// (Splits with sizes → Slices, broadcast constants → full shape), and checks on a seeded noise image
  /// that output0 equals the raw head decoded in C++, then runs it once on a grey image. Throws
  /// glassnav::Error naming the file for a missing, empty or unreadable model, the node and op for one
  /// it cannot serve, and the shapes for outputs that are not the YOLOv8-seg layout.
  explicit YoloSegSegmenter(const std::filesystem::path& model, YoloSegConfig config = {});
  ~YoloSegSegmenter() override;
  YoloSegSegmenter(YoloSegSegmenter&&) noexcept;
  YoloSegSegmenter& operator=(YoloSegSegmenter&&) noexcept;

  /// Segments frame.rgb (CV_8UC3 BGR; glassnav::Error otherwise).
  std::vector<GlassInstance> segment(const RgbdFrame& frame) override;
  /// Segments a BGR image; the full decode result with its counts.
  YoloSegDecoded segmentImage(const cv::Mat& bgr);
  /// Letterbox and inference only (segmentImage = infer + decodeYoloSeg); throws like segmentImage.
  YoloSegTensors infer(const cv::Mat& bgr);
  std::string name() const override { return "yolo-seg"; }
  const YoloSegConfig& config() const { return config_; }
  const YoloSegModelInfo& modelInfo() const { return info_; }

 private:
  struct Net;
  void checkHead();
  std::filesystem::path model_;
  YoloSegConfig config_;
  YoloSegModelInfo info_;
  std::unique_ptr<Net> net_;
};

}  // namespace glassnav
