#pragma once
/// @file
/// A synthetic RGB-D camera that sees glass the way a stereo depth camera does: panes are invisible to
/// depth (the ray continues to what lies behind), their frames are not. It renders depth (D435-like
/// noise, quantised), shaded RGB with a faint glass tint, and the glass instance masks a segmenter
/// would report — for every pane, glass or opening — with per-instance confidence.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/io/rgbd_frame.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/sim/raycast.hpp"

#include <Eigen/Geometry>

#include <cstdint>

namespace glassnav {

/// What depth shows where a glass pane is in front of the nearest opaque surface.
enum class GlassDepth {
  SeeThrough,  ///< the depth of what lies behind the glass (stereo matching the background)
  Invalid,     ///< 0 (a hole), as some sensors report on glass
};

/// Configuration of RgbdCamera. Noise defaults model an Intel RealSense D435 (the paper's camera).
struct RgbdCameraConfig {
  PinholeIntrinsics intrinsics;    ///< pinhole model [px]
  double min_range = 0.1;          ///< depth closer than this is invalid [m]
  double max_range = 8.0;          ///< depth beyond this is invalid [m]
  double depth_scale = 5000.0;     ///< depth units per metre of the 16-bit image [1/m]
  bool depth_noise = true;         ///< add Gaussian depth noise σ(z) = sigma_constant + sigma_quadratic·z²
  double sigma_constant = 0.001;   ///< σ at z = 0 [m]
  double sigma_quadratic = 0.002;  ///< growth of σ with z² [1/m]
  GlassDepth glass_depth = GlassDepth::SeeThrough;  ///< depth behind glass (openings never block depth)
  double glass_tint = 0.15;      ///< blend weight of the glass tint per pane crossed, in [0, 1] [-]
  double mask_dropout = 0.0;     ///< probability that a visible instance is missing from a frame's mask [-]
  double mask_edge_noise = 0.0;  ///< amplitude of the smooth random displacement of mask edges [px]
  std::uint64_t seed = 1;        ///< seed of depth noise and mask perturbations
  /// Shade the RGB image. A consumer of depth and labels only (the closed-loop simulator, whose segmenter
  /// reads the labels) turns it off: the frame's rgb is then empty and depth, mask and confidences are
  /// the same as with it on.
  bool render_rgb = true;

  /// Throws glassnav::Error naming the field and value.
  void validate() const;
};

/// The synthetic RGB-D camera. render() is const and deterministic: the same pose, frame index and seed
/// give the same images.
class RgbdCamera {
 public:
  /// Validates `config` and the scene (glassnav::Error) and prepares the scene for ray casting.
  explicit RgbdCamera(const Scene& scene, RgbdCameraConfig config = {});

  /// Renders one frame at `T_world_camera` (optical frame → world). `frame_index` selects the noise
  /// realisation (seeded by config.seed). The result has rgb (CV_8UC3 BGR), depth (CV_16UC1,
  /// 1/depth_scale m, 0 invalid), mask (CV_16UC1, label k = scene pane k − 1, only the glass/opening
  /// area where visible, never the frame), mask_overlap (where that pane is an opening, the pane seen
  /// through it: an opening hides nothing behind it), confidence of every label present
  /// (ScenePane::confidence), depth_scale and T_world_camera; timestamp 0 and rgb_file empty.
  RgbdFrame render(const Eigen::Isometry3d& T_world_camera, std::uint64_t frame_index = 0) const;
  /// As render(), into `out`: its image buffers are reused when they have the right size and are not
  /// shared with another cv::Mat, so a simulator loop allocates nothing per frame.
  void render(const Eigen::Isometry3d& T_world_camera, std::uint64_t frame_index, RgbdFrame& out) const;

  /// Noise-free depth along the optical axis [m] as CV_32FC1 (0: nothing within max_range, or glass
  /// with GlassDepth::Invalid); not quantised.
  cv::Mat renderTrueDepth(const Eigen::Isometry3d& T_world_camera) const;

  const RgbdCameraConfig& config() const { return config_; }
  const SceneRaycaster& raycaster() const { return raycaster_; }

 private:
  RgbdCameraConfig config_;
  SceneRaycaster raycaster_;
};

}  // namespace glassnav
