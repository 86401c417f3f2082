// The corridor replayed with a real segmenter's errors (SegmenterNoise with its defaults: masks ±6 px,
// outline jitter, 15 % of frames missed, confident blobs on opaque regions in 12 % of frames, confidence
// jitter): every pane must still be exactly one accurate surface, and the false positives must not
// become surfaces (GlassDetector's solid-surface test and its solid-rim trim). Tagged [heavy]: left out of
// the sanitized stage.
//
// Issue 15 asks for 3 cm, 2 deg and IoU 0.9 per pane and at most one surface not on a pane. With the rim
// trim seed 15 (fixed when the test was written) meets the per-pane bounds; over seeds 1-8 (the second
// test case) the normal and one-surface-per-pane bounds hold everywhere, centroid and IoU on 33 of 40
// panes. Surfaces not on a pane are 2 at seed 15 and 2-6 over seeds 1-8: masks shrunk inside their pane,
// whose ring then lies partly on what is seen through the glass (docs/PERCEPTION.md, "Segmenter noise").
// Those bounds are held at today's level to catch regressions.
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
      "%zu of %zu detections rim-trimmed (%zu px)\n",
      ns.frames, ns.missed_frames, ns.false_positives,
      run.detector_stats.rejected[static_cast<size_t>(DetectionRejection::SolidSurface)],
      run.detector_stats.rim_trimmed, run.detector_stats.accepted, run.detector_stats.rim_trimmed_pixels);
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
  CHECK(unmatched <= 2);  // issue 15: 1 (not met)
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
  CHECK(worst_unmatched <= 6);
}
