#pragma once
// Private: the ray-tracing pass of RgbdCamera (rgbd_trace.cpp).

#include "glassnav/geometry/camera.hpp"
#include "glassnav/sim/raycast.hpp"

#include <opencv2/core/mat.hpp>

namespace glassnav::sim_detail {

struct TraceStyle {
  Eigen::Vector3d light{0.35, 0.25, 0.9};        // direction toward the key light (world) [-]
  Eigen::Vector3d fill_light{-0.6, -0.4, 0.2};   // direction toward the fill light (world) [-]
  Eigen::Vector3d background{0.62, 0.66, 0.72};  // RGB where nothing is hit [-]
  Eigen::Vector3d tint{0.70, 0.86, 0.92};        // glass tint RGB [-]
  double glass_tint = 0.15;                      // blend weight per glass pane crossed [-]
  bool shade = true;                             // false: out.rgb is released, not computed
};

struct TraceOutput {
  cv::Mat depth;   // CV_32FC1, z of the nearest opaque surface [m], 0 if none
  cv::Mat glass;   // CV_8UC1, 1 where real glass lies in front of that surface
  cv::Mat labels;  // CV_16UC1, nearest pane in front of that surface (index + 1), 0 none
  cv::Mat behind;  // CV_16UC1, where that pane is an opening: the next pane behind it (index + 1), 0 none
  cv::Mat rgb;     // CV_8UC3 BGR
};

/// Traces one image at camera pose T (optical frame → world). Output images are (re)created with
/// cv::Mat::create, so buffers of the right size are reused.
void traceScene(const SceneRaycaster& rc, const PinholeIntrinsics& K, const Eigen::Isometry3d& T,
                const TraceStyle& style, TraceOutput& out);

}  // namespace glassnav::sim_detail
