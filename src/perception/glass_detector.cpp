// GlassDetector: detection part of alg:window_detection (subsec:glass_detection).
#include "glassnav/perception/glass_detector.hpp"

#include "boundary.hpp"
#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon.hpp"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numeric>
#include <optional>
#include <string>

namespace glassnav {

using namespace perception_detail;

void GlassDetectorConfig::validate() const {
  require(confidence_threshold >= 0.0 && confidence_threshold <= 1.0,
          "GlassDetectorConfig.confidence_threshold", confidence_threshold, "must be in [0, 1]");
  require(ring_width >= 1 && ring_width <= 64, "GlassDetectorConfig.ring_width", ring_width,
          "must be in [1, 64] px");
  require(min_boundary_points >= 3, "GlassDetectorConfig.min_boundary_points", min_boundary_points,
          "must be >= 3");
  require(max_boundary_points >= min_boundary_points, "GlassDetectorConfig.max_boundary_points",
          max_boundary_points, "must be >= min_boundary_points");
  require(min_inlier_ratio > 0.0 && min_inlier_ratio <= 1.0, "GlassDetectorConfig.min_inlier_ratio",
          min_inlier_ratio, "must be in (0, 1]");
  require(std::isfinite(min_support_spread) && min_support_spread >= 0,
          "GlassDetectorConfig.min_support_spread", min_support_spread, "must be >= 0 m");
  ransac.validate();
  require(std::isfinite(inlier_threshold_quadratic) && inlier_threshold_quadratic >= 0,
          "GlassDetectorConfig.inlier_threshold_quadratic", inlier_threshold_quadratic, "must be >= 0 1/m");
  require(std::isfinite(cloud_resolution) && cloud_resolution > 0, "GlassDetectorConfig.cloud_resolution",
          cloud_resolution, "must be > 0 m");
  require(std::isfinite(min_depth) && min_depth >= 0, "GlassDetectorConfig.min_depth", min_depth,
          "must be >= 0 m");
  require(std::isfinite(max_depth) && max_depth > min_depth, "GlassDetectorConfig.max_depth", max_depth,
          "must be > min_depth m");
  require(max_view_angle > 0 && max_view_angle < M_PI / 2, "GlassDetectorConfig.max_view_angle",
          max_view_angle, "must be in (0, pi/2) rad");
  require(std::isfinite(min_area) && min_area >= 0, "GlassDetectorConfig.min_area", min_area,
          "must be >= 0 m^2");
  require(border_margin >= 1 && border_margin <= 64, "GlassDetectorConfig.border_margin", border_margin,
          "must be in [1, 64] px");
  require(std::isfinite(solid_plane_distance) && solid_plane_distance > 0,
          "GlassDetectorConfig.solid_plane_distance", solid_plane_distance, "must be > 0 m");
  require(max_on_plane_share > 0 && max_on_plane_share <= 1, "GlassDetectorConfig.max_on_plane_share",
          max_on_plane_share, "must be in (0, 1] (1: only all-solid interiors are rejected)");
  require(min_interior_points >= 1, "GlassDetectorConfig.min_interior_points", min_interior_points,
          "must be >= 1");
  require(std::isfinite(border_strip_jump) && border_strip_jump >= 0, "GlassDetectorConfig.border_strip_jump",
          border_strip_jump, "must be >= 0 m");
  require(std::isfinite(border_strip_jump_rel) && border_strip_jump_rel >= 0,
          "GlassDetectorConfig.border_strip_jump_rel", border_strip_jump_rel, "must be >= 0");
  require(split_ring_share >= 0 && split_ring_share <= 1, "GlassDetectorConfig.split_ring_share",
          split_ring_share, "must be in [0, 1]");
  require(max_rim_trim >= 0 && max_rim_trim <= 256, "GlassDetectorConfig.max_rim_trim", max_rim_trim,
          "must be in [0, 256] px");
  require(max_interior_points >= min_interior_points, "GlassDetectorConfig.max_interior_points",
          max_interior_points, "must be >= min_interior_points");
}

const char* toString(DetectionRejection reason) {
  switch (reason) {
    case DetectionRejection::LowConfidence:
      return "low_confidence";
    case DetectionRejection::EmptyMask:
      return "empty_mask";
    case DetectionRejection::TooFewBoundaryPoints:
      return "too_few_boundary_points";
    case DetectionRejection::PlaneFitFailed:
      return "plane_fit_failed";
    case DetectionRejection::LowInlierRatio:
      return "low_inlier_ratio";
    case DetectionRejection::NarrowSupport:
      return "narrow_support";
    case DetectionRejection::GrazingView:
      return "grazing_view";
    case DetectionRejection::DegeneratePolygon:
      return "degenerate_polygon";
    case DetectionRejection::SolidSurface:
      return "solid_surface";
  }
  return "unknown";
}

std::size_t GlassDetectorStats::rejectedTotal() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::size_t{0});
}

GlassDetector::GlassDetector(PinholeIntrinsics intrinsics, GlassDetectorConfig config)
    : intrinsics_(intrinsics), config_(std::move(config)) {
  intrinsics_.validate();
  config_.validate();
}

FrameDetections GlassDetector::detect(const cv::Mat& depth_m, const Eigen::Isometry3d& T_world_camera,
                                      const std::vector<GlassInstance>& instances) {
  if (depth_m.type() == CV_16UC1)
    fail("GlassDetector: CV_16UC1 depth needs its depth_scale (pass the frame, or the scale with it)");
  return detectScaled(depth_m, 1.0, T_world_camera, instances);
}

FrameDetections GlassDetector::detect(const cv::Mat& depth, double depth_scale,
                                      const Eigen::Isometry3d& T_world_camera,
                                      const std::vector<GlassInstance>& instances) {
  if (!(std::isfinite(depth_scale) && depth_scale > 0))
    fail("GlassDetector: depth_scale must be finite and > 0 units/m (got ", depth_scale, ")");
  if (!depth.empty() && depth.type() != CV_16UC1)
    fail("GlassDetector: depth with a depth_scale must be CV_16UC1 (got OpenCV type ", depth.type(),
         "; CV_32FC1 metres take no scale)");
  return detectScaled(depth, depth_scale, T_world_camera, instances);
}

FrameDetections GlassDetector::detect(const RgbdFrame& frame, const std::vector<GlassInstance>& instances) {
  if (!frame.T_world_camera)
    fail("GlassDetector: frame at t=", frame.timestamp, " (", frame.rgb_file, ") has no camera pose");
  if (!(std::isfinite(frame.depth_scale) && frame.depth_scale > 0))
    fail("GlassDetector: frame depth_scale must be finite and > 0 units/m (got ", frame.depth_scale, ")");
  return detectScaled(frame.depth, frame.depth_scale, *frame.T_world_camera, instances);
}

namespace {

void checkPose(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) fail("GlassDetector: T_world_camera is not finite (NaN or inf in the pose)");
  const Eigen::Matrix3d R = T.linear();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(err < 1e-6))
    fail("GlassDetector: T_world_camera rotation is not orthonormal (|RᵀR − I| = ", err, ")");
}

// sqrt of the middle eigenvalue of the inliers' covariance: their spread across the main direction.
double supportSpread(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& inliers) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k : inliers) mean += points[static_cast<size_t>(k)];
  mean /= static_cast<double>(inliers.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int k : inliers) {
    const Eigen::Vector3d d = points[static_cast<size_t>(k)] - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(inliers.size());
  const Eigen::Vector3d ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov, Eigen::EigenvaluesOnly).eigenvalues();
  return std::sqrt(std::max(ev(1), 0.0));
}

void checkMasks(const cv::Mat& depth, const std::vector<GlassInstance>& instances) {
  for (const auto& inst : instances) {
    if (inst.mask.type() != CV_8UC1 || inst.mask.size() != depth.size())
      fail("GlassDetector: mask of instance ", inst.label, " is ", inst.mask.cols, "x", inst.mask.rows,
           " (OpenCV type ", inst.mask.type(), ") but the depth image is ", depth.cols, "x", depth.rows,
           " (expected CV_8UC1 of that size)");
  }
}

struct Rejection {
  DetectionRejection reason;
  std::string why;
  double nearest_support = std::numeric_limits<double>::quiet_NaN();  // [m], RejectedInstance
};

// The nearest ring point's range (+inf without one) [m].
double nearestRange(const Ring& ring) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : ring.points) best = std::min(best, p.norm());
  return best;
}

// What a frame's instances share: its depth, pose and the config's derived values.
struct DetectionContext {
  const DepthView& view;
  const PinholeIntrinsics& intrinsics;
  const GlassDetectorConfig& config;
  const Eigen::Isometry3d& T_world_camera;
  const Eigen::Matrix3d& R;  // T_world_camera.linear()
  double cos_grazing;
  std::size_t& split_rings;  // GlassDetectorStats::split_rings
};

// The ring's plane, with enough well-spread support, and not a plane between the frame and what the
// ring sees through the glass (GlassDetectorConfig::split_ring_share).
std::optional<Rejection> fitRing(const Ring& ring, const GlassDetectorConfig& c, PlaneFit& fit,
                                 std::size_t& split_rings) {
  if (static_cast<int>(ring.points.size()) < c.min_boundary_points)
    return Rejection{DetectionRejection::TooFewBoundaryPoints,
                     detail::concat(ring.points.size(), " boundary points with valid depth of ",
                                    ring.ring_pixels, " ring pixels (< ", c.min_boundary_points, ")")};
  RansacConfig ransac = c.ransac;
  ransac.inlier_threshold =
      ringThreshold(ring.points, c.ransac.inlier_threshold, c.inlier_threshold_quadratic);
  fit = fitPlaneRansac(ring.points, ransac);
  if (!fit.ok())
    return Rejection{DetectionRejection::PlaneFitFailed, detail::concat("RANSAC: ", toString(fit.status))};
  if (fit.inlier_ratio < c.min_inlier_ratio)
    return Rejection{DetectionRejection::LowInlierRatio,
                     detail::concat("inlier ratio ", fit.inlier_ratio, " (< ", c.min_inlier_ratio, ")")};
  if (c.split_ring_share < 1.0) {
    const SideShares off = sideShares(ring.points, fit.plane, ransac.inlier_threshold);
    if (off.front > c.split_ring_share && off.behind > c.split_ring_share) {
      ++split_rings;
      return Rejection{DetectionRejection::LowInlierRatio,
                       detail::concat("split ring: ", off.front, " of it in front of its plane and ", off.behind,
                                      " behind (> ", c.split_ring_share,
                                      " each), a plane between the frame and what is seen through the glass")};
    }
  }
  const double spread = supportSpread(ring.points, fit.inliers);
  if (spread < c.min_support_spread)
    return Rejection{DetectionRejection::NarrowSupport,
                     detail::concat("inliers spread ", spread, " m across (< ", c.min_support_spread, ")")};
  return std::nullopt;
}

// The mask's boundary ring H_i and its plane; a rejection keeps the nearest ring point's range.
std::optional<Rejection> fitBoundaryPlane(const GlassInstance& inst, const cv::Rect& box,
                                          const std::vector<const GlassInstance*>& others,
                                          const DetectionContext& ctx, Ring& ring, PlaneFit& fit) {
  const GlassDetectorConfig& c = ctx.config;
  ring = maskRing(inst.mask, box, c.ring_width, ctx.view, ctx.intrinsics, others, c.max_boundary_points,
                  c.border_strip_jump, c.border_strip_jump_rel);
  std::optional<Rejection> why = fitRing(ring, c, fit, ctx.split_rings);
  if (why) why->nearest_support = nearestRange(ring);
  return why;
}


// A solid surface (a wall in the mask) has its interior depth on the ring's plane; glass does not.
std::optional<Rejection> checkInterior(const GlassInstance& inst, const cv::Rect& box, const Plane& plane_c,
                                       const DetectionContext& ctx) {
  const GlassDetectorConfig& c = ctx.config;
  const InteriorDepth interior =
      interiorOnPlane(inst.mask, box, ctx.view, ctx.intrinsics, plane_c, c.solid_plane_distance,
                      c.inlier_threshold_quadratic, c.max_interior_points);
  if (interior.valid >= c.min_interior_points && interior.share() >= c.max_on_plane_share)
    return Rejection{DetectionRejection::SolidSurface,
                     detail::concat(interior.on_plane, " of ", interior.valid,
                                    " interior depth samples on the ring's plane and ", interior.in_front,
                                    " in front of it (", interior.share(), " >= ", c.max_on_plane_share,
                                    ")")};
  return std::nullopt;
}

// The outline in the camera frame, on plane_c; false where a ray of the mask outline grazes the plane.
// The mask outline is taken after the solid rim is peeled (trimmed: the pixels removed).
bool cameraOutline(const GlassInstance& inst, const cv::Rect& box, const Ring& ring, const PlaneFit& fit,
                   const Plane& plane_c, const DetectionContext& ctx,
                   std::vector<Eigen::Vector3d>& outline_c, int& trimmed) {
  const GlassDetectorConfig& c = ctx.config;
  if (c.outline != OutlineSource::MaskOutline) {
    for (int k : fit.inliers) outline_c.push_back(plane_c.project(ring.points[static_cast<size_t>(k)]));
    return true;
  }
  cv::Mat peeled;
  trimmed = trimSolidRim(inst.mask, box, ctx.view, ctx.intrinsics, plane_c, fit.rms, c.solid_plane_distance,
                         c.inlier_threshold_quadratic, c.max_rim_trim, peeled);
  const cv::Mat& mask = trimmed > 0 ? peeled : inst.mask;
  for (const auto& px : maskOutlineHull(mask, box)) {
    const Eigen::Vector3d ray = pixelRay(ctx.intrinsics, px.x(), px.y());
    const double denom = plane_c.normal.dot(ray);
    // The normal points toward the camera, so a ray that meets the plane has denom < 0.
    if (!(-denom >= ctx.cos_grazing * ray.norm())) return false;
    outline_c.push_back(ray * (-plane_c.offset / denom));
  }
  return true;
}

// The world-frame surface of a camera-frame outline on plane_c: its convex hull in a frame centred on
// the area centroid c_i.
std::optional<Rejection> worldSurface(const std::vector<Eigen::Vector3d>& outline_c, const Plane& plane_c,
                                      const DetectionContext& ctx, GlassSurface& s) {
  const Eigen::Isometry3d& T_world_camera = ctx.T_world_camera;
  const Eigen::Vector3d n_w = ctx.R * plane_c.normal;
  const Eigen::Vector3d on_plane = T_world_camera * (-plane_c.offset * plane_c.normal);
  Eigen::Vector3d hint = Eigen::Vector3d::Zero();
  for (const auto& p : outline_c) hint += p;
  hint = T_world_camera * (hint / static_cast<double>(std::max<size_t>(outline_c.size(), 1)));
  PlaneFrame frame = PlaneFrame::fromPlane(Plane::fromPointNormal(on_plane, n_w), hint);
  std::vector<Eigen::Vector2d> pts2;
  pts2.reserve(outline_c.size());
  for (const auto& p : outline_c) pts2.push_back(frame.to2d(T_world_camera * p));
  Polygon2 polygon = convexHull(std::move(pts2));
  const double a = area(polygon);
  if (isDegenerate(polygon) || a < ctx.config.min_area)
    return Rejection{DetectionRejection::DegeneratePolygon,
                     detail::concat("polygon area ", a, " m^2 (< ", ctx.config.min_area, ")")};
  // Re-centre the frame on the area centroid c_i, so that frame.origin == centroid.
  const Eigen::Vector2d c2 = areaCentroid(polygon);
  frame.origin = frame.to3d(c2);
  for (auto& q : polygon) q -= c2;
  s.centroid = frame.origin;
  s.normal = frame.normal;
  s.frame = frame;
  s.polygon = std::move(polygon);
  return std::nullopt;
}

// Instance i of a frame through every stage: its surface in s, or why it was rejected.
std::optional<Rejection> detectInstance(const std::vector<GlassInstance>& instances, size_t i,
                                        const DetectionContext& ctx, GlassSurface& s, int& trimmed) {
  const GlassInstance& inst = instances[i];
  const GlassDetectorConfig& c = ctx.config;
  if (!(inst.confidence >= c.confidence_threshold))
    return Rejection{
        DetectionRejection::LowConfidence,
        detail::concat("confidence ", inst.confidence, " (< tau_s ", c.confidence_threshold, ")")};
  // Trust the segmenter's box only when it lies in the image; otherwise measure it.
  const cv::Rect image(0, 0, inst.mask.cols, inst.mask.rows);
  cv::Rect box = inst.box;
  if (box.area() == 0 || (box & image) != box) box = cv::boundingRect(inst.mask);
  if (box.area() == 0 || cv::countNonZero(inst.mask(box)) == 0)
    return Rejection{DetectionRejection::EmptyMask, "mask has no pixel"};
  std::vector<const GlassInstance*> others;
  for (size_t j = 0; j < instances.size(); ++j)  // seen through an opening: inside that opening's mask
    if (j != i && !instances[j].behind_opening) others.push_back(&instances[j]);
  Ring ring;
  PlaneFit fit;
  if (auto why = fitBoundaryPlane(inst, box, others, ctx, ring, fit)) return why;
  // From here on the ring was measured: a rejection says how near its frame is (the navigator's depth
  // bounds take a mask with no frame in view for the known pane it looks through, never one with it).
  const auto measured = [&](Rejection why) {
    why.nearest_support = nearestRange(ring);
    return why;
  };
  // Camera frame: the plane's normal toward the camera (at the origin), the side it is seen from.
  Plane plane_c = fit.plane;
  if (plane_c.offset < 0) plane_c = plane_c.flipped();
  // The view before the interior: seen edge-on, glass shows through itself what stands on its own plane
  // (the far frame post), so the interior test would call it a solid surface, a verdict that lets its
  // rays clear space; a grazing view is never taken for a solid surface.
  std::vector<Eigen::Vector3d> outline_c;
  if (!cameraOutline(inst, box, ring, fit, plane_c, ctx, outline_c, trimmed))
    return measured(
        Rejection{DetectionRejection::GrazingView,
                  detail::concat("outline ray more than ", c.max_view_angle, " rad from the plane normal")});
  if (auto why = checkInterior(inst, box, plane_c, ctx)) return measured(std::move(*why));
  if (auto why = worldSurface(outline_c, plane_c, ctx, s)) return measured(std::move(*why));
  s.cloud = samplePolygonCloud(s.frame, s.polygon, c.cloud_resolution);
  s.support_points = static_cast<int>(fit.inliers.size());
  s.observations = 1;
  s.confidence = inst.confidence;
  s.truncated = touchesBorder(inst.mask, box, c.border_margin);
  return std::nullopt;
}

}  // namespace

FrameDetections GlassDetector::detectScaled(const cv::Mat& depth, double depth_scale,
                                            const Eigen::Isometry3d& T_world_camera,
                                            const std::vector<GlassInstance>& instances) {
  checkPose(T_world_camera);
  checkDepthImage(depth, intrinsics_, "GlassDetector");
  checkMasks(depth, instances);
  ++stats_.frames;
  const DepthView view{depth, depth_scale, config_.min_depth, config_.max_depth};
  const Eigen::Matrix3d R = T_world_camera.linear();
  const DetectionContext ctx{
      view, intrinsics_, config_, T_world_camera, R, std::cos(config_.max_view_angle), stats_.split_rings};

  FrameDetections out;
  for (size_t i = 0; i < instances.size(); ++i) {
    const GlassInstance& inst = instances[i];
    if (inst.behind_opening) {  // its ring would be the opening's frame: never fitted
      ++stats_.behind_opening;
      continue;
    }
    ++stats_.instances;
    GlassSurface s;
    int trimmed = 0;
    if (std::optional<Rejection> why = detectInstance(instances, i, ctx, s, trimmed)) {
      ++stats_.rejected[static_cast<size_t>(why->reason)];
      out.rejected.push_back({inst.label, why->reason, std::move(why->why), why->nearest_support});
      continue;
    }
    ++stats_.accepted;
    if (s.truncated) ++stats_.truncated;
    if (trimmed > 0) ++stats_.rim_trimmed;
    stats_.rim_trimmed_pixels += static_cast<size_t>(trimmed);
    out.surfaces.push_back(std::move(s));
    out.labels.push_back(inst.label);
  }
  return out;
}

}  // namespace glassnav
