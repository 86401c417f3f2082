#pragma once
// Analytic RGB-D views of rectangular glass panes for the perception and map tests: each pane sits in an
// opaque frame band on its plane; depth sees through the glass to a background plane, as a stereo camera
// does. Everything is computed per pixel ray, so the truth is exact.
#include "glassnav/geometry/camera.hpp"
#include "glassnav/geometry/plane.hpp"
#include "glassnav/geometry/polygon.hpp"
#include "glassnav/io/rgbd_frame.hpp"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace glassnav::test {

/// A rectangular pane: `center`, unit `normal`, in-plane frame from PlaneFrame::fromPlane.
struct SynthPane {
  Eigen::Vector3d center = {3, 0, 1.2};
  Eigen::Vector3d normal = {-1, 0, 0};
  double width = 1.0;                ///< along the frame's u axis [m]
  double height = 1.2;               ///< along v [m]
  double frame = 0.06;               ///< opaque band outside the glass [m]
  bool glass_depth_invalid = false;  ///< depth 0 on the glass instead of the background

  PlaneFrame planeFrame() const {
    return PlaneFrame::fromPlane(Plane::fromPointNormal(center, normal), center);
  }
  Polygon2 outline() const {
    return {{-width / 2, -height / 2},
            {width / 2, -height / 2},
            {width / 2, height / 2},
            {-width / 2, height / 2}};
  }
  std::vector<Eigen::Vector3d> cornersWorld() const { return planeFrame().to3d(outline()); }
};

struct SynthOptions {
  PinholeIntrinsics intrinsics;
  double background_distance = 3.0;  ///< background plane this far behind each pane, parallel [m]; 0: nothing
  bool wall = false;                 ///< true: outside the frame the pane's plane continues as an opaque wall
  double noise_sigma = 0.0;          ///< σ(z) = noise_sigma + noise_quadratic·z² [m]
  double noise_quadratic = 0.0;      ///< [1/m]
  std::uint64_t seed = 1;
  double depth_scale = 5000.0;
};

/// Camera optical frame at `eye` looking at `target`, image up toward +z.
inline Eigen::Isometry3d lookAtPose(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

/// Renders depth (CV_16UC1), mask (CV_16UC1, pane i → label i + 1), rgb (grey) and the pose.
inline RgbdFrame renderSynthetic(const std::vector<SynthPane>& panes, const Eigen::Isometry3d& T_world_camera,
                                 const SynthOptions& o = {}) {
  const auto& K = o.intrinsics;
  RgbdFrame f;
  f.depth_scale = o.depth_scale;
  f.depth = cv::Mat::zeros(K.height, K.width, CV_16UC1);
  f.mask = cv::Mat::zeros(K.height, K.width, CV_16UC1);
  f.rgb = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(128, 128, 128));
  f.T_world_camera = T_world_camera;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<PlaneFrame> frames;
  for (const auto& p : panes) frames.push_back(p.planeFrame());
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d origin = T_world_camera.translation();
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray_c((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d d = R * ray_c;  // t along d is the depth z
      double depth = 0;
      double best_t = 1e18;
      bool best_is_wall = false;
      int label = 0;
      for (size_t i = 0; i < panes.size(); ++i) {
        const auto& pf = frames[i];
        const double denom = pf.normal.dot(d);
        if (std::abs(denom) < 1e-12) continue;
        const double t = pf.normal.dot(pf.origin - origin) / denom;
        const Eigen::Vector2d q = pf.to2d(origin + t * d);
        const double hw = panes[i].width / 2, hh = panes[i].height / 2, fr = panes[i].frame;
        const bool in_glass = std::abs(q.x()) <= hw && std::abs(q.y()) <= hh;
        const bool in_frame = std::abs(q.x()) <= hw + fr && std::abs(q.y()) <= hh + fr;
        if (t <= 0 || !(in_frame || o.wall)) continue;
        // Coplanar panes share one wall: a pane's glass or frame wins over another pane's wall.
        const bool is_wall = !in_frame;
        const bool nearer = t < best_t - 1e-9 || (t < best_t + 1e-9 && best_is_wall && !is_wall);
        if (!nearer) continue;
        best_t = t;
        best_is_wall = is_wall;
        label = 0;
        depth = t;
        if (in_glass) {
          label = static_cast<int>(i) + 1;
          depth = 0;
          if (!panes[i].glass_depth_invalid && o.background_distance > 0) {
            // Background plane parallel to the pane, background_distance further from the camera.
            const double side = pf.normal.dot(origin - pf.origin) > 0 ? 1.0 : -1.0;
            const Eigen::Vector3d bo = pf.origin - side * o.background_distance * pf.normal;
            depth = pf.normal.dot(bo - origin) / denom;
          }
        }
      }
      if (best_t == 1e18 && o.background_distance > 0 && !panes.empty()) {
        // Nothing hit: the background of the first pane, if in front.
        const auto& pf = frames[0];
        const double denom = pf.normal.dot(d);
        const double side = pf.normal.dot(origin - pf.origin) > 0 ? 1.0 : -1.0;
        const Eigen::Vector3d bo = pf.origin - side * o.background_distance * pf.normal;
        if (std::abs(denom) > 1e-12) {
          const double t = pf.normal.dot(bo - origin) / denom;
          if (t > 0) depth = t;
        }
      }
      if (depth > 0 && (o.noise_sigma > 0 || o.noise_quadratic > 0))
        depth += (o.noise_sigma + o.noise_quadratic * depth * depth) * gauss(rng);
      if (depth > 0 && depth < 60000.0 / o.depth_scale)
        f.depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(depth * o.depth_scale));
      f.mask.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(label);
    }
  return f;
}

/// IoU of a surface's polygon with the true outline of `pane`, both on the surface's plane frame.
template <typename Surface, typename IouFn>
double outlineIou(const Surface& s, const SynthPane& pane, IouFn iou) {
  Polygon2 truth;
  for (const auto& c : pane.cornersWorld()) truth.push_back(s.frame.to2d(c));
  return iou(s.polygon, counterClockwise(truth));
}

}  // namespace glassnav::test
