#pragma once
// Private state of glassnav::Navigator, shared by navigator.cpp (inputs, step loop),
// navigator_decide.cpp (standard plan, safety check, touch-or-detour decision, hover) and
// navigator_touch.cpp (contact events and the touch life cycle).

#include "glassnav/navigation/navigator.hpp"
#include "glassnav/navigation/stop.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"
#include "glassnav/planning/motion_planner.hpp"
#include "glassnav/planning/safety_check.hpp"

#include <deque>
#include <limits>
#include <map>
#include <set>
#include <vector>

namespace glassnav {

struct Navigator::Impl {
  Impl(PinholeIntrinsics intrinsics, NavigatorConfig config);

  NavigatorConfig config;
  PinholeIntrinsics intrinsics;
  VolumetricMap vmap;
  GlassSurfaceMap smap;
  GlassDetector detector;
  ContactGeometry contact;
  TouchActionPlanner touch_planner;
  SurfaceObstacles obstacles;  // vmap + the surfaces treated as obstacles for the plan at hand
  // Plans on `obstacles` (bounds-margin retries, moving starts and ends), the same planner as the
  // contact-based baseline's (config.motionPlanner()).
  MotionPlanner planner;
  NavigatorStats stats;
  CommittedSafety safety;  // the committed-safe rule over vmap, fed with the swept positions

  // The verified backup of the trajectory being flown: braking from `commit_time` (trajectory time).
  struct Backup {
    long version = -1;  // trajectory_version it belongs to
    double commit_time = 0.0;
    MinSnapTrajectory brake;
  };
  Backup backup;
  // Framed polygons (VolumetricMap::framedPolygon) by surface id, with the map and surface versions.
  struct Framed {
    long map_version = -1;
    int observations = -1;
    Polygon2 polygon;
  };
  mutable std::map<int, Framed> framed;

  // Goal and mode.
  std::optional<Eigen::Vector3d> goal;
  bool goal_changed = false;
  bool goal_cleared = false;
  NavigatorMode mode = NavigatorMode::Idle;
  std::shared_ptr<const MinSnapTrajectory> trajectory;
  double start_time = 0.0;
  long trajectory_version = 0;
  std::string reason;
  NavigatorCommand last_command;

  // The touch action in progress (Approaching, Touching, Returning).
  std::optional<TouchAction> touch;
  std::optional<Eigen::Vector3d> touch_crossing;  // crossing point the action was prepared with
  bool touch_confirmed = false;                   // Returning after a contact
  bool return_pending = false;                    // Returning: braking first, the return itself follows

  // Contact events waiting for the next step.
  struct PendingEvent {
    ContactEventType type = ContactEventType::Contact;
    int module = 0;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // contact point (Contact only) [m]
  };
  std::vector<PendingEvent> pending;
  std::set<int> faulted_modules;
  bool request_replan = false;
  std::string request_reason;

  // Surfaces treated as obstacles for the current goal, and every one found unreachable so far.
  std::map<int, Eigen::Vector3d> unreachable;  // id → its centroid when found unreachable [m]
  std::set<int> unreachable_ever;
  std::set<int> detoured;

  // Change tracking for the collision and safety checks of the trajectory being flown.
  long map_version = 0;
  long surface_version = 0;
  long planned_map_version = -1;  // versions when the current trajectory was set
  long planned_surface_version = -1;
  long checked_surface_version = -1;  // surfaces the safety check of the current trajectory has seen
  double last_check_time = -std::numeric_limits<double>::infinity();
  double next_retry_time = 0.0;
  bool stepping_out = false;                // flying the short step out of the map's clearance (stepOut)
  bool on_detour = false;                   // flying a Smart detour chosen instead of a touch
  std::vector<int> confirmed_observations;  // per id: observations when last written to the glass layer

  // --- helpers (navigator.cpp) ---
  /// Depth into the volumetric map, then confirmed glass extended to frames mapped only now.
  void insertDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera);
  /// Single-frame detections into the surface map, then grown confirmed surfaces into the glass layer.
  void integrateDetections(const std::vector<GlassSurface>& detections);
  bool faulted() const { return !faulted_modules.empty(); }
  /// Potential or unresolved and seen often enough to act on.
  bool actionable(const GlassSurface& s) const;
  /// Surfaces the standard trajectory treats as obstacles under the policy and sensor state.
  std::set<int> obstacleIds() const;
  /// Every actionable surface plus `ids`.
  std::set<int> withAllActionable(std::set<int> ids) const;
  void configureObstacles(const std::set<int>& ids);
  /// Actionable surfaces not in `exclude`, without their clouds (the safety check needs polygons only),
  /// their polygons reaching their frames (framedPolygon).
  std::vector<GlassSurface> safetyList(const std::set<int>& exclude) const;
  /// What the committed-safe rule keeps clear of: every actionable and every confirmed surface, framed,
  /// except those the vehicle at `position` is already within the vehicle radius of (it may only leave).
  std::vector<GlassSurface> ruleSurfaces(const Eigen::Vector3d& position) const;
  const Polygon2& framedPolygon(const GlassSurface& s) const;
  /// The surface exempt from the rule for the trajectory of `mode`: the touch target while approaching
  /// or touching it, else -1.
  int exemptId(NavigatorMode mode) const;
  /// The committed-safe rule at a decision: sets `candidate` (turned first to face its direction of
  /// travel when it starts at rest), or a slower version of it, when its backup is verified; returns
  /// false and sets nothing otherwise (`problem` says why).
  bool commit(double t, const VehicleState& state, MinSnapTrajectory candidate, NavigatorMode new_mode,
              const std::string& why, std::optional<double> final_yaw, std::string& problem);
  Eigen::Vector3d unsafe_where = Eigen::Vector3d::Zero();  // first failing sample of the last commit
  std::vector<Eigen::Vector3d> scanned_at;  // where the vehicle turned a full circle to look round
  std::deque<Eigen::Vector3d> came_from;    // the last body positions, 5 cm apart (swept, so verified)
  /// At rest with no verified plan because of space not yet observed at `where` (below or above the
  /// camera's view, or beside the body): backs off horizontally along verified space, facing `where`,
  /// far enough for the camera to see it (look before moving). When verified space does not reach that
  /// far and the vehicle has not looked round here yet, it turns a full circle on the spot instead
  /// (look around). False when neither is possible.
  /// With `target` (where the plan was going) out of the camera's vertical view, far enough back to see
  /// the way up or down to it as well.
  bool lookBack(double t, const VehicleState& state, const Eigen::Vector3d& where,
                const std::optional<Eigen::Vector3d>& target, const std::string& why);
  /// `candidate` re-solved through its own waypoints with durations × `scale` from `state`.
  std::optional<MinSnapTrajectory> slowDown(const MinSnapTrajectory& candidate, const VehicleState& state,
                                            double scale, std::optional<double> final_yaw);
  /// A stop verified by the rule: braking from `state`, else the stored backup of the trajectory being
  /// flown (re-checked with what is known now). False when neither is verified.
  bool verifiedStop(double t, const VehicleState& state, MinSnapTrajectory& out, std::string& how);
  /// The state with velocity and acceleration clipped to v_m and a_m (tracking error may exceed them).
  VehicleState plannable(const VehicleState& state) const;
  void setTrajectory(MinSnapTrajectory trajectory, double t0, NavigatorMode new_mode, const std::string& why);
  bool ended(double t) const;
  /// Writes grown confirmed surfaces into the glass layer again.
  void refreshConfirmedGlass();
  // Puts a confirmed surface into the glass layer, extended to its frame; returns the voxels added.
  long insertConfirmed(const GlassSurface& s);
  // The in-plane extension of a confirmed surface up to its frame
  // (NavigatorConfig::confirmed_glass_extension).
  long extendToFrame(const GlassSurface& s);

  /// MotionPlanner::planTo on `obstacles`, timed as planning.
  ReplanResult planTo(const VehicleState& start, const Eigen::Vector3d& target,
                      const GoalOptions& options = {});

  // --- decisions (navigator_decide.cpp) ---
  /// Plans a standard trajectory, runs the safety check and decides: follow, touch, detour or hover.
  void decide(double t, const VehicleState& state, const std::string& why);
  void enterHover(double t, const VehicleState& state, const std::string& why);
  /// Forgets unreachable verdicts on surfaces that moved since (new detections); true if any.
  bool reconsiderUnreachable();
  /// At rest within the volumetric map's clearance but physically clear (braked late in front of an
  /// obstacle seen late): flies straight to the nearest point outside it; false if there is none.
  bool stepOut(double t, const VehicleState& state, const std::set<int>& blocked, const std::string& why);
  /// firstSurfaceApproach of `trajectory` to the actionable surfaces not in `exclude`, within the
  /// vehicle radius: a pane's edge passed too closely.
  std::optional<SurfaceApproach> firstGraze(const MinSnapTrajectory& trajectory, const std::set<int>& exclude,
                                            double t_begin) const;
  /// Brakes to rest (checked against `ids` as obstacles) as a Following trajectory: its end decides again.
  void brake(double t, const VehicleState& state, const std::set<int>& ids, const std::string& why);
  /// Collision check against new depth and safety check against new surfaces of the trajectory being
  /// flown; returns why it must be replanned, or an empty string.
  std::string monitor(double t, bool approaching);

  // --- touch life cycle (navigator_touch.cpp) ---
  void processEvents(double t, const VehicleState& state);
  void startTouch(double t, const VehicleState& state);
  void finishTouchWithoutContact(double t, const VehicleState& state);
  void finishReturn(double t, const VehicleState& state);
  /// Returning to the ready pose of the touch: straight back from rest, after braking when moving.
  /// After a contact (`after_contact`) the executor has stopped at the contact pose
  /// (NavigatorCommand::contact_stop_distance): the return starts there at rest, never toward the pane.
  void startReturn(double t, const VehicleState& state, const std::string& why, bool after_contact = false);
  void record(TouchOutcome outcome, const Eigen::Vector3d& point, double t);

 private:
  enum class Choice { Touch, Detour, Brake, Unreachable };
  ReplanResult planStandard(const VehicleState& state, std::set<int>& blocked);
  Choice considerTouch(double t, const VehicleState& state, const GlassSurface& surface,
                       const GlassCrossing& crossing, const std::set<int>& blocked, std::string& why);
  bool touchSegmentClear(const TouchAction& action, const std::set<int>& blocked);
  ReplanResult planApproach(const TouchAction& action, const VehicleState& state);
  /// Smart: plans the detour and the touch costs; returns the detour when it wins.
  std::optional<ReplanResult> smartDetour(double t, const VehicleState& state, const GlassSurface& surface,
                                          const TouchAction& action, const ReplanResult& approach,
                                          const std::set<int>& blocked, std::set<int>& detour_set);
  void markUnreachable(int id);
};

}  // namespace glassnav
