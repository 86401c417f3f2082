#pragma once
/// @file
/// DepthCueSegmenter (weight-free, beyond the paper): proposes as glass the regions whose depth is
/// invalid or lies clearly behind a planar ring of valid depth around them, i.e. what a frame encloses.
///
/// 1. Depth is split into smooth pieces: 4-neighbours join when both are valid and their depths differ by
///    less than jump_threshold + jump_threshold_rel·z, or when both are invalid.
/// 2. A piece is *enclosed* when most of its boundary (image border excluded, invalid neighbours neutral)
///    borders something nearer than it by more than the jump threshold: the far side of a depth edge. An
///    invalid piece is enclosed only by depth short of max_depth − range_margin (else: out of range);
///    one that also borders enclosed pieces is judged on its other neighbours (min_frame_evidence).
/// 3. Adjacent enclosed pieces form a region; its holes are filled (things behind the glass).
/// 4. A region is proposed when it is large enough, the ring around it is mostly valid and planar (RANSAC,
///    the frame), and its valid depths lie behind that plane by behind_margin (invalid counts as behind).
///
/// Limits (by design): it cannot tell glass from an opening, a doorway or a hole in a wall: touch decides.
/// It misses glass whose background is at the frame's depth (a pane against a wall) and panes without a
/// visible frame; a thing behind the glass that touches the frame is left out of the region (the
/// detector's convex outline restores it). docs/PERCEPTION.md lists these.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/geometry/ransac.hpp"
#include "glassnav/perception/glass_segmenter.hpp"

namespace glassnav {

/// Parameters of DepthCueSegmenter.
struct DepthCueConfig {
  double min_depth = 0.1;  ///< depth below this is invalid [m]
  double max_depth = 8.0;  ///< depth above this is invalid [m]
  /// Invalid depth bordered by depth within this of max_depth is out of range, not enclosed [m].
  double range_margin = 0.5;
  double jump_threshold = 0.1;       ///< constant part of the depth step between surfaces [m]
  double jump_threshold_rel = 0.05;  ///< part of the step that grows with depth z [-]
  int min_region_pixels = 400;       ///< smaller regions are ignored [px]
  double min_enclosure = 0.8;        ///< share of a piece's boundary that must be nearer [-]
  /// An invalid piece that borders enclosed pieces (sky above the ground seen through a window) is
  /// judged on its other neighbours, which must still make up this share of its boundary [-].
  double min_frame_evidence = 0.3;
  int ring_width = 4;             ///< ring around a region for the frame plane (Chebyshev) [px]
  double min_ring_valid = 0.5;    ///< share of ring pixels with valid depth required [-]
  double min_inlier_ratio = 0.7;  ///< RANSAC inliers / valid ring points required [-]
  RansacConfig ransac;            ///< plane of the ring; threshold grows as in GlassDetectorConfig
  double inlier_threshold_quadratic = 0.004;  ///< growth of the inlier threshold with z̄² [1/m]
  double behind_margin = 0.15;                ///< region depth must exceed the ring plane's by this [m]
  double min_behind_share = 0.9;  ///< share of region pixels behind the plane (invalid counts) [-]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Glass proposals from depth alone. Confidence = mean of enclosure share, ring inlier ratio and behind
/// share (each in [0, 1]), so a proposal that passes every check has confidence ≥ 0.8.
class DepthCueSegmenter : public GlassSegmenter {
 public:
  /// Validates intrinsics and config (glassnav::Error).
  DepthCueSegmenter(PinholeIntrinsics intrinsics, DepthCueConfig config = {});

  /// Proposals of frame.depth (CV_16UC1 with frame.depth_scale, or CV_32FC1 metres). Throws
  /// glassnav::Error for depth of the wrong type or of a size other than the camera's. Regions that fail
  /// a check are counted in stats().rejected_candidates.
  std::vector<GlassInstance> segment(const RgbdFrame& frame) override;
  std::string name() const override { return "depth-cue"; }
  const DepthCueConfig& config() const { return config_; }

 private:
  PinholeIntrinsics intrinsics_;
  DepthCueConfig config_;
};

}  // namespace glassnav
