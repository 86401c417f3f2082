#pragma once
/// @file
/// The contact-based baseline of subsec:exp_planning, an adaptation of Tiercel (Mulgaonkar et al. 2020):
/// vision is ignored (depth still maps what it sees, so glass stays invisible), the vehicle flies its
/// standard trajectories at normal speed behind a protective bumper, and a bumper contact stops it. The
/// region around the contact point is then marked occupied in the volumetric map's glass layer (depth
/// never clears it), the vehicle backs off and replans. Planning uses the same VolumetricMap and
/// Replanner as the proposed navigator, so the comparison isolates the contact strategy.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/navigation/navigator.hpp"
#include "glassnav/planning/replanner.hpp"

#include <memory>
#include <optional>

namespace glassnav {

/// Parameters of ContactBasedNavigator.
struct ContactBasedConfig {
  double bumper_radius = 0.30;            ///< radius of the protective bumper sphere around the centre [m]
  double mark_radius = 0.30;              ///< region around a contact point marked occupied [m]
  double back_off_distance = 0.6;         ///< distance flown back from a contact before replanning [m]
  double goal_tolerance = 0.15;           ///< the goal is reached within this distance [m]
  double rest_speed = 0.05;               ///< and below this speed [m/s]
  double collision_check_interval = 0.2;  ///< new depth is checked against the trajectory this often [s]
  double collision_horizon = 4.0;         ///< look-ahead of that check [s]
  double retry_interval = 1.0;            ///< while no path is found, replan this often [s]
  PlanningConfig planning;                ///< dynamics and replanner (the proposed navigator's defaults)
  VolumetricMapConfig volumetric;         ///< octree, collision radius, bounds

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Counters of the baseline.
struct ContactBasedStats {
  int replans = 0;            ///< standard trajectories planned [-]
  int failed_replans = 0;     ///< of which found no feasible path [-]
  int collision_replans = 0;  ///< replans because new depth hit the trajectory [-]
  int bumper_contacts = 0;    ///< contacts reported by the bumper [-]
  long marked_voxels = 0;     ///< voxels marked occupied around contact points [-]
  NavigatorTiming timing;     ///< where its time went (no detection, no surface map) [s]
};

/// The baseline's navigator: the same step()/NavigatorCommand contract as Navigator (modes Following,
/// Returning while backing off, Hovering without a path, Reached). Not thread-safe: call from one loop.
class ContactBasedNavigator {
 public:
  /// Validates `config` and `intrinsics` (glassnav::Error).
  ContactBasedNavigator(PinholeIntrinsics intrinsics, ContactBasedConfig config = {});
  ~ContactBasedNavigator();
  ContactBasedNavigator(ContactBasedNavigator&&) noexcept;
  ContactBasedNavigator& operator=(ContactBasedNavigator&&) noexcept;

  /// Sets a new goal [m]; throws glassnav::Error for a non-finite one.
  void setGoal(const Eigen::Vector3d& goal);
  void clearGoal();
  /// Integrates a depth image into the volumetric map.
  void addDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera);
  /// The bumper touched something at `contact_point` [m] at time `t` [s]: the vehicle has stopped; the
  /// next step() marks the region and backs off. Throws glassnav::Error for non-finite input.
  void addBumperContact(double t, const Eigen::Vector3d& contact_point);
  /// Advances the baseline at time `t` [s] with the vehicle's state. Never throws for planning outcomes.
  NavigatorCommand step(double t, const VehicleState& state);

  NavigatorMode mode() const;
  std::optional<Eigen::Vector3d> goal() const;
  const VolumetricMap& volumetricMap() const;
  VolumetricMap& volumetricMap();
  const ContactBasedStats& stats() const;
  const ContactBasedConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glassnav
