#pragma once
/// @file
/// One RGB-D frame with its glass masks and pose: what TumSequenceReader yields, TumSequenceWriter
/// stores and the simulated camera (glassnav::sim) renders.

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <map>
#include <optional>
#include <string>

namespace glassnav {

/// Per-instance segmentation confidence: mask label → confidence in [0, 1] [-].
using MaskConfidence = std::map<int, double>;

/// An RGB-D frame. Images share the size of the camera (PinholeIntrinsics::width × height).
struct RgbdFrame {
  double timestamp = 0.0;       ///< time of the RGB image [s]
  cv::Mat rgb;                  ///< CV_8UC3, BGR (OpenCV order)
  cv::Mat depth;                ///< CV_16UC1, depth along the optical axis in 1/depth_scale m; 0 = invalid
  double depth_scale = 5000.0;  ///< depth units per metre [1/m]
  /// CV_16UC1 glass instance labels, 0 = background, k = instance k (pane k − 1 in a rendered scene).
  /// Empty when the frame has no mask.
  cv::Mat mask;
  /// Optional CV_16UC1 second instance label per pixel where two instances overlap (0 = none), e.g. a
  /// pane seen through an opening whose instance `mask` holds there (RgbdCamera). Kept in memory only:
  /// sequences store `mask`.
  cv::Mat mask_overlap;
  /// Confidence of each instance; a label present in `mask` but absent here has confidence 1.0.
  MaskConfidence confidence;
  /// Pose of the camera's optical frame in the world (maps camera → world); empty if unknown.
  std::optional<Eigen::Isometry3d> T_world_camera;
  std::string rgb_file;  ///< path of the RGB image relative to the sequence directory ("" if none)

  /// Depth in metres, CV_32FC1, 0 = invalid.
  cv::Mat depthMetres() const {
    cv::Mat out;
    if (!depth.empty()) depth.convertTo(out, CV_32F, 1.0 / depth_scale);
    return out;
  }
  /// Confidence of instance `label`: the stored value, else 1.0 [-].
  double confidenceOf(int label) const {
    const auto it = confidence.find(label);
    return it == confidence.end() ? 1.0 : it->second;
  }
};

}  // namespace glassnav
