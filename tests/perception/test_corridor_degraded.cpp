// The corridor replayed with a real segmenter's errors (SegmenterNoise with its defaults: masks ±6 px,
// outline jitter, 15 % of frames missed, confident blobs on opaque regions in 12 % of frames, confidence
// jitter): every pane must still be exactly one accurate surface, and the false positives must not
// become surfaces (GlassDetector's solid-surface test, its solid-rim trim and its split-ring test).
// Tagged [heavy]: left out of the sanitized stage.
//
// Issue 15 asks for 3 cm, 2 deg and IoU 0.9 per pane and at most one surface not on a pane. Seed 15
// (fixed when the test was written) meets all of them. Over seeds 1-8 (the second test case) the normal
// and one-surface-per-pane bounds hold everywhere, centroid and IoU on 33 of 40 panes; surfaces not on
// a pane are 0-1 per seed (2-6 before the split-ring test): noise blobs across a concave corner,
// whose interior lies partly on the ring's plane and partly behind it (docs/PERCEPTION.md, "Segmenter
// noise"). Those bounds are held at today's level to catch regressions.
#include "corridor_pipeline.hpp"
#include "glassnav/sim/segmenter_noise.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>

using namespace glassnav;
using namespace glassnav::test;

namespace {

struct DegradedRun {
  CorridorRun run;
  SegmenterNoiseStats noise;
};

DegradedRun degradedCorridor(std::uint64_t seed) {
  static const std::vector<StampedPose> poses = readTrajectory(corridorPath("corridor.traj.txt"));
  SegmenterNoiseConfig nc;
  nc.enabled = true;
  nc.seed = seed;
  SegmenterNoise noise(nc);
  MaskSegmenter seg;
  CorridorRun run =
      runCorridor(poses, [&](const RgbdFrame& f) { return noise.apply(seg.segment(f), f.mask, f.depth); });
  return {std::move(run), noise.stats()};
}

}  // namespace

TEST_CASE("corridor: degraded masks still give one accurate surface per pane and no wall surface",
          "[heavy]") {
  const DegradedRun d = degradedCorridor(15);
  const CorridorRun& run = d.run;
  const SegmenterNoiseStats& ns = d.noise;
  std::printf(
      "degraded corridor: %zu frames, %zu missed, %zu false positives; %zu solid_surface rejections; "
      "%zu of %zu detections rim-trimmed (%zu px); %zu split rings rejected\n",
      ns.frames, ns.missed_frames, ns.false_positives,
      run.detector_stats.rejected[static_cast<size_t>(DetectionRejection::SolidSurface)],
      run.detector_stats.rim_trimmed, run.detector_stats.accepted, run.detector_stats.rim_trimmed_pixels,
      run.detector_stats.split_rings);
  CHECK(ns.missed_frames >= 10);    // about 15 % of 150
  CHECK(ns.false_positives >= 10);  // about 12 % of 150
  int unmatched = 0;
  const std::vector<int> per_pane = surfacesPerPane(run, &unmatched);
  for (const auto& s : run.map.surfaces()) {
    const int k = matchPane(s, run.truth);
    if (k < 0) continue;
    const PaneError e = paneError(s, run.truth[static_cast<size_t>(k)]);
    std::printf(
        "degraded corridor: pane %d: centroid error %.4f m (%+.4f m along the normal), normal error %.3f deg, "
        "IoU %.4f\n",
        k, e.centroid, e.offset, e.normal * 180 / M_PI, e.iou);
    CHECK(e.centroid <= 0.03);
    CHECK(e.normal <= 2.0 * M_PI / 180);
    CHECK(e.iou >= 0.9);
  }
  std::printf("degraded corridor: %d surfaces from false positives\n", unmatched);
  for (size_t k = 0; k < per_pane.size(); ++k) {
    INFO("pane " << k);
    CHECK(per_pane[k] == 1);
  }
  CHECK(unmatched <= 1);  // issue 15's bound
  CHECK(run.detector_stats.rejected[static_cast<size_t>(DetectionRejection::SolidSurface)] > 0);
  CHECK(run.detector_stats.rim_trimmed > 0);
}

TEST_CASE("corridor: degraded masks over eight noise seeds", "[heavy]") {
  double worst_centroid = 0, worst_normal = 0, worst_iou = 1;
  int worst_unmatched = 0, panes_within = 0, panes = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const DegradedRun d = degradedCorridor(seed);
    int unmatched = 0;
    const std::vector<int> per_pane = surfacesPerPane(d.run, &unmatched);
    for (size_t k = 0; k < per_pane.size(); ++k) {
      INFO("seed " << seed << ", pane " << k);
      CHECK(per_pane[k] == 1);
    }
    for (const auto& s : d.run.map.surfaces()) {
      const int k = matchPane(s, d.run.truth);
      if (k < 0) continue;
      const PaneError e = paneError(s, d.run.truth[static_cast<size_t>(k)]);
      worst_centroid = std::max(worst_centroid, e.centroid);
      worst_normal = std::max(worst_normal, e.normal);
      worst_iou = std::min(worst_iou, e.iou);
      ++panes;
      panes_within += e.centroid <= 0.03 && e.normal <= 2.0 * M_PI / 180 && e.iou >= 0.9;
    }
    worst_unmatched = std::max(worst_unmatched, unmatched);
    std::printf("degraded corridor, seed %d: %d surfaces not on a pane\n", static_cast<int>(seed), unmatched);
  }
  std::printf(
      "degraded corridor, seeds 1-8: %d of %d panes within 3 cm, 2 deg and IoU 0.9; worst centroid %.4f m, "
      "normal %.3f deg, IoU %.4f; at most %d surfaces not on a pane\n",
      panes_within, panes, worst_centroid, worst_normal * 180 / M_PI, worst_iou, worst_unmatched);
  CHECK(worst_normal <= 2.0 * M_PI / 180);  // issue 15's bound
  // Not yet issue 15's bounds (3 cm, IoU 0.9, one surface off the panes): today's level, for regressions.
  CHECK(worst_centroid <= 0.08);
  CHECK(worst_iou >= 0.85);
  CHECK(panes_within >= 32);
  CHECK(worst_unmatched <= 1);  // issue 15's bound
}

// A mask eroded by 4 px lies inside its pane, and its ring holds the frame on some sides and, on the
// others, what is seen through the glass: the ground and the far wall outside, behind the frame. At 4-6 m
// the ring's inlier threshold (~0.1 m) fits a plane between the two, 50-70 deg off the pane, with ring on
// both sides of it: a split ring, rejected (GlassDetectorConfig::split_ring_share).
TEST_CASE("corridor: a ring partly inside the glass gives no plane through what is behind it") {
  static const std::vector<StampedPose> poses = readTrajectory(corridorPath("corridor.traj.txt"));
  const Scene scene = loadScene(corridorPath("corridor.json"));
  const std::vector<PaneTruth> truth = sceneTruth(scene);
  const RgbdCameraConfig cc;
  const RgbdCamera camera(scene, cc);
  MaskSegmenter seg;
  GlassDetectorConfig off;
  off.split_ring_share = 1.0;
  int wrong_off = 0, wrong_on = 0, right_on = 0;
  GlassDetector without(cc.intrinsics, off), with(cc.intrinsics);
  for (std::size_t i : {35, 55, 70, 85, 90, 95, 125}) {
    const RgbdFrame frame = camera.render(poses[i].T_world_camera, i);
    std::vector<GlassInstance> eroded = seg.segment(frame);
    for (auto& inst : eroded) {
      cv::erode(inst.mask, inst.mask, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9)));
      inst.box = cv::boundingRect(inst.mask);
    }
    const auto angleOf = [&](const FrameDetections& r, std::size_t k) {
      return unsignedAngle(r.surfaces[k].normal, truth[static_cast<size_t>(r.labels[k] - 1)].normal);
    };
    const FrameDetections a = without.detect(frame, eroded), b = with.detect(frame, eroded);
    for (std::size_t k = 0; k < a.surfaces.size(); ++k) wrong_off += angleOf(a, k) > 10 * M_PI / 180;
    for (std::size_t k = 0; k < b.surfaces.size(); ++k) {
      INFO("frame " << i << ", pane " << b.labels[k] << ": " << angleOf(b, k) * 180 / M_PI << " deg off");
      CHECK(angleOf(b, k) <= 5 * M_PI / 180);  // one detection of a far pane from an eroded mask
      wrong_on += angleOf(b, k) > 10 * M_PI / 180;
      right_on += angleOf(b, k) <= 2 * M_PI / 180;
    }
  }
  std::printf("eroded corridor masks: %d planes > 10 deg off without the split-ring test, %d with it (%d within "
              "2 deg; %zu split rings)\n",
              wrong_off, wrong_on, right_on, with.stats().split_rings);
  CHECK(wrong_off >= 5);
  CHECK(wrong_on == 0);
  CHECK(with.stats().split_rings >= 5);
  CHECK(right_on >= 8);
}
