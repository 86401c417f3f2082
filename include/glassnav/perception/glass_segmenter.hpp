#pragma once
/// @file
/// Glass segmentation (Segmentation of alg:window_detection, subsec:glass_detection): an RGB-D frame →
/// glass instance masks with a confidence each. Three implementations: MaskSegmenter (precomputed masks,
/// as the paper's simulation), YoloSegSegmenter (yolo_seg.hpp, a YOLOv8-seg ONNX model) and
/// DepthCueSegmenter (depth_cue_segmenter.hpp, weight-free).

#include "glassnav/io/rgbd_frame.hpp"

#include <opencv2/core.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace glassnav {

/// One segmented glass instance s_i.
struct GlassInstance {
  cv::Mat mask;             ///< CV_8UC1 of the image size, 255 inside the instance, 0 elsewhere
  cv::Rect box;             ///< bounding box of the mask's non-zero pixels [px]
  double confidence = 1.0;  ///< segmentation confidence in [0, 1], compared with τ_s [-]
  int label = 0;            ///< instance label: mask label (MaskSegmenter) or detection index [-]
  /// Seen through another instance that is an opening (the simulator's overlap layer): its pixels show
  /// what lies behind both, and its ring would be the opening's frame, so GlassDetector never fits it
  /// (GlassDetectorStats::behind_opening); the navigator lets no depth through it clear space (glass
  /// stands somewhere along those rays) [-].
  bool behind_opening = false;
};

/// Counters every segmenter keeps, so that nothing it drops goes unreported.
struct SegmenterStats {
  std::size_t frames = 0;               ///< frames segmented [-]
  std::size_t instances = 0;            ///< instances returned [-]
  std::size_t rejected_candidates = 0;  ///< candidate regions that failed the segmenter's own checks [-]
  std::size_t suppressed = 0;   ///< candidates removed by non-maximum suppression or the count cap [-]
  std::size_t empty_masks = 0;  ///< candidates whose mask came out empty [-]
  std::size_t frames_without_mask = 0;  ///< MaskSegmenter: frames with no mask image [-]
};

/// Colour (and depth) image → instance masks with confidence.
class GlassSegmenter {
 public:
  virtual ~GlassSegmenter() = default;
  /// Segments one frame. Throws glassnav::Error for an image of the wrong type or size.
  virtual std::vector<GlassInstance> segment(const RgbdFrame& frame) = 0;
  /// Short name for reports ("masks", "yolo-seg", "depth-cue").
  virtual std::string name() const = 0;
  const SegmenterStats& stats() const { return stats_; }

 protected:
  SegmenterStats stats_;
};

/// Precomputed instance masks: the frame's label image (RgbdFrame::mask, as TumSequenceReader loads it
/// from masks/<stem>.png) and per-label confidences (masks/<stem>.json). Label k > 0 is one instance.
class MaskSegmenter : public GlassSegmenter {
 public:
  /// Instances of frame.mask (CV_16UC1 or CV_8UC1). A frame without a mask gives no instance and is
  /// counted in stats().frames_without_mask. Throws glassnav::Error when the mask's size differs from
  /// the colour or depth image or its type is not 8/16-bit single-channel.
  std::vector<GlassInstance> segment(const RgbdFrame& frame) override;
  std::string name() const override { return "masks"; }
};

/// Instances of a label image (0 background, k > 0 instance k) with confidences `confidence` (a label
/// missing there has confidence 1). Throws glassnav::Error for a type other than CV_8UC1/CV_16UC1.
std::vector<GlassInstance> instancesFromLabels(const cv::Mat& labels, const MaskConfidence& confidence);

/// True when a non-zero pixel of the mask lies within `margin` pixels of the image border [px]: the
/// instance is cut by the border, a partial view.
bool touchesBorder(const cv::Mat& mask, const cv::Rect& box, int margin = 1);

}  // namespace glassnav
