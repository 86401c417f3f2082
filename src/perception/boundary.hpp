#pragma once
// Private steps shared by GlassDetector and DepthCueSegmenter: the dilated boundary ring of a mask with
// its depth (MaskBoundary + ProjectToWorld of alg:window_detection, in the camera frame), the outline of
// a mask as pixel corners, and a plane fit on the ring whose inlier threshold follows depth noise.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/geometry/ransac.hpp"
#include "glassnav/perception/glass_segmenter.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace glassnav::perception_detail {

/// Depth image in metres or in scaled integer units, with the valid range.
struct DepthView {
  cv::Mat depth;           ///< CV_16UC1 (units of 1/scale m) or CV_32FC1 (m)
  double scale = 1.0;      ///< units per metre of CV_16UC1 [1/m]; ignored for CV_32FC1
  double min_depth = 0.1;  ///< [m]
  double max_depth = 8.0;  ///< [m]

  /// Depth at (u, v) in metres, or 0 when invalid or out of range.
  double at(int u, int v) const {
    const double z = depth.type() == CV_16UC1 ? depth.at<std::uint16_t>(v, u) / scale
                                              : static_cast<double>(depth.at<float>(v, u));
    return std::isfinite(z) && z >= min_depth && z <= max_depth ? z : 0.0;
  }
};

/// Throws glassnav::Error unless `depth` is a non-empty CV_16UC1 or CV_32FC1 image of the camera's size.
void checkDepthImage(const cv::Mat& depth, const PinholeIntrinsics& intrinsics, const char* who);

/// Ring points of one mask, camera frame.
struct Ring {
  std::vector<Eigen::Vector3d> points;  ///< back-projected ring pixels with valid depth [m]
  int ring_pixels = 0;                  ///< ring pixels inside the image (valid depth or not) [-]
  int valid_pixels = 0;                 ///< of which with valid depth, before subsampling [-]
};

/// The ring H_i: pixels within `width` (Chebyshev) of the mask, outside it and outside every mask in
/// `exclude` (a neighbouring pane's glass is not its frame), and not in a strip narrower than the ring
/// between the mask and an image side (within `width` of the side with the mask beside it toward the
/// inside) whose depth continues smoothly into the mask (|Δz| < strip_jump + strip_jump_rel·z). Such a strip is where the mask stops short of
/// the border, and when glass fills the view it is glass, so a plane fitted to it lies on whatever is
/// seen through (the floor and ceiling rows beyond a pane, at a depth that moves with the camera). A
/// frame bar in the strip is nearer than the glass beside it and stays, and so does the ring beside a
/// mask cut by the border. Points beyond `max_points` are subsampled evenly. `box` is the mask's
/// bounding box.
Ring maskRing(const cv::Mat& mask, const cv::Rect& box, int width, const DepthView& depth,
              const PinholeIntrinsics& intrinsics, const std::vector<const GlassInstance*>& exclude,
              int max_points, double strip_jump, double strip_jump_rel);

/// Convex hull of the mask's pixel squares (corners at ±0.5 px around each outermost pixel of a row),
/// in pixel coordinates: the outline of the area the mask covers.
std::vector<Eigen::Vector2d> maskOutlineHull(const cv::Mat& mask, const cv::Rect& box);

/// Median of the points' z (depth) [m]; 0 for no points.
double medianDepth(const std::vector<Eigen::Vector3d>& points);

/// The ring's inlier threshold base + quadratic·z̄² (z̄ the points' median depth) [m].
double ringThreshold(const std::vector<Eigen::Vector3d>& points, double base, double quadratic);

/// RANSAC on ring points with the inlier threshold ringThreshold(points, ransac.inlier_threshold, quadratic).
PlaneFit fitRingPlane(const std::vector<Eigen::Vector3d>& points, RansacConfig ransac, double quadratic);

/// Shares of `points` (camera frame) beyond `threshold` of `plane` on the camera's side and on the far side.
struct SideShares {
  double front = 0.0;   ///< nearer the camera than the plane [-]
  double behind = 0.0;  ///< farther [-]
};
SideShares sideShares(const std::vector<Eigen::Vector3d>& points, const Plane& plane, double threshold);

/// Valid depth inside a mask measured against a plane.
struct InteriorDepth {
  int valid = 0;     ///< sampled mask pixels with valid depth [-]
  int on_plane = 0;  ///< of which within the distance threshold of the plane [-]
  int in_front = 0;  ///< of which nearer the camera than the plane by more than the threshold [-]
  /// Share of the valid samples that are not behind the plane.
  double share() const { return valid > 0 ? static_cast<double>(on_plane + in_front) / valid : 0.0; }
};

/// Samples the mask's pixels (evenly, at most `max_points`), back-projects their valid depth and counts
/// those within base + quadratic·z² of `plane` (camera frame, normal toward the camera) and those nearer
/// than that: glass shows depth behind its ring's plane or none, while a solid surface lies on it, and
/// surfaces seen past a ring that is not a frame (a wall corner, a mask shrunk inside its pane whose ring
/// lies on the background) lie on it or come toward the camera.
InteriorDepth interiorOnPlane(const cv::Mat& mask, const cv::Rect& box, const DepthView& depth,
                              const PinholeIntrinsics& intrinsics, const Plane& plane, double base,
                              double quadratic, int max_points);

/// Peels the mask's solid rim: pixels whose valid depth lies on `plane` (signed distance toward the
/// camera, whose side the normal points to, in [−behind, base + quadratic·z²]): the frame face or wall
/// that a grown or jittered mask spills onto. Glass shows depth behind its plane or none, and so does
/// the frame's inner side seen through the glass next to its edge, which lies behind the face the ring
/// measured: `behind` is the ring's own noise, not the wider inlier threshold. Only pixels reached from
/// outside the mask through such pixels go, at most `max_width` px (8-connected steps) deep. Returns the
/// pixels removed; `out` is the trimmed mask (the input's size) when any were, untouched otherwise.
/// Invalid depth stops the peel, so holes next to the frame keep the mask as the segmenter drew it.
/// After a peel, a 3×3 opening removes what depth noise left of the rim (pixels just off the plane).
int trimSolidRim(const cv::Mat& mask, const cv::Rect& box, const DepthView& depth,
                 const PinholeIntrinsics& intrinsics, const Plane& plane, double behind, double base,
                 double quadratic, int max_width, cv::Mat& out);

/// Camera-frame ray through pixel (u, v) with unit z component.
inline Eigen::Vector3d pixelRay(const PinholeIntrinsics& k, double u, double v) {
  return {(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0};
}

}  // namespace glassnav::perception_detail
