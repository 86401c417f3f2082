// Example 2: one RGB-D frame through the glass detector (subsec:glass_detection, alg:window_detection,
// detection part). The simulated camera renders a frame of a bundled scene; the precomputed masks
// stand in for a segmentation network (any GlassSegmenter fits here); GlassDetector turns each mask
// into a glass surface G_i = (c_i, n_i, P_i, C_i). No middleware: images in, surfaces out.
//
//   02_detect_one_frame data/scenes/corridor.json
#include <glassnav/error.hpp>
#include <glassnav/io/scene.hpp>
#include <glassnav/perception/glass_detector.hpp>
#include <glassnav/perception/glass_segmenter.hpp>
#include <glassnav/sim/camera_paths.hpp>
#include <glassnav/sim/rgbd_camera.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

using namespace glassnav;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENE.json\n", argv[0]);
    return 2;
  }
  try {
    const Scene scene = loadScene(argv[1]);
    // A 320 × 240 camera in the middle of the corridor, looking at the windowed wall.
    RgbdCameraConfig camera_config;
    camera_config.intrinsics = {200.0, 200.0, 159.5, 119.5, 320, 240};
    const RgbdCamera camera(scene, camera_config);
    const Eigen::Vector3d eye(4.1, 1.0, 1.5), target(4.1, -1.25, 1.5);
    RgbdFrame frame = camera.render(lookAt(eye, target));

    // Segmentation: the frame's instance masks with their confidences.
    MaskSegmenter segmenter;
    const std::vector<GlassInstance> instances = segmenter.segment(frame);
    // Detection: ring → depth → world → RANSAC plane → outline polygon → centroid, normal, cloud.
    GlassDetector detector(camera_config.intrinsics);
    const FrameDetections detections = detector.detect(frame, instances);
    std::printf("frame: %d x %d, %zu instances, %zu detections, %zu rejected\n", frame.depth.cols,
                frame.depth.rows, instances.size(), detections.surfaces.size(), detections.rejected.size());
    for (const auto& r : detections.rejected)
      std::printf("  rejected instance %d: %s (%s)\n", r.label, toString(r.reason), r.detail.c_str());

    // Compare with the scene's truth: pane label − 1 is the scene pane.
    const auto truth = scene.paneGeometries();
    double worst = 0.0;
    for (size_t i = 0; i < detections.surfaces.size(); ++i) {
      const GlassSurface& s = detections.surfaces[i];
      const auto& pane = truth.at(static_cast<size_t>(detections.labels[i] - 1));
      const double centroid_error = (s.centroid - pane.centroid).norm();
      const double normal_error = unsignedAngle(s.normal, pane.normal) * 180.0 / M_PI;
      // A partial view only sees part of its pane: its centroid is that part's, not the pane's.
      if (!s.truncated) worst = std::max(worst, centroid_error);
      std::printf(
          "  pane %d: centroid (%.2f %.2f %.2f) error %.3f m, normal error %.1f deg, area %.2f m2 "
          "(truth %.2f), confidence %.2f%s, cloud %zu points\n",
          detections.labels[i] - 1, s.centroid.x(), s.centroid.y(), s.centroid.z(), centroid_error,
          normal_error, s.area(), pane.area, s.confidence, s.truncated ? ", cut by the image border" : "",
          s.cloud.size());
    }
    std::printf("worst centroid error of the panes in full view: %.3f m\n", worst);
    return detections.surfaces.empty() ? 1 : 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
