#pragma once
// Small analytic scenes for the camera tests: a wall facing the camera, optionally a pane in front.

#include "glassnav/io/scene.hpp"
#include "glassnav/sim/camera_paths.hpp"
#include "glassnav/sim/rgbd_camera.hpp"

namespace glassnav::test {

/// A wall whose front face is the plane x = `wall_x` (large in y and z), camera space around the origin.
inline Scene wallScene(double wall_x) {
  Scene s;
  s.name = "wall";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  s.boxes.push_back({Eigen::Vector3d(wall_x, -20, -20), Eigen::Vector3d(wall_x + 0.2, 20, 20),
                     Eigen::Vector3d(0.8, 0.6, 0.4)});
  return s;
}

/// wallScene(3) plus a 1.0 × 0.8 m pane in the plane x = 2 (y ∈ [-0.5, 0.5], z ∈ [-0.4, 0.4]).
inline Scene paneScene(bool glass = true, double frame = 0.05) {
  Scene s = wallScene(3.0);
  ScenePane p;
  p.corners = {{2, -0.5, -0.4}, {2, 0.5, -0.4}, {2, 0.5, 0.4}, {2, -0.5, 0.4}};
  p.glass = glass;
  p.frame = frame;
  p.confidence = 0.8;
  s.panes.push_back(p);
  return s;
}

/// Camera at the origin looking along +x (image right = −y, image down = −z).
inline Eigen::Isometry3d lookingAlongX() {
  return lookAt(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
}

inline RgbdCameraConfig noiseless() {
  RgbdCameraConfig c;
  c.depth_noise = false;
  return c;
}

/// Camera-frame ray direction of pixel (u, v) with unit optical-axis component, in the world.
inline Eigen::Vector3d pixelRay(const RgbdCameraConfig& c, const Eigen::Isometry3d& T, int u, int v) {
  return T.linear() * c.intrinsics.backProject(u, v, 1.0);
}

}  // namespace glassnav::test
