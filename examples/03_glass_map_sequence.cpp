// Example 3: a glass map over a sequence (subsec:glass_update, eq:union; the paper's incremental
// detection of subsec:exp_incremental). Each frame of a camera path through the corridor is rendered,
// segmented and detected as in example 2; GlassSurfaceMap associates every detection with the known
// surfaces (τ_n, τ_c, IoU τ_i) and unites the polygons, so partial views of a window grow into one
// surface instead of piling up as duplicates.
//
//   03_glass_map_sequence data/scenes/corridor.json data/scenes/corridor.traj.txt
#include <glassnav/error.hpp>
#include <glassnav/io/scene.hpp>
#include <glassnav/io/trajectory.hpp>
#include <glassnav/map/glass_surface_map.hpp>
#include <glassnav/perception/glass_detector.hpp>
#include <glassnav/perception/glass_segmenter.hpp>
#include <glassnav/sim/rgbd_camera.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

using namespace glassnav;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SCENE.json TRAJECTORY.txt\n", argv[0]);
    return 2;
  }
  try {
    const Scene scene = loadScene(argv[1]);
    const std::vector<StampedPose> poses = readTrajectory(argv[2]);
    RgbdCameraConfig camera_config;
    camera_config.intrinsics = {200.0, 200.0, 159.5, 119.5, 320, 240};
    const RgbdCamera camera(scene, camera_config);
    MaskSegmenter segmenter;
    GlassDetector detector(camera_config.intrinsics);
    GlassSurfaceMap map;

    RgbdFrame frame;
    for (size_t i = 0; i < poses.size(); ++i) {
      camera.render(poses[i].T_world_camera, i, frame);
      const FrameDetections d = detector.detect(frame, segmenter.segment(frame));
      map.integrate(d.surfaces);
      if (i % 30 == 0 || i + 1 == poses.size())
        std::printf("t = %5.2f s: %zu detections in this frame, %zu surfaces in the map\n",
                    poses[i].timestamp, d.surfaces.size(), map.size());
    }
    const GlassSurfaceMapStats& ms = map.stats();
    const GlassDetectorStats& ds = detector.stats();
    std::printf(
        "frames %zu, instances %zu, detections %zu (%zu partial), rejected %zu; map: %zu created, %zu "
        "updated (%zu by overlap share)\n",
        ds.frames, ds.instances, ds.accepted, ds.truncated, ds.rejectedTotal(), ms.created, ms.updated,
        ms.updated_by_overlap);

    // Which pane each surface is (nearest true centroid), and whether any pane has two surfaces.
    const auto truth = scene.paneGeometries();
    std::vector<int> surfaces_of_pane(truth.size(), 0);
    for (const GlassSurface& s : map.surfaces()) {
      size_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < truth.size(); ++k)
        if ((s.centroid - truth[k].centroid).norm() < best_d)
          best_d = (s.centroid - truth[k].centroid).norm(), best = k;
      ++surfaces_of_pane[best];
      std::printf(
          "  surface %d: pane %zu (%s), %d observations, area %.2f m2 of %.2f, centroid error %.3f m%s\n",
          s.id, best, scene.panes[best].glass ? "glass" : "opening", s.observations, s.area(),
          truth[best].area, best_d, map.isPartial(s.id) ? ", partial views only" : "");
    }
    int duplicates = 0, seen = 0;
    for (int n : surfaces_of_pane) duplicates += n > 1 ? n - 1 : 0, seen += n > 0;
    std::printf("surfaces: %zu, panes seen: %d of %zu, duplicates: %d\n", map.size(), seen, truth.size(),
                duplicates);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
