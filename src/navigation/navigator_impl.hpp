#pragma once
// Private state of glassnav::Navigator: the composition of its parts and the decision code that joins
// them. The parts live in their own files and are tested alone:
//   FlightState (flight_state.hpp)          goal, mode, the trajectory being flown, replan requests
//   TouchDecisionPolicy (touch_policy.hpp)  Paper / Smart / NoContact: touch or detour
//   TouchExecutor (touch_executor.hpp)      approach → touch → confirm / invalidate / abort → return
//   ObstaclePlanner (obstacle_planner.hpp)  plans against an obstacle set named by each query
//   CommittedSafety (committed_safety.hpp)  the committed-safe rule
// The Impl's files: navigator.cpp (public API, step loop), navigator_surfaces.cpp (maps and the surface
// lists the checks use), navigator_decide.cpp (standard plan, safety check, hover, step out),
// navigator_choice.cpp (touch or detour), navigator_plan.cpp (commit, brake, stops, monitor),
// navigator_look.cpp (look before moving), navigator_touch.cpp (contact events, the touch life cycle).

#include "glassnav/navigation/flight_state.hpp"
#include "glassnav/navigation/navigator.hpp"
#include "glassnav/navigation/obstacle_planner.hpp"
#include "glassnav/navigation/stop.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"
#include "glassnav/navigation/touch_executor.hpp"
#include "glassnav/navigation/touch_policy.hpp"
#include "glassnav/planning/safety_check.hpp"

#include <deque>
#include <limits>
#include <map>
#include <unordered_set>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace glassnav {

/// A plan's status, and its message where it has one: the reasons the navigator reports.
inline std::string describe(const ReplanResult& r) {
  return r.message.empty() ? std::string(toString(r.status))
                           : std::string(toString(r.status)) + " (" + r.message + ")";
}

struct Navigator::Impl {
  Impl(PinholeIntrinsics intrinsics, NavigatorConfig config, NavigatorParts parts);

  NavigatorConfig config;
  PinholeIntrinsics intrinsics;
  std::shared_ptr<VolumetricMap> vmap_owner;  // the caller's (NavigatorParts::map) or the navigator's own
  VolumetricMap& vmap;
  GlassSurfaceMap smap;
  std::shared_ptr<GlassDetector> detector;  // the caller's (NavigatorParts::detector) or its own
  ContactGeometry contact;
  std::unique_ptr<TouchDecisionPolicy> policy;
  TouchExecutor touch;
  // Plans against vmap + the surfaces each query names (config.motionPlanner(): the same facade as the
  // contact-based baseline's).
  ObstaclePlanner planning;
  CommittedSafety safety;  // the committed-safe rule over vmap, fed with the swept positions
  FlightState flight;
  NavigatorStats stats;
  NavigatorCommand last_command;

  // The verified backup of the trajectory being flown: braking from `commit_time` (trajectory time).
  struct Backup {
    long version = -1;  // FlightState::version() it belongs to
    double commit_time = 0.0;
    MinSnapTrajectory brake;
  };
  Backup backup;
  // Framed polygons (VolumetricMap::framedPolygon) by surface id, with the map and surface versions, and
  // the surface and journal stamp they were marched from: a new map revision that changed nothing in
  // reach of the surface's march leaves the polygon as it is.
  struct Framed {
    long map_version = -1;
    int observations = -1;
    long stamp = -1;
    Polygon2 source;
    PlaneFrame frame;
    Polygon2 polygon;
  };
  mutable std::map<int, Framed> framed;
  // Confirmed surfaces as last extended to their frames (extendToFrame), with the journal stamp after
  // it: the march would add nothing while nothing in its reach changed.
  struct Extended {
    long stamp = -1;
    Polygon2 source;
    PlaneFrame frame;
  };
  std::map<int, Extended> extended;
  cv::Mat depth_bounds;    // CV_32FC1 scratch of insertDepth: DepthImageView::clear_limit
  cv::Mat depth_known_by;  // CV_32SC1 scratch: the known surface bounding each pixel, -1 none
  // The pose of the last frame, when depth_bounds bounded its readings (behindGlass).
  std::optional<Eigen::Isometry3d> bounds_pose;
  // What bounded readings showed free behind each unresolved surface (glass_depth_bounds.hpp), by id.
  std::map<int, std::unordered_set<std::uint64_t>> seen_through;

  // Contact events waiting for the next step.
  struct PendingEvent {
    ContactEventType type = ContactEventType::Contact;
    int module = 0;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();    // contact point (Contact only) [m]
    Eigen::Vector3d forward = Eigen::Vector3d::UnitX();  // the body's x axis at the contact [-]
  };
  std::vector<PendingEvent> pending;
  std::set<int> faulted_modules;

  // Surfaces treated as obstacles for the current goal, and every one found unreachable so far.
  std::map<int, Eigen::Vector3d> unreachable;  // id → its centroid when found unreachable [m]
  std::set<int> unreachable_ever;
  // With no path otherwise, sightings are acted on as potential surfaces for the rest of the goal.
  bool sightings_acted_on = false;
  ObstacleSet detoured;

  // Change tracking for the collision and safety checks of the trajectory being flown. The map's own
  // revision counts its changes, whoever writes into it (VolumetricMap::revision).
  long surface_version = 0;
  long planned_map_version = -1;  // versions when the current trajectory was set
  long planned_surface_version = -1;
  long checked_surface_version = -1;  // surfaces the safety check of the current trajectory has seen
  double last_check_time = -std::numeric_limits<double>::infinity();
  double next_retry_time = 0.0;
  std::vector<int> confirmed_observations;  // per id: observations when last written to the glass layer
  Eigen::Vector3d unsafe_where = Eigen::Vector3d::Zero();  // first failing sample of the last commit
  std::vector<Eigen::Vector3d> scanned_at;  // where the vehicle turned a full circle to look round
  std::deque<Eigen::Vector3d> came_from;    // the last body positions (swept, so verified)

  long mapVersion() const { return vmap.revision(); }
  bool faulted() const { return !faulted_modules.empty(); }
  NavigatorMode mode() const { return flight.mode(); }

  // --- maps and surface lists (navigator_surfaces.cpp) ---
  /// Depth into the volumetric map, then confirmed glass extended to frames mapped only now.
  /// Inserts depth, bounded by glass (CommittedSafetyConfig::glass_bounds_depth): known surfaces, and
  /// this frame's instances with what the detector made of them when given.
  void insertDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera,
                   const std::vector<GlassInstance>* instances = nullptr,
                   const FrameDetections* detections = nullptr);
  /// Single-frame detections into the surface map, then grown confirmed surfaces into the glass layer.
  void integrateDetections(const std::vector<GlassSurface>& detections);
  /// Potential or unresolved and seen often enough to act on.
  bool actionable(const GlassSurface& s) const;
  /// Potential or unresolved but seen fewer than min_observations times (not yet acted on).
  bool sighting(const GlassSurface& s) const;
  /// Whether the committed-safe rule keeps clear of sightings (safety on with glass_bounds_depth or
  /// strict_glass), so that the planner must avoid them too.
  bool keepsSightings() const;
  /// Surfaces the standard trajectory treats as obstacles under the policy and sensor state, and every
  /// sighting where keepsSightings().
  ObstacleSet obstacleIds() const;
  /// Every actionable surface plus `ids`.
  ObstacleSet withAllActionable(ObstacleSet ids) const;
  /// `ids` plus every confirmed surface (non-degenerate) while the committed-safe rule is on: the rule
  /// keeps the swept volume surfaceClearance() from their framed polygons, so the plan to the goal (the
  /// standard plan and its slower versions) must too. The map's glass layer alone lets a path pass a
  /// voxel inflation away (the plane may cut a glass voxel anywhere), nearer than the rule allows: each
  /// such plan then has no verified backup, and the vehicle stalls beside the pane (held-out enclosure
  /// seed 5036).
  ObstacleSet withConfirmed(ObstacleSet ids) const;
  /// `ids` without the surfaces whose outline as the planner sees it (framedPolygon) the vehicle at
  /// `position` is within the planner's clearance of (it braked late in front of them and must be able
  /// to leave).
  ObstacleSet withoutSurfacesAt(ObstacleSet ids, const Eigen::Vector3d& position) const;
  /// Actionable surfaces not in `exclude`, without their point clouds (the safety check needs polygons
  /// only), their polygons reaching their frames (framedPolygon).
  std::vector<GlassSurface> safetyList(const ObstacleSet& exclude) const;
  /// What the committed-safe rule keeps clear of, framed: where keepsSightings() every blocking surface
  /// seen at least once and every confirmed one, none left out (the rule lets a check that starts near
  /// one only leave it); else every actionable and confirmed surface except those the vehicle at
  /// `position` is already within the vehicle radius of (it may only leave) other than `keep`'s target
  /// (which the rule exempts itself). The target's pane's other surfaces are left out where `keep`
  /// exempts the target everywhere (a touch: the tips meet their common plane first); with a touch line
  /// (an approach) the rule exempts them on the line only.
  std::vector<GlassSurface> ruleSurfaces(const Eigen::Vector3d& position, const Exemption& keep = {}) const;
  /// Every surface of the map in any state, framed and without its cloud: glass whose mask the detector
  /// could not fit a plane to again is not unresolved where it lies on one of these.
  std::vector<GlassSurface> knownSurfaces() const;
  /// True when the last frame's reading toward `p` was bounded by glass short of it: `p` stays
  /// unobserved from there, however near the vehicle comes, until a view shows that glass's frame.
  bool behindGlass(const Eigen::Vector3d& p) const;
  const Polygon2& framedPolygon(const GlassSurface& s) const;
  /// Writes grown confirmed surfaces into the glass layer again.
  void refreshConfirmedGlass();
  /// Puts a confirmed surface into the glass layer, extended to its frame; returns the voxels added.
  long insertConfirmed(const GlassSurface& s);
  /// The in-plane extension of a confirmed surface up to its frame (confirmed_glass_extension).
  long extendToFrame(const GlassSurface& s);

  // --- trajectories (navigator_plan.cpp) ---
  /// The surface exempt from the rule for the trajectory of `mode`: the touch target while approaching
  /// or touching it, else -1.
  int exemptId(NavigatorMode mode) const;
  /// The rule's exemption for the trajectory of `mode`: the target everywhere while touching it; while
  /// approaching it, the target and its pane's other surfaces on the touch line only.
  Exemption exemption(NavigatorMode mode) const;
  /// The state with velocity and acceleration clipped to v_m and a_m (tracking error may exceed them).
  VehicleState plannable(const VehicleState& state) const { return planning.plannable(state); }
  void setTrajectory(MinSnapTrajectory trajectory, double t0, NavigatorMode new_mode, const std::string& why);
  /// ObstaclePlanner::planTo, timed as planning.
  ReplanResult planTo(const ObstacleSet& obstacles, const VehicleState& start, const Eigen::Vector3d& target,
                      const GoalOptions& options = {});
  /// The committed-safe rule at a decision: sets `candidate` (planned against `avoided`; turned first to
  /// face its direction of travel when it starts at rest), or a slower version of it, when its backup is
  /// verified; returns false and sets nothing otherwise (`problem` says why).
  bool commit(double t, const VehicleState& state, MinSnapTrajectory candidate, const ObstacleSet& avoided,
              NavigatorMode new_mode, const std::string& why, std::optional<double> final_yaw,
              std::string& problem);
  /// `candidate` re-solved through its own waypoints with durations × `scale` from `state`.
  std::optional<MinSnapTrajectory> slowDown(const MinSnapTrajectory& candidate, const ObstacleSet& avoided,
                                            const VehicleState& state, double scale,
                                            std::optional<double> final_yaw);
  /// A stop verified by the rule: braking from `state`, else the stored backup of the trajectory being
  /// flown (re-checked with what is known now). False when neither is verified.
  bool verifiedStop(double t, const VehicleState& state, MinSnapTrajectory& out, std::string& how);
  /// Brakes to rest (checked against `ids` as obstacles) as a Following trajectory: its end decides again.
  void brake(double t, const VehicleState& state, const ObstacleSet& ids, const std::string& why);
  /// firstSurfaceApproach of `trajectory` to the actionable surfaces not in `exclude`, within the
  /// vehicle radius + surface_clearance_margin (what an obstacle surface is grown by, and what the
  /// committed-safe rule keeps): a pane's edge passed too closely.
  std::optional<SurfaceApproach> firstGraze(const MinSnapTrajectory& trajectory, const ObstacleSet& exclude,
                                            double t_begin) const;
  /// Collision check against new depth and safety check against new surfaces of the trajectory being
  /// flown; returns why it must be replanned, or an empty string.
  std::string monitor(double t, bool approaching);
  /// monitor's collision and safety checks once the map or the surfaces changed since the plan.
  std::string monitorChanges(double t, bool approaching);
  /// The approach of `action` against `obstacles`, arriving as the touch needs.
  ReplanResult planApproach(const TouchAction& action, const ObstacleSet& obstacles, const VehicleState& state);

  // --- look before moving (navigator_look.cpp) ---
  /// At rest with no verified plan because of space not yet observed at `where` (below or above the
  /// camera's view, or beside the body): backs off horizontally along verified space, facing `where`,
  /// far enough for the camera to see it (look before moving). When verified space does not reach that
  /// far and the vehicle has not looked round here yet, it turns a full circle on the spot instead
  /// (look around). False when neither is possible.
  /// With `target` (where the plan was going) out of the camera's vertical view, far enough back to see
  /// the way up or down to it as well.
  bool lookBack(double t, const VehicleState& state, const Eigen::Vector3d& where,
                const std::optional<Eigen::Vector3d>& target, const std::string& why);
  /// Look before moving, for a plan from rest: the first unobserved voxel its swept sphere needs when
  /// that voxel stays outside the camera's vertical view from every point of the plan before it (a
  /// climb into a column above the view: following the plan never observes it, and each plan creeps up
  /// to it and stops, a livelock); nullopt when there is none.
  std::optional<Eigen::Vector3d> blindEntry(const MinSnapTrajectory& trajectory) const;
  /// Where backing off ends: the move there, how far, the point and the heading, and how much farther
  /// back the camera would still need to be (≤ 0: in view).
  struct Vantage {
    std::optional<MinSnapTrajectory> move;
    double moved = 0.0;  // horizontally [m]
    double drop = 0.0;   // down [m]
    double gap = std::numeric_limits<double>::infinity();
    Eigen::Vector3d to = Eigen::Vector3d::Zero();
    double heading = 0.0;
  };
  /// The best verified point up to `back` [m] from `state` to look at `look` from, searching lines
  /// round `away_heading` [rad]; `view` [rad] is the in-view elevation, `res` the voxel size [m]; a point
  /// nearer than `min_back` [m] is not far enough (unresolved glass).
  Vantage findVantage(const VehicleState& state, const Eigen::Vector3d& look, double back, double away_heading,
                      double view, double res, const std::vector<GlassSurface>& surfaces,
                      double min_back = 0.0);

  // --- decisions (navigator_decide.cpp, navigator_choice.cpp) ---
  /// Plans a standard trajectory, runs the safety check and decides: follow, touch, detour or hover.
  void decide(double t, const VehicleState& state, const std::string& why);
  void enterHover(double t, const VehicleState& state, const std::string& why);
  /// Forgets unreachable verdicts on surfaces that moved since (new detections); true if any.
  bool reconsiderUnreachable();
  /// With no path at rest and a sighting among the obstacles: acts on sightings for the rest of the goal
  /// (sightings_acted_on); true if it did, with a note.
  bool actOnSightings(const ObstacleSet& blocked, std::string& notes);
  /// At rest within the volumetric map's clearance but physically clear (braked late in front of an
  /// obstacle seen late): flies straight to the nearest point outside it; false if there is none.
  bool stepOut(double t, const VehicleState& state, const ObstacleSet& blocked, const std::string& why);
  /// At rest too close to a mapped obstacle for stepOut (an unexpected contact marks the pane at the
  /// tips, a body radius and less ahead): backs straight out along the way it came (came_from, swept)
  /// to the latest trail point where a plan can start, never nearer to a mapped voxel than at the start;
  /// false if there is none.
  bool backOut(double t, const VehicleState& state, const ObstacleSet& blocked, const std::string& why);
  void markUnreachable(int id);

  // --- touch life cycle (navigator_touch.cpp) ---
  void processEvents(double t, const VehicleState& state);
  void startTouch(double t, const VehicleState& state);
  void finishTouchWithoutContact(double t, const VehicleState& state, const std::string& why = {});
  /// Why the rule failed along a touch, and the first position that failed it [m].
  struct TouchStop {
    std::string why;  ///< empty while the rule holds or between checks
    Eigen::Vector3d where = Eigen::Vector3d::Zero();
    /// Stopped because the tips are past the target's plane (by the safety's surface margin) without
    /// contact and the body may not follow them: the surface is open there.
    bool open = false;
  };
  /// Whether every module tip of the body at `position` with the touch's yaw lies past the target's
  /// plane by more than `margin` [m].
  bool tipsPast(const TouchAction& action, const Eigen::Vector3d& position, double margin) const;
  /// The committed-safe rule along the touch segment (its target exempt), every collision check.
  TouchStop monitorTouch(double t);
  /// Ends a touch whose backup is not verified. When the body is past the target's plane, or what failed
  /// lies past it and every module's tip (they lead the body) has crossed the plane without contact, the
  /// surface is open (invalidated, as at the end of the segment); otherwise the touch is aborted
  /// (unresolved).
  void stopTouch(double t, const VehicleState& state, const TouchStop& stop);
  void finishReturn(double t, const VehicleState& state);
  /// Returning to the ready pose of the touch (TouchExecutor::startReturn).
  void startReturn(double t, const VehicleState& state, const std::string& why);
  void record(TouchOutcome outcome, const Eigen::Vector3d& point, double t);

  // --- the step loop (navigator.cpp) ---
  /// The mode's transition at `t`: follow, approach, touch, return or hover.
  void advance(double t, const VehicleState& state, const std::optional<std::string>& request);

 private:
  enum class Choice { Touch, Detour, Brake, Unreachable };
  /// What one pass of decide() found.
  enum class Pass { Done, Again };
  Pass decidePass(double t, const VehicleState& measured, const VehicleState& state, const std::string& why,
                  ObstacleSet& grazed, std::string& notes);
  /// No standard plan: lift detour choices, brake, step out or hover.
  Pass noStandardPlan(double t, const VehicleState& measured, const VehicleState& state, const std::string& why,
                      const ReplanResult& standard, const ObstacleSet& blocked, std::string& notes);
  ReplanResult planStandard(const VehicleState& state, ObstacleSet& blocked);
  Choice considerTouch(double t, const VehicleState& state, const GlassSurface& surface,
                       const GlassCrossing& crossing, const ObstacleSet& blocked, std::string& why);
  /// The first aim (planning.touch.target: the crossing, then the centroid; where neither segment fits
  /// past the plane, a point within touch_aim_shift of the centroid that does) whose touch can be flown:
  /// Touch with `action`, `approach`, `aim` and `shift` (of the target from that aim's, in the plane)
  /// set; else Unreachable or Brake with `why`.
  Choice chooseAim(double t, const VehicleState& state, const GlassSurface& surface, const GlassCrossing& crossing,
                   const ObstacleSet& blocked, const ObstacleSet& approach_set, TouchAction& action,
                   ReplanResult& approach, std::optional<Eigen::Vector3d>& aim, Eigen::Vector3d& shift,
                   std::string& why);
  /// What one try of a prepared touch found.
  struct AimTry {
    enum class Outcome {
      Flyable,         ///< `approach` holds the approach to fly
      Braked,          ///< too fast to approach from here: it braked already
      ReadyOutside,    ///< the ready pose lies outside the bounds
      ReadyBlocked,    ///< the ready pose lies in an obstacle
      SegmentBlocked,  ///< the touch segment runs into an obstacle
      NoPath,          ///< no path to the ready pose
      ApproachFailed,  ///< the approach was found but fails the limits or the collision check
    };
    Outcome outcome = Outcome::Flyable;
    std::string problem;  ///< why not, for the log (empty when Flyable or Braked)
  };
  /// Whether the prepared `action` can be flown, and its `approach` when it can.
  AimTry tryAim(double t, const VehicleState& state, const GlassSurface& surface, const TouchAction& action,
                const ObstacleSet& blocked, const ObstacleSet& approach_set, ReplanResult& approach);
  bool touchSegmentClear(const TouchAction& action, const ObstacleSet& blocked);
  /// Whether the body at `p` (near the target's plane) would meet a mapped obstacle that the touch's
  /// tips do not meet first (anything but the pane well inside `target`'s outline; with `plane_only`,
  /// only what stands on the plane counts), or `p` is outside the bounds.
  bool blockedBesideTips(const TouchAction& action, const GlassSurface& target, const Eigen::Vector3d& p,
                         bool plane_only = false) const;
  /// Ends `action`'s segment before the body would meet what stands beside the tips past the plane
  /// (blockedBesideTips, or `others` within the surface clearance); false when the tips could not
  /// decide before that.
  bool fitTouchEnd(TouchAction& action, const GlassSurface& target,
                   const std::vector<GlassSurface>& others) const;
  /// Commits the approach of `action` (Touch; its slower versions checked against `checked`), or brakes
  /// / looks back when it has no verified backup.
  Choice commitApproach(double t, const VehicleState& state, const GlassSurface& surface,
                        const TouchAction& action, const std::optional<Eigen::Vector3d>& aim,
                        const Eigen::Vector3d& shift, const ReplanResult& approach, const ObstacleSet& approach_set, const ObstacleSet& checked);
  /// Smart: plans the detour and the touch costs; returns the detour when the policy chooses it.
  std::optional<ReplanResult> smartDetour(double t, const VehicleState& state, const GlassSurface& surface,
                                          const TouchAction& action, const ReplanResult& approach,
                                          const ObstacleSet& blocked, ObstacleSet& detour_set);
  /// The detour from `state` with `detour_set` (grown by every blocking surface it would cross).
  std::optional<ReplanResult> planDetour(const VehicleState& state, ObstacleSet& detour_set);
};

}  // namespace glassnav
