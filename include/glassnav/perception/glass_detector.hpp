#pragma once
/// @file
/// GlassDetector: the detection part of alg:window_detection (subsec:glass_detection) for one frame.
/// Mask s_i → dilated boundary ring H_i → depth lookup (invalid depth skipped) → back-projection into
/// the world with T_world_camera (Q_i) → RANSAC plane π_i → inliers projected (Q̄_i) → polygon P_i →
/// area centroid c_i, normal n_i → cloud C_i sampled inside P_i.
///
/// Two deliberate refinements over the paper (docs/PERCEPTION.md): (1) the ring lies on the frame
/// around the glass, so the hull of Q̄_i overestimates the glass by the ring's width; by default P_i is
/// the mask's own outline cast onto π_i instead (OutlineSource::MaskOutline), which compensates the
/// frame width exactly; (2) c_i is the polygon's area centroid, not the mean of its vertices.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/geometry/ransac.hpp"
#include "glassnav/io/rgbd_frame.hpp"
#include "glassnav/perception/glass_segmenter.hpp"

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace glassnav {

/// Where the polygon P_i comes from (the frame-width compensation).
enum class OutlineSource {
  MaskOutline,  ///< convex hull of the mask's pixel outline, each ray intersected with π_i: the glass itself
  RingHull,     ///< the paper: convex hull of Q̄_i, which lies on the frame (ring width too large)
};

/// Parameters of GlassDetector.
struct GlassDetectorConfig {
  double confidence_threshold = 0.75;  ///< τ_s: instances below it are rejected [-]
  int ring_width = 4;                  ///< dilation of the mask boundary that forms H_i (Chebyshev) [px]
  int min_boundary_points = 30;        ///< fewer valid ring points than this: rejected [-]
  int max_boundary_points = 3000;      ///< ring points above this are subsampled evenly (speed) [-]
  double min_inlier_ratio = 0.5;       ///< RANSAC inliers / ring points below this: rejected [-]
  /// Standard deviation of the inliers across their main direction below this: rejected, because a
  /// ring that is nearly a line (a thin strip of a pane) leaves the plane's tilt about it unobservable [m].
  double min_support_spread = 0.03;
  /// RANSAC on the ring; the inlier threshold grows with the ring's median depth z̄ as
  /// inlier_threshold + inlier_threshold_quadratic·z̄², because stereo depth noise grows with z².
  RansacConfig ransac;
  double inlier_threshold_quadratic = 0.004;           ///< growth of the inlier threshold with z̄² [1/m]
  /// Split ring (beyond the paper): a ring that lies partly inside the glass (a mask shrunk by a few
  /// pixels) also holds what is seen through it, behind the frame, where a loose threshold at range fits
  /// a plane between the two, with ring on both sides of it. More than this share of the ring in front of
  /// π_i and more than this share behind it (beyond the inlier threshold): rejected as low_inlier_ratio,
  /// the ring is not one plane. One side alone is no sign: a recessed frame has the wall face in front,
  /// an occluder stands in front, a pane shows the room behind. 1 turns it off [-].
  double split_ring_share = 0.02;
  OutlineSource outline = OutlineSource::MaskOutline;  ///< frame-width compensation, see OutlineSource
  double cloud_resolution = 0.1;                       ///< spacing of C_i (the map resolution) [m]
  // No depth_scale here: 16-bit depth carries its own (RgbdFrame::depth_scale, or the argument of
  // detect(depth, depth_scale, ...)), so one scale owner serves every path.
  double min_depth = 0.1;       ///< depth below this is invalid [m]
  double max_depth = 8.0;       ///< depth above this is invalid [m]
  double max_view_angle = 1.4;  ///< an outline ray further than this from π_i's normal is grazing [rad]
  double min_area = 0.01;       ///< polygons smaller than this are degenerate: rejected [m²]
  int border_margin = 1;        ///< a mask within this of the image border is truncated [px]
  /// Ring pixels in a strip narrower than ring_width between the mask and an image side are no frame
  /// evidence when their depth continues into the mask, |Δz| < border_strip_jump + border_strip_jump_rel·z
  /// (a mask stopping short of the border; when glass fills the view that strip is glass). A frame bar
  /// there is nearer than the glass beside it by more. The depth cue's smoothness step [m].
  double border_strip_jump = 0.1;
  double border_strip_jump_rel = 0.05;  ///< part of that step growing with depth z [-]
  /// Solid-surface test (beyond the paper): glass shows depth behind its ring's plane or none, so a
  /// proposal whose valid interior depth lies on that plane is a wall, a door or a poster that the
  /// segmenter took for glass. Interior depth within solid_plane_distance + inlier_threshold_quadratic·z²
  /// of π_i is on the plane [m].
  double solid_plane_distance = 0.05;
  double max_on_plane_share = 0.6;  ///< this share of valid interior depth on π_i or more: rejected [-]
  int min_interior_points = 30;     ///< fewer valid interior depth samples: the test is skipped [-]
  int max_interior_points = 2000;   ///< interior pixels sampled evenly at most (speed) [-]
  /// Solid-rim trim (beyond the paper): a network's mask grows or jitters a few pixels onto the frame
  /// around the glass, and the map's polygon union keeps the widest outline seen. Mask pixels whose
  /// depth lies on π_i (within solid_plane_distance + inlier_threshold_quadratic·z²), reached from outside
  /// the mask through such pixels, are peeled before the outline is taken, at most this deep: three cells
  /// of YOLOv8-seg's 160×160 mask prototypes at 640×640 input; a wider error is a wrong mask, not an
  /// outline error. 0 turns the trim off [px].
  int max_rim_trim = 12;

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Why an instance did not become a detection.
enum class DetectionRejection {
  LowConfidence,         ///< confidence < τ_s
  EmptyMask,             ///< the mask has no pixel
  TooFewBoundaryPoints,  ///< fewer than min_boundary_points ring pixels with valid depth
  PlaneFitFailed,        ///< RANSAC found no plane (collinear ring)
  LowInlierRatio,        ///< inlier ratio < min_inlier_ratio: the ring is not planar
  NarrowSupport,         ///< inliers spread less than min_support_spread across their main direction
  GrazingView,           ///< an outline ray meets π_i at more than max_view_angle from its normal
  DegeneratePolygon,     ///< polygon area < min_area
  SolidSurface,          ///< ≥ max_on_plane_share of the valid interior depth lies on π_i: not glass
};
inline constexpr std::size_t kDetectionRejectionCount = 9;
const char* toString(DetectionRejection reason);
/// True for the rejections that leave segmented glass without a plane (too little of its frame in
/// depth): the pane may be anywhere along its pixels' rays (CommittedSafety::observeUnresolved).
inline constexpr bool wantsPlane(DetectionRejection reason) {
  return reason == DetectionRejection::TooFewBoundaryPoints || reason == DetectionRejection::PlaneFitFailed ||
         reason == DetectionRejection::LowInlierRatio || reason == DetectionRejection::NarrowSupport;
}

/// One rejected instance.
struct RejectedInstance {
  int label = 0;  ///< GlassInstance::label
  DetectionRejection reason = DetectionRejection::LowConfidence;
  std::string detail;  ///< e.g. "12 boundary points (< 30)"
  /// Range from the camera of the nearest boundary-ring point with valid depth (its frame in view), where
  /// the ring was measured before the rejection; +∞ without one, NaN where it was not measured [m].
  double nearest_support = std::numeric_limits<double>::quiet_NaN();
};

/// Result of one frame.
struct FrameDetections {
  std::vector<GlassSurface> surfaces;  ///< accepted detections G_i (id -1, state Potential)
  std::vector<int> labels;             ///< GlassInstance::label of each surface
  std::vector<RejectedInstance> rejected;
};

/// Cumulative counters of a GlassDetector.
struct GlassDetectorStats {
  std::size_t frames = 0;     ///< frames processed [-]
  std::size_t instances = 0;  ///< instances seen and fitted or rejected [-]
  /// Instances seen through an opening (GlassInstance::behind_opening): not fitted, neither a surface
  /// nor a rejection [-].
  std::size_t behind_opening = 0;
  std::size_t accepted = 0;   ///< detections produced [-]
  std::size_t truncated = 0;  ///< of which partial views (mask on the image border) [-]
  std::size_t rim_trimmed = 0;         ///< accepted detections whose mask lost a solid rim [-]
  std::size_t rim_trimmed_pixels = 0;  ///< mask pixels those trims removed [-]
  std::size_t split_rings = 0;  ///< of the low_inlier_ratio rejections, split rings (split_ring_share) [-]
  std::array<std::size_t, kDetectionRejectionCount> rejected{};  ///< by DetectionRejection [-]
  std::size_t rejectedTotal() const;
};

/// Per-frame glass surface extraction. Not thread-safe (keeps counters); cheap to copy.
class GlassDetector {
 public:
  /// Validates intrinsics and config (glassnav::Error).
  explicit GlassDetector(PinholeIntrinsics intrinsics, GlassDetectorConfig config = {});

  /// Detects the glass surfaces of `instances` in `depth_m` (CV_32FC1 in m; 0, NaN and out-of-range
  /// values invalid) seen from `T_world_camera`. Throws glassnav::Error for a non-finite pose, a depth
  /// image of another type (16-bit depth needs its scale: the overloads below) or size, or a mask whose
  /// size differs from the depth image.
  FrameDetections detect(const cv::Mat& depth_m, const Eigen::Isometry3d& T_world_camera,
                         const std::vector<GlassInstance>& instances);
  /// The same for 16-bit depth `depth` (CV_16UC1 in 1/depth_scale m, 0 invalid) with its scale
  /// `depth_scale` [1/m] (1000 RealSense, 5000 TUM); glassnav::Error naming the value unless it is
  /// finite and > 0, or when `depth` is not CV_16UC1.
  FrameDetections detect(const cv::Mat& depth, double depth_scale, const Eigen::Isometry3d& T_world_camera,
                         const std::vector<GlassInstance>& instances);
  /// The same for a frame: its depth (CV_16UC1 with its own depth_scale [1/m], or CV_32FC1 in m) and its
  /// pose (required: glassnav::Error if missing; and for a depth_scale that is not finite and > 0).
  FrameDetections detect(const RgbdFrame& frame, const std::vector<GlassInstance>& instances);

  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }
  const GlassDetectorConfig& config() const { return config_; }
  const GlassDetectorStats& stats() const { return stats_; }

 private:
  /// `depth_scale` [1/m] applies to CV_16UC1 depth only (checked by the callers).
  FrameDetections detectScaled(const cv::Mat& depth, double depth_scale,
                               const Eigen::Isometry3d& T_world_camera,
                               const std::vector<GlassInstance>& instances);

  PinholeIntrinsics intrinsics_;
  GlassDetectorConfig config_;
  GlassDetectorStats stats_;
};

}  // namespace glassnav
