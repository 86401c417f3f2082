#pragma once
// The corridor of data/scenes/corridor.json rendered in memory by the simulated camera (default noise)
// and run through a segmenter, GlassDetector and GlassSurfaceMap: shared by the accuracy tests.
#include "glassnav/geometry/polygon_ops.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/io/trajectory.hpp"
#include "glassnav/io/truth.hpp"
#include "glassnav/map/glass_surface_map.hpp"
#include "glassnav/perception/depth_cue_segmenter.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/sim/camera_paths.hpp"
#include "glassnav/sim/rgbd_camera.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace glassnav::test {

inline std::string corridorPath(const std::string& name) {
  return std::string(GLASSNAV_SOURCE_DIR) + "/data/scenes/" + name;
}

/// Errors of one map surface against a true pane.
struct PaneError {
  double centroid = 0;  ///< [m]
  double offset = 0;    ///< of which along the true normal (the frame's face vs the glass) [m], signed
  double normal = 0;    ///< [rad], unsigned
  double iou = 0;       ///< polygon IoU on the surface's plane [-]
};

inline PaneError paneError(const GlassSurface& s, const PaneTruth& t) {
  PaneError e;
  e.centroid = (s.centroid - t.centroid).norm();
  e.offset = (s.centroid - t.centroid).dot(t.normal.normalized());
  e.normal = unsignedAngle(s.normal, t.normal);
  Polygon2 truth;
  for (const auto& c : t.corners) truth.push_back(s.frame.to2d(c));
  e.iou = iou(s.polygon, counterClockwise(truth));
  return e;
}

/// The true pane a surface belongs to: the one covering most of the surface's polygon (at least half,
/// with normals within 0.3 rad), else -1.
inline int matchPane(const GlassSurface& s, const std::vector<PaneTruth>& truth) {
  int best = -1;
  double best_share = 0.5;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (unsignedAngle(s.normal, truth[i].normal) > 0.3) continue;
    Polygon2 t;
    for (const auto& c : truth[i].corners) t.push_back(s.frame.to2d(c));
    const double share = intersectionArea(s.polygon, counterClockwise(t)) / s.area();
    if (share > best_share) best_share = share, best = static_cast<int>(i);
  }
  return best;
}

/// One integrated detection.
struct CorridorEvent {
  std::size_t frame = 0;
  int label = 0;    ///< instance label (the pane's label for MaskSegmenter)
  double area = 0;  ///< detection polygon area [m²]
  bool truncated = false;
  IntegrationResult result;
};

/// Pipeline state after each frame.
struct CorridorRun {
  std::vector<CorridorEvent> events;
  GlassDetectorStats detector_stats;
  Scene scene;
  std::vector<PaneTruth> truth;
  GlassSurfaceMap map;
  std::vector<std::vector<double>> area_by_frame;  ///< [frame][surface id] polygon area [m²]
  std::size_t detections = 0, truncated = 0;
  /// Per pane (index = label − 1): its mask appeared whole (off the image border) in some frame.
  std::vector<bool> seen_whole;
};

/// Renders `poses` of the corridor with `camera_config` and integrates every frame segmented by `segment`.
template <typename Segment>
CorridorRun runCorridor(const std::vector<StampedPose>& poses, Segment&& segment,
                        RgbdCameraConfig camera_config = {}, GlassDetectorConfig detector_config = {}) {
  CorridorRun run;
  run.scene = loadScene(corridorPath("corridor.json"));
  run.truth = sceneTruth(run.scene);
  const RgbdCamera camera(run.scene, camera_config);
  GlassDetector detector(camera_config.intrinsics, detector_config);
  run.seen_whole.assign(run.truth.size(), false);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    RgbdFrame frame = camera.render(poses[i].T_world_camera, i);
    for (const auto& inst : instancesFromLabels(frame.mask, {}))
      if (inst.label >= 1 && inst.label <= static_cast<int>(run.truth.size()) &&
          !touchesBorder(inst.mask, inst.box))
        run.seen_whole[static_cast<size_t>(inst.label - 1)] = true;
    const auto found = detector.detect(frame, segment(frame));
    run.detections += found.surfaces.size();
    for (const auto& s : found.surfaces) run.truncated += s.truncated;
    for (std::size_t k = 0; k < found.surfaces.size(); ++k) {
      const auto& d = found.surfaces[k];
      run.events.push_back({i, found.labels[k], d.area(), d.truncated, run.map.integrate(d)});
    }
    std::vector<double> areas;
    for (const auto& s : run.map.surfaces()) areas.push_back(s.area());
    run.area_by_frame.push_back(areas);
  }
  run.detector_stats = detector.stats();
  return run;
}

/// Poses at `eye` turning in yaw from `yaw0` to `yaw1` [rad] (0: along +x) in `count` steps, 10 Hz.
inline std::vector<StampedPose> yawSweep(const Eigen::Vector3d& eye, double yaw0, double yaw1, int count) {
  std::vector<StampedPose> poses;
  for (int i = 0; i < count; ++i) {
    const double yaw = yaw0 + (yaw1 - yaw0) * i / std::max(count - 1, 1);
    const Eigen::Vector3d target = eye + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.02);
    poses.push_back({0.1 * i, lookAt(eye, target)});
  }
  return poses;
}

/// Surfaces of `run` per true pane (matchPane), and the unmatched ones.
inline std::vector<int> surfacesPerPane(const CorridorRun& run, int* unmatched = nullptr) {
  std::vector<int> count(run.truth.size(), 0);
  for (const auto& s : run.map.surfaces()) {
    const int k = matchPane(s, run.truth);
    if (k >= 0)
      ++count[static_cast<size_t>(k)];
    else if (unmatched)
      ++*unmatched;
  }
  return count;
}

}  // namespace glassnav::test
