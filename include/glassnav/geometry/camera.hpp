#pragma once
/// @file
/// Pinhole intrinsics in the camera optical frame (x right, y down, z forward), shared by perception
/// (back-projection), io (camera.json) and sim (rendering).

#include "glassnav/error.hpp"

#include <Eigen/Core>

#include <cmath>
#include <optional>

namespace glassnav {

/// Pinhole camera intrinsics. Pixel (u, v) has its centre at integer coordinates.
struct PinholeIntrinsics {
  double fx = 525.0;  ///< focal length along x [px]
  double fy = 525.0;  ///< focal length along y [px]
  double cx = 319.5;  ///< principal point x [px]
  double cy = 239.5;  ///< principal point y [px]
  int width = 640;    ///< image width [px]
  int height = 480;   ///< image height [px]

  /// Throws glassnav::Error naming the field and value that is invalid.
  void validate() const {
    require(std::isfinite(fx) && fx > 0, "PinholeIntrinsics.fx", fx, "must be finite and > 0 px");
    require(std::isfinite(fy) && fy > 0, "PinholeIntrinsics.fy", fy, "must be finite and > 0 px");
    require(std::isfinite(cx), "PinholeIntrinsics.cx", cx, "must be finite");
    require(std::isfinite(cy), "PinholeIntrinsics.cy", cy, "must be finite");
    require(width > 0 && width <= 16384, "PinholeIntrinsics.width", width, "must be in [1, 16384] px");
    require(height > 0 && height <= 16384, "PinholeIntrinsics.height", height, "must be in [1, 16384] px");
  }

  /// Camera-frame point at depth z [m] (along the optical axis) behind pixel (u, v).
  Eigen::Vector3d backProject(double u, double v, double z) const {
    return {(u - cx) / fx * z, (v - cy) / fy * z, z};
  }
  /// Pixel of a camera-frame point in front of the camera, or nothing for z ≤ 0.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_camera) const {
    if (!(p_camera.z() > 0)) return std::nullopt;
    return Eigen::Vector2d(fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy);
  }
  bool inImage(double u, double v) const {
    return u > -0.5 && v > -0.5 && u < width - 0.5 && v < height - 0.5;
  }
};

}  // namespace glassnav
