#pragma once
/// @file
/// Point-to-point navigation with active contact engagement (subsec:navigation, fig:system, fig:p2p),
/// composed from the parts with no middleware: GlassDetector → GlassSurfaceMap, depth → VolumetricMap,
/// Replanner for the standard trajectory, findFirstGlassCrossing for the safety check, and
/// TouchActionPlanner + contact events to confirm or invalidate the first potential surface in the way.
///
/// The caller owns time, sensors and the vehicle: it feeds frames (with their glass instances from any
/// GlassSegmenter), contact events and the vehicle state, and follows the trajectory that step() returns.
/// The same code runs in glassnav's simulator and on a vehicle.

#include "glassnav/contact/contact_event.hpp"
#include "glassnav/contact/contact_geometry.hpp"
#include "glassnav/map/glass_surface_map.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/geometry/pose_buffer.hpp"
#include "glassnav/navigation/committed_safety.hpp"
#include "glassnav/navigation/flight_config.hpp"
#include "glassnav/navigation/flight_state.hpp"
#include "glassnav/navigation/timing.hpp"
#include "glassnav/navigation/touch_policy.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/planning/motion_planner.hpp"
#include "glassnav/planning/replanner.hpp"
#include "glassnav/planning/touch_action.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// Outcome of a touch action.
enum class TouchOutcome {
  Confirmed,    ///< contact: glass (GlassSurfaceMap::confirm, joins the glass layer)
  Invalidated,  ///< the end position was reached without contact: an opening
  Aborted       ///< the contact sensor faulted during the touch: surface unresolved (an obstacle)
};
/// "confirmed", "invalidated", "aborted".
const char* toString(TouchOutcome outcome);

/// One finished touch action.
struct TouchRecord {
  int surface_id = -1;  ///< GlassSurface::id
  TouchOutcome outcome = TouchOutcome::Invalidated;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< contact point, else the aim point [m]
  double time = 0.0;                                ///< when it was decided [s]
};

/// The planning configuration a NavigatorConfig starts from: motionPlanningDefaults(), PlanningConfig{}
/// with the time-scaling search of generateTrajectory limited to 4 trials. With a moving start or end (a
/// replan in flight, an approach arriving at v_touch, a return from an aborted touch) that search can
/// find no feasible scale and then grows the durations as α^k; 30 trials sample trajectories of ~10⁹ s
/// and do not return (docs/NAVIGATION.md, "Notes"). Rest-to-rest problems need 2 trials (the first
/// prediction is exact); with moving ends 4 trials leave durations up to ~1.4× the shortest feasible scale.
PlanningConfig navigatorPlanningDefaults();

/// Parameters of the Navigator. Each part keeps its own config; this struct groups them. The block every
/// navigator shares (goal tolerance, rest speed, bounds margin, collision checks, `planning`,
/// `motion_tuning`, `volumetric`) is FlightConfig; the geometry several parts copy (body radius, map
/// clearance, resolution) has one owner, VehicleGeometry: withGeometry() writes every copy, validate()
/// checks them against each other.
struct NavigatorConfig : FlightConfig {
  TouchPolicy policy = TouchPolicy::Paper;  ///< see TouchPolicy
  /// Smart policy: weight the touch-or-detour decision by P(glass) = the surface's confidence [-].
  bool weight_by_confidence = false;
  /// Smart policy: a detour is flown only when its planned duration is at most this fraction of the
  /// touch it replaces. Detours cross space not seen yet, where invisible glass lengthens them more
  /// often than it lengthens flying on through a touched opening [-].
  double detour_advantage = 0.8;
  /// Surfaces seen fewer times than this are not yet acted on (never touched, no graze test); while the
  /// committed-safe rule is on with glass_bounds_depth (or strict_glass) they are avoided as obstacles
  /// and kept clear of by the rule, since a real pane may be seen only once before its masks are
  /// rejected (too close to show its frame) [-].
  int min_observations = 1;
  /// While hovering for want of a path, planning is retried this often (new depth, detections or a
  /// sensor recovery may open a way) [s].
  double hover_retry_interval = 2.0;
  /// Surfaces treated as obstacles (SurfaceObstacles) block the vehicle centre within
  /// planning.vehicle_radius plus this margin of their polygon [m].
  double surface_clearance_margin = 0.05;
  /// Plans tried per decision at most (each unreachable surface or Smart detour costs one) [-].
  int max_decision_iterations = 8;
  /// Beyond the paper: glass fills its frame. A confirmed surface seen only in part (from the ready pose a
  /// wide pane does not fit the image) is extended in its plane up to the occupied voxels of its frame,
  /// where the frame lies within this distance of the detected outline; potential and unresolved
  /// surfaces are extended the same way for the safety check, the graze test and the committed-safe rule
  /// (VolumetricMap::framedPolygon; an avoided surface is planned round by the same outline); 0 turns it
  /// off [m].
  double confirmed_glass_extension = 1.0;
  /// A touch begins only when the approach ended within this distance of the ready pose, and an
  /// approach is replanned when its target surface's ready pose moved by more (new detections), and an
  /// unreachable verdict is dropped once the surface's centroid moved by more [m].
  double ready_tolerance = 0.3;
  /// An approach that starts at its ready pose at rest (back from an aborted touch) backs off this far
  /// along n and comes again, so that the touch still starts at v_touch: the ramp needs room [m].
  double re_approach_distance = 0.3;
  /// ... when its planned approach failed within this many search cells of the ready pose: start and
  /// goal then share A*'s cell or its neighbour, where no path can be searched [cells].
  double re_approach_within_cells = 2.0;
  /// The executor's duty at the first contact of a touch (NavigatorCommand::contact_stop_distance): stop
  /// within this distance of the pose at the contact and hold. The flex modules reach 0.10 m past the
  /// 0.25 m safety sphere (ContactGeometryConfig tips at 0.35 m); stopping within half of that keeps the
  /// body off the pane with the modules bent, not broken. validate() requires it below the modules'
  /// reach beyond the body sphere [m].
  double contact_stop_distance = 0.05;
  /// A module's contact outside a touch meets something no map holds (glass never detected). Only its
  /// point is measured, but a tip presses on a surface across it: the disc of this radius about the point,
  /// across the body's forward axis, joins the map's glass layer, so that the body sliding along that
  /// surface meets it in the map first. The default is the vehicle's diameter (2 × 0.25 m); 0 keeps the
  /// point alone [m].
  double unexpected_contact_radius = 0.5;
  /// A touch whose segment would bring the body past the plane within reach of the frame or another
  /// surface (the centroid of a polygon seen in part lies near the post it was seen from) is aimed
  /// instead at the nearest point inside the polygon, up to this far from its own aim, where it would
  /// not; 0 keeps the aim [m].
  double touch_aim_shift = 0.6;
  // FlightConfig::planning (dynamics, replanner, safety check, touch action, tab:params):
  // planning.touch.target is where touches aim (Centroid as the paper; Crossing: the safety check's
  // crossing point, falling back to the centroid where that touch cannot be flown);
  // defaultTouchTarget(policy) is each policy's own, which the simulator's methods use (Smart: Crossing).
  // Defaults: navigatorPlanningDefaults() = motionPlanningDefaults(), see docs/NAVIGATION.md.
  /// The committed-safe rule (CommittedSafety): latency, slower plans, look before moving. Its commit
  /// horizon is collision_check_interval + safety.latency; its body sphere is planning.vehicle_radius.
  CommittedSafetyConfig safety;
  /// τ_n, τ_c, τ_i; `resolution` (the simplification tolerance of outlines, the spacing of C_k) is the
  /// map resolution (VehicleGeometry::resolution) by default; a caller's map of another voxel size
  /// (NavigatorParts) may keep it, nothing in the navigator relies on the two being equal.
  GlassSurfaceMapConfig surfaces;
  /// τ_s, ring, RANSAC. `cloud_resolution` is written by withGeometry() but has no effect on the
  /// navigator: GlassSurfaceMap resamples every surface's cloud at surfaces.resolution.
  GlassDetectorConfig detector;
  ContactGeometryConfig contact;  ///< module tips in the body frame

  /// This configuration with `geometry` written into every copy of it: FlightConfig::setGeometry
  /// (planning.vehicle_radius, volumetric.collision_radius, volumetric.resolution,
  /// planning.search.resolution), surfaces.resolution and detector.cloud_resolution. The one place the
  /// simulator and glassnav-replay set the geometry. Throws glassnav::Error for an invalid geometry.
  NavigatorConfig withGeometry(const VehicleGeometry& geometry) const;
  /// Throws glassnav::Error naming the field and value of the first invalid field, then of the first
  /// inconsistent pair (both fields and values): volumetric.collision_radius >= planning.vehicle_radius
  /// and the contact modules reaching beyond the body sphere by more than contact_stop_distance.
  void validate() const;
};

/// The trajectory the vehicle should follow, in the navigator's time base.
struct NavigatorCommand {
  NavigatorMode mode = NavigatorMode::Idle;
  /// The trajectory to follow from `start_time`; null while idle before any goal (after clearGoal(): a
  /// stop and hold). Hovering: a braking trajectory that ends at rest and then holds its position.
  std::shared_ptr<const MinSnapTrajectory> trajectory;
  double start_time = 0.0;      ///< trajectory time 0 corresponds to this time [s]
  bool new_trajectory = false;  ///< true when this step replaced the previous trajectory
  /// During Touching: the executor stops the touch at the first contact (report it with addContact).
  bool touching = false;
  /// With `touching`: at the first contact the executor must stop the vehicle within this distance of
  /// its pose at the contact and hold there until the next command (NavigatorConfig::
  /// contact_stop_distance). The command after the contact is the return to the ready pose, planned from
  /// that pose at rest: it never moves toward the pane, even when the step that reports it still sees
  /// the vehicle moving; 0 when not touching [m].
  double contact_stop_distance = 0.0;
  std::string reason;  ///< why the last replan or mode change happened (for logs)
};

/// Counters and history for reports.
struct NavigatorStats {
  int replans = 0;                   ///< standard trajectories planned [-]
  int failed_replans = 0;            ///< of which found no feasible path [-]
  int collision_replans = 0;         ///< replans triggered by new depth hitting the trajectory [-]
  int detours_instead_of_touch = 0;  ///< Smart: touches skipped for a detour [-]
  int unreachable_surfaces = 0;      ///< surfaces whose ready pose could not be reached: obstacles [-]
  std::vector<TouchRecord> touches;  ///< every finished touch action
  int safety_replans = 0;            ///< replans because a new or grown surface crossed the trajectory [-]
  int touches_started = 0;           ///< touch segments begun (finished ones are in `touches`) [-]
  int hover_retries = 0;             ///< planning retries while hovering [-]
  /// Unreachable verdicts dropped because the surface moved by more than ready_tolerance since [-].
  int reconsidered_surfaces = 0;
  /// Goals for which, with no path otherwise, surfaces seen fewer than min_observations times were
  /// acted on (touched) instead of avoided [-].
  int sightings_acted_on = 0;
  /// Steps out of the volumetric map's clearance from rest, where no plan could start [-].
  int step_outs = 0;
  /// Contact events outside a touch segment: the contact point joins the glass layer as an obstacle [-].
  int unexpected_contacts = 0;
  int ignored_events = 0;  ///< Release events and Contact events after the touch's first one [-]
  /// Events addContactEvent(event, poses) dropped because the pose history did not cover their time
  /// (before its oldest pose, after its newest, or in a gap): counted, never given a guessed pose [-].
  int events_without_pose = 0;
  int faults = 0;          ///< Fault events [-]
  /// Stops whose braking path could not be verified in observed free space (issue 14's last resort):
  /// the committed-safe rule found no safe plan and no safe backup [-].
  int last_resort_stops = 0;
  /// Replans because the trajectory being flown lost its verified backup (new depth, new surfaces, or the
  /// commit horizon reaching unobserved space) [-].
  int backup_replans = 0;
  /// Touch segments stopped because their backup was no longer verified (the segment heading into space
  /// the camera has not seen, e.g. down toward a floor below its view): invalidated where the vehicle
  /// had passed the target's plane, aborted (unresolved) before it [-].
  int touch_safety_stops = 0;
  int slowed_plans = 0;       ///< plans flown slower than planned so that their backup is verified [-]
  int turns_first = 0;        ///< plans that turn on the spot to face their direction of travel first [-]
  int backup_fallbacks = 0;   ///< stops along a verified backup (the committed trajectory, then braking) [-]
  int veering_stops = 0;      ///< verified stops turned off the direction of travel (veer_angles) [-]
  /// Moves back from rest, facing unobserved space the next plan needs, until the camera sees it [-].
  int look_backs = 0;
  /// Plans from rest refused because they would enter unobserved space that stays outside the camera's
  /// vertical view on the way (Navigator::Impl::blindEntry); the vehicle looks first [-].
  int blind_entries = 0;
  /// Full turns on the spot to observe the space round the body, when backing off was not possible [-].
  int look_arounds = 0;
  /// Rejected instances of addFrame whose glass had no plane (wantsPlane); with
  /// safety.strict_glass their rays are marked unresolved glass for the committed-safe rule [-].
  int unresolved_instances = 0;
  /// Depth readings through glass that cleared space only up to it (CommittedSafetyConfig::
  /// glass_bounds_depth; InsertStats::bounded) [-].
  long glass_bounded_readings = 0;
  /// Glass instances the detector rejected in addFrame, by DetectionRejection (index = its value) [-].
  std::array<int, kDetectionRejectionCount> rejected_detections{};
  std::vector<SmartDecision> smart_decisions;  ///< every Smart touch-or-detour decision
  NavigatorTiming timing;                      ///< where the navigator's time went [s]
};

/// Parts a caller's stack brings instead of the navigator's own (null: the navigator builds its own).
struct NavigatorParts {
  /// The volumetric map to plan in and to write depth, confirmed glass and contact points into; the
  /// caller may write into it too between steps (the navigator sees every change through
  /// VolumetricMap::revision()). Its own config applies: NavigatorConfig::volumetric is replaced by it.
  std::shared_ptr<VolumetricMap> map;
  /// The per-frame detector addFrame() uses. Its config applies: NavigatorConfig::detector is replaced by it.
  std::shared_ptr<GlassDetector> detector;
};

/// The navigator of fig:system. Not thread-safe: call from one loop.
class Navigator {
 public:
  /// Validates `config` (glassnav::Error).
  Navigator(PinholeIntrinsics intrinsics, NavigatorConfig config = {});
  /// With the caller's map and/or detector (NavigatorParts); validates `config` (glassnav::Error), and
  /// that a given detector's intrinsics match `intrinsics`.
  Navigator(PinholeIntrinsics intrinsics, NavigatorConfig config, NavigatorParts parts);
  ~Navigator();
  Navigator(Navigator&&) noexcept;
  Navigator& operator=(Navigator&&) noexcept;

  /// Sets a new goal [m]; the next step() plans toward it. Throws glassnav::Error for a non-finite goal.
  void setGoal(const Eigen::Vector3d& goal);
  /// Drops the goal; the navigator hovers where it is.
  void clearGoal();

  /// Integrates one RGB-D frame: addDepth, then its glass `instances` through the detector and
  /// addDetections (rejected instances are counted in NavigatorStats::rejected_detections). The frame
  /// must carry T_world_camera (glassnav::Error otherwise).
  void addFrame(const RgbdFrame& frame, const std::vector<GlassInstance>& instances);
  /// Integrates a depth image into the volumetric map (for callers with their own detector).
  void addDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera);
  /// Fuses single-frame glass detections (e.g. from the caller's own detector) into the surface map.
  void addDetections(const std::vector<GlassSurface>& detections);

  /// A contact-sensor event (FlexContactDetector) with the body pose when it happened: a Contact during
  /// Touching confirms the target (contact point from ContactGeometry); a Fault during Touching aborts
  /// the touch (surface unresolved); Recovered allows unresolved surfaces to be touched again.
  void addContactEvent(const ContactEvent& event, const Eigen::Isometry3d& T_world_body);
  /// The same with the body pose taken from the caller's pose history at the event's time
  /// (PoseBuffer::at(event.t), in the same clock). Returns false, and counts the event in
  /// NavigatorStats::events_without_pose, when the history does not cover that time: a caller whose
  /// estimator lags may hold the event until it does (examples/06_serial_adc_loop.cpp).
  bool addContactEvent(const ContactEvent& event, const PoseBuffer& poses);

  /// Advances the state machine at time `t` [s] with the vehicle's current state: replans, runs the
  /// safety check, starts and finishes touch actions. Never throws for planning outcomes.
  NavigatorCommand step(double t, const VehicleState& state);

  NavigatorMode mode() const;
  std::optional<Eigen::Vector3d> goal() const;
  const GlassSurfaceMap& surfaces() const;
  const VolumetricMap& volumetricMap() const;
  /// The map to write into (e.g. obstacles from another sensor); the navigator sees the writes through
  /// VolumetricMap::revision().
  VolumetricMap& volumetricMap();
  const GlassDetector& detector() const;
  const NavigatorStats& stats() const;
  const NavigatorConfig& config() const;
  /// The touch action being approached, executed or returned from; nothing otherwise.
  std::optional<TouchAction> currentTouch() const;
  /// Ids of the surfaces the planner currently treats as obstacles (unreachable, detoured, every
  /// potential one for NoContact, unresolved ones while the sensor is faulted), ascending.
  std::vector<int> obstacleSurfaces() const;
  /// True while a contact module has faulted without recovering.
  bool sensorFaulted() const;
  /// The last command step() returned.
  const NavigatorCommand& lastCommand() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glassnav
