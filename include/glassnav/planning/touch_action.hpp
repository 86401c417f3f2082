#pragma once
/// @file
/// The touch action of subsec:touch_action. For a target surface with centroid c and unit normal n
/// toward the vehicle: a ready pose c + δ_s·n whose yaw turns the contact modules (body +x) to −n; an
/// approach from the current state arriving there moving toward the surface at v_touch (or at rest);
/// a touch segment toward c − δ_e·n at constant yaw and speed v_touch, which the executor stops at the
/// first contact event; and a return to the ready pose.

#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/planning/replanner.hpp"

#include <optional>

namespace glassnav {

/// Geometry of one touch action.
struct TouchAction {
  int surface_id = -1;                                ///< GlassSurface::id of the target
  Eigen::Vector3d target = Eigen::Vector3d::Zero();   ///< aim point on the surface: c or the crossing [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< n, unit, toward the vehicle [-]
  Eigen::Vector3d ready_position = Eigen::Vector3d::Zero();  ///< target + δ_s·n [m]
  Eigen::Vector3d end_position = Eigen::Vector3d::Zero();    ///< target − δ_e·n [m]
  Eigen::Vector3d touch_velocity = Eigen::Vector3d::Zero();  ///< −n·v_touch [m/s]
  double yaw = 0.0;  ///< aligns body +x with −n (horizontally) [rad]
  Eigen::Isometry3d T_world_body_ready = Eigen::Isometry3d::Identity();  ///< body pose at the ready pose
  Eigen::Isometry3d T_world_camera_ready =
      Eigen::Isometry3d::Identity();  ///< camera pose there (T_body_camera)
};

/// Plans the parts of a touch action; stateless apart from its configuration.
class TouchActionPlanner {
 public:
  explicit TouchActionPlanner(PlanningConfig config = {});

  /// The touch geometry for `surface` seen from `vehicle_position` [m] (which side n points to). With
  /// TouchTarget::Crossing and a `crossing` point (from the safety check) the aim point is the crossing
  /// projected onto the plane and moved toward the centroid until it lies inside the polygon at least
  /// crossing_margin from its edge (the centroid where the polygon is too small for that). Where −n is
  /// vertical the yaw faces the target from `vehicle_position`. Throws glassnav::Error for a surface with
  /// a degenerate polygon or non-finite input.
  TouchAction prepare(const GlassSurface& surface, const Eigen::Vector3d& vehicle_position,
                      const std::optional<Eigen::Vector3d>& crossing = std::nullopt) const;

  /// `action` aimed at `target` [m] instead (projected onto its plane): the same side, normal and yaw,
  /// its ready, end and body poses moved with it. Throws glassnav::Error for a non-finite target.
  TouchAction aimedAt(const TouchAction& action, const Eigen::Vector3d& target) const;

  /// Approach from `current` to the ready pose, arriving at touch_velocity along −n (at rest with
  /// arrive_at_rest) with the touch yaw, planned by `replanner` against its map.
  ReplanResult planApproach(const TouchAction& action, const VehicleState& current,
                            Replanner& replanner) const;

  /// Touch segment from the ready pose to the end position at constant yaw and constant speed
  /// v_touch; with arrive_at_rest it begins with a smooth ramp from rest to v_touch.
  MinSnapTrajectory planTouch(const TouchAction& action) const;

  /// Return from where the touch stopped to the ready pose, at rest there, at the touch yaw throughout.
  TrajectoryResult planReturn(const TouchAction& action, const VehicleState& stopped) const;

  /// Body pose at `position` [m] with `yaw` [rad] (roll and pitch zero).
  static Eigen::Isometry3d bodyPose(const Eigen::Vector3d& position, double yaw);

  const PlanningConfig& config() const { return config_; }

 private:
  /// Ready and end positions, touch velocity and ready poses from `a`'s target, normal and yaw.
  void place(TouchAction& a) const;

  PlanningConfig config_;
};

}  // namespace glassnav
