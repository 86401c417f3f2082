#pragma once
// Test helpers of the navigation tests: analytic glass detections, a perfect-tracking flight loop
// with scripted contact events, and analytic depth images.

#include "glassnav/navigation/navigator.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"

#include <functional>
#include <string>
#include <vector>

namespace glassnav::test {

/// A single-frame detection (id −1, Potential) of the planar convex polygon `corners` [m].
GlassSurface makePane(const std::vector<Eigen::Vector3d>& corners, double confidence = 0.9);
/// A rectangle in the plane x = `x` spanning y ∈ [y0, y1], z ∈ [z0, z1] [m].
GlassSurface paneAtX(double x, double y0, double y1, double z0, double z1, double confidence = 0.9);

/// Intrinsics of the small test camera (80 × 60 px).
PinholeIntrinsics testIntrinsics();

/// A frame of the test camera from the body at (0, 0, 1.2) facing +x: a wall 3 m ahead, and a glass
/// instance (label 1, confidence 0.95) over the image centre whose frame ring has no depth, so the
/// detector rejects it for too few boundary points.
struct RinglessGlass {
  RgbdFrame frame;
  GlassInstance instance;
};
RinglessGlass ringlessGlass();
/// A navigator configuration for tests within `bounds` (defaults otherwise).
NavigatorConfig testConfig(const AxisAlignedBox& bounds, TouchPolicy policy = TouchPolicy::Paper);

/// Flies a navigator with perfect tracking: the vehicle is exactly where its commanded trajectory
/// says. Contact events come from `glass`: the first step at which a module tip has crossed a real
/// pane (inside its polygon) during Touching reports a Contact and stops the vehicle there.
struct Flight {
  explicit Flight(Navigator& navigator, const Eigen::Vector3d& start, double yaw = 0.0);

  Navigator& nav;
  double t = 0.0;
  double dt = 0.05;
  VehicleState state;
  std::vector<GlassSurface> glass;           ///< real glass panes that produce contact
  std::function<void(Flight&)> before_step;  ///< called before each step (detections, depth, events)
  std::function<void(Flight&)> after_step;   ///< called after each step with `command` set
  NavigatorCommand command;
  std::vector<Eigen::Vector3d> positions;  ///< vehicle positions, one per step
  std::vector<NavigatorMode> modes;        ///< modes, one per step
  std::vector<std::string> reasons;        ///< reason of every new trajectory
  int contacts = 0;                        ///< Contact events sent
  double min_glass_distance = 1e9;         ///< closest approach of the vehicle centre to real glass [m]

  /// One step: before_step, step(), after_step, then the state advances by dt.
  void once();
  /// Steps until `done` holds after a step or `max_time` [s] of flight passed; returns `done`'s value.
  bool runUntil(const std::function<bool(const Flight&)>& done, double max_time);
  /// runUntil the mode is Reached or Hovering and the vehicle is at rest.
  bool runToEnd(double max_time);
  /// Body pose of the current state.
  Eigen::Isometry3d bodyPose() const;
  /// True when mode `m` occurred.
  bool visited(NavigatorMode m) const;
};

/// Depth image [m] (CV_32F-like row-major floats) seen from `T_world_camera` of the axis-aligned
/// box [min, max]: the analytic ray-box distance along the optical axis; 0 where the ray misses.
std::vector<float> boxDepth(const PinholeIntrinsics& k, const Eigen::Isometry3d& T_world_camera,
                            const Eigen::Vector3d& min, const Eigen::Vector3d& max, double max_range = 8.0);
/// Camera optical frame at `position` looking along world +x (image x = −y, image y = −z).
Eigen::Isometry3d cameraLookingAlongX(const Eigen::Vector3d& position);
/// Points on a grid of `spacing` [m] covering the axis-aligned box's faces, as a wall for the map.
std::vector<Eigen::Vector3d> boxSurfacePoints(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                                              double spacing = 0.05);

}  // namespace glassnav::test
