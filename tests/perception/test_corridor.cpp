// Accuracy on the corridor of data/scenes/corridor.json (paper Sec. V-B, fig:window_mapping): rendered
// in memory along corridor.traj.txt with the simulated camera's default noise. The two runs along the whole
// trajectory (156 frames, about a minute each under ASan) are tagged [heavy]: the sanitized stage keeps the
// two sweeps, which go through the same rendering, detection and association code on fewer frames.
#include "corridor_pipeline.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

using namespace glassnav;
using namespace glassnav::test;

namespace {
const std::vector<StampedPose>& corridorPoses() {
  static const std::vector<StampedPose> poses = readTrajectory(corridorPath("corridor.traj.txt"));
  return poses;
}
}  // namespace

TEST_CASE("corridor: every pane becomes one accurate surface from the given masks", "[heavy]") {
  MaskSegmenter seg;
  CorridorRun run = runCorridor(corridorPoses(), [&](const RgbdFrame& f) { return seg.segment(f); });
  REQUIRE(run.truth.size() == 5);
  std::printf("corridor (given masks): %zu detections, %zu rim-trimmed (%zu px), %zu split rings\n",
              run.detector_stats.accepted, run.detector_stats.rim_trimmed, run.detector_stats.rim_trimmed_pixels,
              run.detector_stats.split_rings);
  // Exact masks: the ring holds the frame and the wall round it, nothing seen through the glass.
  CHECK(run.detector_stats.split_rings == 0);
  std::vector<int> surfaces_per_pane(run.truth.size(), 0);
  for (const auto& s : run.map.surfaces()) {
    const int k = matchPane(s, run.truth);
    INFO("surface " << s.id << " at " << s.centroid.transpose() << " area " << s.area() << " obs "
                    << s.observations);
    CHECK(k >= 0);
    if (k < 0) continue;
    ++surfaces_per_pane[static_cast<size_t>(k)];
    const PaneError e = paneError(s, run.truth[static_cast<size_t>(k)]);
    INFO("pane " << k << ": centroid error " << e.centroid << " m, normal error " << e.normal * 180 / M_PI
                 << " deg, IoU " << e.iou);
    std::printf("corridor (given masks): pane %d: centroid error %.4f m (%+.4f m along the normal), normal error %.3f deg, IoU %.4f\n", k,
                e.centroid, e.offset, e.normal * 180 / M_PI, e.iou);
    CHECK(e.centroid <= 0.05);
    CHECK(e.normal <= 2.0 * M_PI / 180);
    CHECK(e.iou >= 0.9);
  }
  // Every pane is seen whole at least once (pane 0 in the opening turn) and is exactly one surface.
  for (size_t k = 0; k < run.truth.size(); ++k) {
    INFO("pane " << k);
    CHECK(run.seen_whole[k]);
    CHECK(surfaces_per_pane[k] == 1);  // found, and no duplicate
  }
  CHECK(run.truncated > 0);  // panes cut by the image border were integrated too
}

TEST_CASE("corridor: partial views of a pane entering the image grow into the whole pane") {
  // Standing in the corridor, turning from looking along it toward the windowed wall: panes enter the
  // image through its border and are first seen in part (fig:window_mapping, left column).
  MaskSegmenter seg;
  const auto poses = yawSweep({3.0, 0.6, 1.5}, -0.1, -1.05, 30);
  CorridorRun run = runCorridor(poses, [&](const RgbdFrame& f) { return seg.segment(f); });
  int unmatched = 0;
  const auto per_pane = surfacesPerPane(run, &unmatched);
  CHECK(unmatched == 0);
  CHECK(per_pane[1] == 1);  // x 3.3–4.9, seen whole at the end
  for (int c : per_pane) CHECK(c <= 1);
  // Pane 1's surface: created from a partial view, then grown to the whole pane.
  const CorridorEvent* first = nullptr;
  for (const auto& e : run.events)
    if (e.label == 2) {
      first = &e;
      break;
    }
  REQUIRE(first != nullptr);
  CHECK(first->truncated);
  CHECK(first->result.kind == AssociationKind::Created);
  const int id = first->result.id;
  const double full = run.map.surface(id).area();
  CHECK(run.area_by_frame[first->frame][static_cast<size_t>(id)] < 0.6 * full);
  double previous = 0;
  for (size_t f = first->frame; f < run.area_by_frame.size(); ++f) {
    const double a = run.area_by_frame[f][static_cast<size_t>(id)];
    CHECK(a >= 0.98 * previous);  // grows (simplification may shave a little)
    previous = a;
  }
  const PaneError e = paneError(run.map.surface(id), run.truth[1]);
  CHECK(e.centroid <= 0.05);
  CHECK(e.normal <= 2.0 * M_PI / 180);
  CHECK(e.iou >= 0.9);
}

TEST_CASE("corridor: a pane leaving the image as a thin strip stays one surface") {
  // Turning away from the wall: pane 1 is seen whole, then shrinks to a strip at the image border.
  MaskSegmenter seg;
  const auto poses = yawSweep({3.0, 0.6, 1.5}, -1.05, -0.1, 60);
  CorridorRun run = runCorridor(poses, [&](const RgbdFrame& f) { return seg.segment(f); });
  int unmatched = 0;
  const auto per_pane = surfacesPerPane(run, &unmatched);
  CHECK(unmatched == 0);
  CHECK(per_pane[1] == 1);
  for (int c : per_pane) CHECK(c <= 1);
  // Strips of the pane were integrated (by overlap share, not IoU) or rejected as too narrow.
  double smallest = 1e9;
  for (const auto& e : run.events)
    if (e.label == 2) {
      smallest = std::min(smallest, e.area);
      if (e.truncated) CHECK(e.result.kind == AssociationKind::Updated);
    }
  const double pane_area = 1.6 * 1.3;
  CHECK(smallest < 0.2 * pane_area);
  CHECK(run.map.stats().updated_by_overlap > 0);  // a strip with IoU < τ_i joined by its overlap share
  CHECK(run.detector_stats.rejected[static_cast<size_t>(DetectionRejection::NarrowSupport)] > 0);
  for (const auto& s : run.map.surfaces()) {
    const PaneError e = paneError(s, run.truth[static_cast<size_t>(matchPane(s, run.truth))]);
    if (matchPane(s, run.truth) == 1) CHECK(e.iou >= 0.9);
  }
}

TEST_CASE("corridor: the depth-cue segmenter finds every pane without a trained model", "[heavy]") {
  const RgbdCameraConfig camera_config;
  DepthCueSegmenter seg(camera_config.intrinsics);
  CorridorRun run = runCorridor(corridorPoses(), [&](const RgbdFrame& f) { return seg.segment(f); });
  int unmatched = 0;
  const auto per_pane = surfacesPerPane(run, &unmatched);
  // Regions are what the frame encloses minus what lies in front of the background (a tree touching the
  // frame), and far panes are seen with D435 noise, so outlines are looser than from the given masks.
  for (const auto& s : run.map.surfaces()) {
    const int k = matchPane(s, run.truth);
    if (k < 0) continue;
    const PaneError e = paneError(s, run.truth[static_cast<size_t>(k)]);
    INFO("pane " << k << ": centroid error " << e.centroid << " m, normal error " << e.normal * 180 / M_PI
                 << " deg, IoU " << e.iou);
    CHECK(e.centroid <= 0.15);
    CHECK(e.normal <= 2.0 * M_PI / 180);
    CHECK(e.iou >= 0.8);
  }
  CHECK(seg.stats().instances > 0);
  for (size_t k = 0; k < run.truth.size(); ++k) {
    INFO("pane " << k);
    CHECK(run.seen_whole[k]);
    CHECK(per_pane[k] == 1);  // the opening (pane 3) included: touch decides
  }
  CHECK(unmatched == 0);
}
