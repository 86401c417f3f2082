#pragma once
/// @file
/// The contact-based baseline of subsec:exp_planning, an adaptation of Tiercel (Mulgaonkar et al. 2020):
/// vision is ignored (depth still maps what it sees, so glass stays invisible), the vehicle flies its
/// standard trajectories at normal speed behind a protective bumper, and a bumper contact stops it. The
/// region around the contact point is then marked occupied in the volumetric map's glass layer (depth
/// never clears it), the vehicle backs off and replans. Every plan goes through the same MotionPlanner
/// as the proposed navigator's (bounds-margin retries, moving-start handling, the state clipped to the
/// limits) over the same kind of VolumetricMap, with the navigator's parameters in the simulator, so the
/// comparison isolates the contact strategy.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/navigation/flight_config.hpp"
#include "glassnav/navigation/navigator.hpp"
#include "glassnav/planning/motion_planner.hpp"
#include "glassnav/planning/replanner.hpp"

#include <memory>
#include <optional>

namespace glassnav {

/// Parameters of ContactBasedNavigator: the FlightConfig block every navigator flies with (goal tolerance,
/// rest speed, bounds margin, collision checks, planning, motion_tuning, volumetric; the simulator gives
/// it the navigator's block, SimulatorConfig::contactBased()) and the baseline's own bumper fields.
struct ContactBasedConfig : FlightConfig {
  /// Radius of the protective bumper sphere around the centre [m]. Tiercel (Mulgaonkar et al. 2020) is
  /// the source of the strategy only (fly behind a protective cage, map what it hits); the sizes here
  /// are this project's choice, not the paper's: the bumper encloses the 0.25 m body sphere
  /// (PlanningConfig::vehicle_radius) with 5 cm to spare, so it meets an obstacle before the body does
  /// (validate() requires it larger than planning.vehicle_radius).
  double bumper_radius = 0.30;
  /// Ball around a contact point marked occupied [m]: the bumper's size (this project's choice). A
  /// contact gives one point of an unseen obstacle; a ball as large as the bumper blocks a patch of it
  /// about the bumper's width, so that the next plan moves off the contact by that much, not by a voxel.
  double mark_radius = 0.30;
  double back_off_distance = 0.6;  ///< distance flown back from a contact before replanning [m]
  /// Where the full back-off would end where the map is not free (a mark or a mapped obstacle behind
  /// the vehicle), it is shortened by this factor, up to back_off_retries times (0.6, 0.36, 0.22, 0.13
  /// of it): the back-off is flown without a collision check, so it must not end in what the map
  /// holds, and a shorter one still moves off the contact [-].
  double back_off_shrink = 0.6;
  int back_off_retries = 4;     ///< see back_off_shrink [-]
  double retry_interval = 1.0;  ///< while no path is found, replan this often [s]

  /// Throws glassnav::Error naming the field and value of the first invalid field (FlightConfig's as
  /// ContactBasedConfig.<field>), then of the first inconsistent pair: FlightConfig's rules and
  /// bumper_radius > planning.vehicle_radius.
  void validate() const;
};

/// Counters of the baseline.
struct ContactBasedStats {
  int replans = 0;            ///< standard trajectories planned [-]
  int failed_replans = 0;     ///< of which found no feasible path [-]
  int collision_replans = 0;  ///< replans because new depth hit the trajectory [-]
  int bumper_contacts = 0;    ///< contacts reported by the bumper [-]
  long marked_voxels = 0;     ///< voxels marked occupied around contact points [-]
  int step_outs = 0;          ///< straight moves out of the map's clearance before a plan (stepOutTarget) [-]
  NavigatorTiming timing;     ///< where its time went (no detection, no surface map) [s]
};

/// The baseline's navigator: the same step()/NavigatorCommand contract as Navigator (modes Following,
/// also while braking from a speed no trajectory starts from; Returning while backing off or stepping
/// out of the map's clearance; Hovering without a path; Reached). Not thread-safe: call from one loop.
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
