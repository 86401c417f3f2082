#pragma once
/// @file
/// SegmenterNoise: the errors of a real segmentation network applied to the simulator's exact instance
/// masks (the paper's simulation uses exact masks, subsec:exp_planning). Masks grow or shrink by a few
/// pixels and their outlines jitter; whole frames are missed; confident false positives appear on opaque
/// surfaces (a textured wall); confidences jitter. Seeded; off by default so the benchmark keeps exact
/// masks (docs/SIMULATION.md, docs/PERCEPTION.md).

#include "glassnav/perception/glass_segmenter.hpp"

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace glassnav {

/// Parameters of SegmenterNoise (defaults: the degraded-mask model of docs/PERCEPTION.md).
struct SegmenterNoiseConfig {
  bool enabled = false;    ///< off: instances pass unchanged
  std::uint64_t seed = 1;  ///< random stream (the simulator replaces it by its run seed) [-]
  int max_grow = 6;        ///< each mask is dilated (> 0) or eroded (< 0) by a uniform amount in ±this [px]
  double outline_jitter = 2.0;  ///< amplitude of a smooth random displacement of the outline [px]
  int jitter_cell = 24;         ///< spacing of that displacement field's random nodes (its smoothness) [px]
  double miss_rate = 0.15;      ///< probability that a frame gives no instance at all [-]
  double false_positive_rate = 0.12;  ///< probability of one false positive on an opaque region per frame [-]
  double false_positive_confidence_min = 0.8;   ///< its confidence is uniform in [min, max] [-]
  double false_positive_confidence_max = 0.98;  ///< see false_positive_confidence_min [-]
  int false_positive_min_size = 40;   ///< side of the false-positive blob, uniform in [min, max] [px]
  int false_positive_max_size = 140;  ///< see false_positive_min_size [px]
  double confidence_jitter = 0.05;    ///< σ of Gaussian noise on every confidence, clamped to [0, 1] [-]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// What SegmenterNoise did.
struct SegmenterNoiseStats {
  std::size_t frames = 0;           ///< frames seen [-]
  std::size_t missed_frames = 0;    ///< frames whose instances were all dropped [-]
  std::size_t false_positives = 0;  ///< blobs added on opaque regions [-]
  std::size_t vanished = 0;         ///< instances eroded to nothing [-]
};

/// Degrades exact instances as a real segmenter would. Not thread-safe (one random stream).
class SegmenterNoise {
 public:
  /// Validates the config (glassnav::Error).
  explicit SegmenterNoise(SegmenterNoiseConfig config = {});

  /// The instances of one frame, degraded. `labels` is the frame's label image (CV_8UC1/CV_16UC1, 0 where
  /// no glass) and `depth` its depth (valid > 0: an opaque surface, where false positives are placed).
  /// Unchanged when the config is not enabled. Throws glassnav::Error for images of different sizes.
  std::vector<GlassInstance> apply(std::vector<GlassInstance> instances, const cv::Mat& labels,
                                   const cv::Mat& depth);

  const SegmenterNoiseConfig& config() const { return config_; }
  const SegmenterNoiseStats& stats() const { return stats_; }

 private:
  void degradeMask(GlassInstance& inst);
  bool addFalsePositive(std::vector<GlassInstance>& instances, const cv::Mat& labels, const cv::Mat& depth);

  SegmenterNoiseConfig config_;
  SegmenterNoiseStats stats_;
  std::mt19937_64 rng_;
};

}  // namespace glassnav
