#pragma once
// Depth seen through glass (docs/NAVIGATION.md, "Depth through glass"): a stereo camera sees what lies
// behind a pane, so a reading through glass proves the way open only up to the glass. These bounds are
// DepthImageView::clear_limit for the navigator's depth insertion: behind glass stays unobserved, and
// the committed-safe rule then never lets the vehicle's stop reach past a pane it has not resolved.
#include "glassnav/geometry/camera.hpp"
#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/perception/glass_segmenter.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <unordered_set>
#include <vector>

namespace glassnav::navigation_detail {

struct GlassDepthBoundsInput {
  const PinholeIntrinsics& k;
  const Eigen::Isometry3d& T_world_camera;
  int pixel_stride;   // the map's: only these pixels are read [px]
  double max_range;   // the map's: crossings beyond it bound nothing the map would clear [m]
  double resolution;  // the map's voxel: a ray within it of a polygon crosses it [m]
  // Known surfaces with the polygons the safety check uses: every state but Invalidated bounds the rays
  // crossing it; an instance seen mostly through an Invalidated one is that opening.
  const std::vector<GlassSurface>& known;
  const std::vector<GlassInstance>* instances = nullptr;  // this frame's, with ...
  const FrameDetections* detections = nullptr;            // ... what the detector made of them
};

/// Fills `limit` (CV_32FC1 of the image size, +inf where nothing bounds a ray) and `known_by` (CV_32SC1:
/// the id of the nearest known surface the ray crosses, -1 none) and returns the pixels (at the stride)
/// it bounds.
long glassDepthBounds(const GlassDepthBoundsInput& in, cv::Mat& limit, cv::Mat& known_by);

/// What the bounded readings would have shown free behind each known surface, kept until it is known:
/// the voxels (navigation_detail keys) along every `stride`-th bounded pixel's ray from its bound to its
/// reading (at most `depth_beyond` [m] past the bound), by the id in `known_by`. A touch that finds the
/// surface open makes them observed (CommittedSafety::markObserved). Sets stop growing at `cap` keys.
void collectSeenThrough(const GlassDepthBoundsInput& in, const DepthImageView& depth, const cv::Mat& limit,
                        const cv::Mat& known_by, int stride, double depth_beyond, std::size_t cap,
                        std::map<int, std::unordered_set<std::uint64_t>>& out);

}  // namespace glassnav::navigation_detail
