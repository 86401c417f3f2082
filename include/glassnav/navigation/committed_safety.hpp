#pragma once
/// @file
/// The committed-safe rule (issue 14, after FASTER, Tordesillas et al., T-RO 2021): the long-range plan
/// may be optimistic about unknown space, but every trajectory the vehicle is committed to must keep a
/// backup — braking from the state at the commit horizon — whose whole swept volume lies in space the
/// vehicle has observed free (unknown counts as occupied; voxels the vehicle itself has swept count as
/// observed) and clear of every glass surface that could be there. The navigator calls it at every
/// decision and every collision check; a baseline can call it the same way.

#include "glassnav/geometry/camera.hpp"
#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/navigation/stop.hpp"
#include "glassnav/planning/min_snap.hpp"
#include "glassnav/planning/planning_config.hpp"
#include "glassnav/planning/replanner.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace glassnav {

/// Parameters of the committed-safe rule.
struct CommittedSafetyConfig {
  /// On by default: every committed motion stays stoppable in observed space (docs/NAVIGATION.md,
  /// "Flight safety"). Off only to compare with the navigator without the rule [-].
  bool enabled = true;
  /// From the state estimate a decision is made on to the vehicle following its result (estimation,
  /// planning, transport, controller). The commit horizon is the collision check interval plus this [s].
  double latency = 0.1;
  /// Spacing of the swept-volume samples along the committed piece and the backup [m].
  double sample_step = 0.05;
  /// The swept volume keeps the vehicle radius plus this from every surface polygon: a detected plane is
  /// a few centimetres off the pane (fitted to its frame's depth; l-corner soak seed 5106: 1.8 cm behind
  /// it), so the body sphere alone would let the vehicle stop touching the real pane [m]. With
  /// glass_bounds_depth or strict_glass a check that starts nearer than that to a surface (it got there
  /// touching, or the surface grew) may only move away from it.
  double surface_margin = 0.05;
  /// A touch's approach exempts its target (and the target's pane's other surfaces) only within this of
  /// the touch line, from the ready pose through the aim point to the touch's end: where the approach
  /// ends and its braking runs on toward the plane, the modules' tips lead the body and meet the pane
  /// first. Elsewhere, e.g. an approach swinging past the plane beside the aim point, the target is glass
  /// like any other (held-out enclosure seed 5161: the body met the unseen part of the target's pane
  /// 0.7 m beside its aim point) [m].
  double touch_corridor_radius = 0.3;
  /// Duration scales of the slower plans tried when a plan has no verified backup, in order [-] (> 1).
  std::vector<double> slowdown_scales{1.5, 2.0, 3.0, 4.0};
  /// A plan that starts at rest heading more than this away from the camera's yaw turns on the spot
  /// first, so that the camera faces the direction of travel before the vehicle moves (look before
  /// moving) [rad].
  double max_heading_error = 0.35;
  /// The direction of travel is where the plan first gets this far horizontally from its start: beyond
  /// a voxel, so that a plan's small initial wobble does not set it [m] ...
  double heading_min_distance = 0.1;
  /// ... sampled this often: 2 cm at 1 m/s, fine against that distance [s].
  double heading_sample_interval = 0.02;
  /// The take-off site is assumed clear within a vertical cylinder round the first position: this
  /// horizontal radius [m] ...
  double initial_free_radius = 0.5;
  /// ... and this half height [m]. The camera cannot see beside, above or below the body (the 71°
  /// vertical field of view shows a point 0.3 m above the camera only from 0.42 m away), so from rest
  /// no first move could be verified without it. The defaults cover that blind zone for the body and
  /// nothing more: the body's sphere plus a voxel vertically, so that a climb is never assumed clear
  /// (it must be observed, e.g. after looking back) and an obstacle above the take-off position that is
  /// more than 0.35 m over the body's centre is never assumed away. Where the observed sphere
  /// (observedRadius(): the map's collision radius) is larger than the body's, markTakeOff raises it to
  /// that sphere plus a voxel (0.40 m with the simulator's 0.30 m). It must be true of the take-off
  /// site; 0 assumes nothing.
  double initial_free_half_height = 0.35;
  /// The vehicle looks round (a full turn on the spot) at most once within this distance of a place
  /// where it already did [m].
  double look_around_spacing = 0.3;
  /// Looking back (the Navigator's look before moving): a point counts as in the camera's view within
  /// this fraction of the half vertical field of view, a margin for the voxel it stands for [-].
  double view_fraction = 0.8;
  /// Backing off to look: candidate points every look_back_step along each direction [m], ...
  double look_back_step = 0.15;
  /// ... at least this far back [m] (a move shorter than that shows the camera nothing new), ...
  double look_back_min = 0.3;
  /// ... and at most this far [m]: enough to see a 1.5 m climb whole with the 71° field of view.
  double look_back_max = 3.0;
  /// The trail of body positions kept for backing along the way the vehicle came (swept, so observed):
  /// one every trail_spacing [m], ...
  double trail_spacing = 0.05;
  /// ... at most this many (10 m at the defaults) [-], ...
  int trail_length = 200;
  /// ... and a trail point nearer than this is not worth moving to [m].
  double trail_min_move = 0.1;
  /// Depth through glass: a reading through a known pane (any state but invalidated) or through this
  /// frame's glass mask clears space only up to the glass: its plane where the detector fitted one (or,
  /// with no frame in view, the known pane it looks through), else nothing; an instance seen mostly
  /// through a known opening is that opening and bounds nothing. Its end is not marked occupied (later
  /// rays could not clear its noise). Space behind glass then stays unobserved until seen directly, so
  /// no stop reaches past a pane the vehicle has not resolved (docs/NAVIGATION.md, "Depth through
  /// glass"). Applies while `enabled` [-].
  bool glass_bounds_depth = true;
  /// What a bounded reading showed free behind a known pane (at most this far past the pane, every
  /// unresolved_pixel_stride-th pixel) is kept while the pane is unresolved, and counts as observed once a
  /// touch finds the pane open: the space the vehicle enters through an opening beside and below the
  /// camera's view [m] ...
  double seen_through_depth = 1.0;
  /// ... at most this many voxels per pane (about 4 MB) [-].
  int seen_through_max_voxels = 100000;
  /// The stricter rule near glass (issue 14's enclosure work), off by default: on the `enclosure` soak it
  /// removes most collisions, and on the bundled benchmark it costs reached goals (docs/RELIABILITY.md,
  /// "Strict glass"). On: with glass_bounds_depth off too, a check starting near a surface or beside
  /// unobserved space may still only leave (Origin) and surfaces seen once are still kept clear of; and
  /// the unresolved-glass layer below (observeUnresolved) [-].
  bool strict_glass = false;
  /// Unresolved glass: where the segmenter reports glass but no plane could be fitted (too little of its
  /// frame in view), the pane may stand anywhere along those pixels' rays, so the voxels they cross (up
  /// to the depth reading, or the map's max_range without one) do not count as observed free until a
  /// later frame sees them through a pixel that is not unresolved, or the body sweeps them. Rays every
  /// this many pixels in u and v: 4 px of a 320 px wide image is 0.12 m at 5 m, near a 0.1 m voxel [px].
  int unresolved_pixel_stride = 4;
  /// Assumption of the unresolved-glass layer (strict_glass): glass segmented without a plane is no
  /// nearer than this fraction of the range of the nearest part of its frame in view (a pane is flat and
  /// held by that frame; only a pane seen at a grazing angle has parts nearer than half its frame's
  /// range, and those reach the detector's plane fit as soon as more of the frame is in view) [-].
  double unresolved_near_fraction = 0.5;
  /// A stop that would be a last resort (no straight braking and no committed backup verified) is first
  /// tried turned off the direction of travel by each of these angles, to either side: braking away
  /// from a surface found within its clearance, or from unobserved space, may be verified where braking
  /// straight on is not [rad] (each in (0, π/2]).
  std::vector<double> veer_angles{0.35, 0.7, 1.05};
  /// Each contact module's tip (setTips) keeps this from every occupied voxel centre of the map (or,
  /// nearer at a check's start, comes no nearer), wherever the body moves faster than v_touch: the tips
  /// reach past the body sphere, so a body that clears a post can still strike it with a tip (held-out
  /// enclosure seed 5010: a tip met a corner post at 0.74 m/s while the body passed it 0.08 m clear).
  /// res·√3/2 (0.087 m at 0.1 m voxels) keeps a tip outside every occupied voxel; 0 turns the test off
  /// [m].
  double tip_obstacle_clearance = 0.1;
  /// Backing off to look at unresolved glass, or at space the last frame's depth saw only through glass
  /// whose mask had no plane, goes at least this far (if it can): a view that shows the pane's frame is
  /// farther back than one that shows a voxel [m].
  double glass_look_back = 1.0;
  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// The line of a touch: from its ready pose through the aim point to its end (TouchAction) [m].
struct TouchLine {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();  ///< ready pose [m]
  Eigen::Vector3d to = Eigen::Vector3d::Zero();    ///< end of the touch segment [m]
};

/// What a check exempts. A plain id (implicit) exempts that surface (a touch's target) at every sample.
/// With a line, the target and `same_pane` (its pane's other surfaces) are exempt only at samples within
/// CommittedSafetyConfig::touch_corridor_radius of it, and nothing is exempt elsewhere: a touch's
/// approach, which may pass the target's plane away from the aim point.
struct Exemption {
  Exemption(int target = -1) : id(target) {}  // NOLINT: an id is the common case
  Exemption(int target, const TouchLine& touch, std::vector<int> others)
      : id(target), line(touch), same_pane(std::move(others)) {}
  int id = -1;                    ///< GlassSurface::id of the touch target, or −1: none
  std::optional<TouchLine> line;  ///< where the exemption holds; nullopt: everywhere
  std::vector<int> same_pane;     ///< exempt with the target on the line [-]

  /// Whether surface `surface_id` is the target or one of same_pane (where the exemption holds).
  bool names(int surface_id) const {
    return id >= 0 && (surface_id == id || std::find(same_pane.begin(), same_pane.end(), surface_id) !=
                                               same_pane.end());
  }
};

/// Why a committed trajectory's backup failed (empty `problem` when it is safe).
struct BackupVerdict {
  bool safe = false;
  double commit_time = 0.0;   ///< trajectory time at which the backup begins [s]
  MinSnapTrajectory backup;   ///< braking from the commit state; ends at rest and holds
  Eigen::Vector3d where = Eigen::Vector3d::Zero();  ///< first sample that failed [m]
  /// Centre of the first unobserved voxel it needed, when that is why it failed [m].
  std::optional<Eigen::Vector3d> unobserved;
  std::string problem;        ///< what failed there, for logs
};

/// The rule over a volumetric map (kept by reference) and a list of glass surfaces per call.
/// Not thread-safe (each call memoises the voxel verdicts it looks up, for that call only).
class CommittedSafety {
 public:
  /// `vehicle_radius` [m] > 0 is the body sphere whose swept volume must be observed free; the
  /// braking trajectories follow `planning.limits`. Validates `config` (glassnav::Error).
  CommittedSafety(const VolumetricMap& map, const PlanningConfig& planning, CommittedSafetyConfig config,
                  double rest_speed = 0.05);

  const CommittedSafetyConfig& config() const { return config_; }
  double vehicleRadius() const { return radius_; }
  /// The sphere that must be observed free round each sample: the larger of the vehicle radius and the
  /// map's collision_radius. The map calls a point blocked when an occupied voxel centre lies within
  /// collision_radius + res/2; a voxel of that sphere still unknown when a backup is verified could be
  /// seen occupied a moment later and take the verified backup away mid-flight [m].
  double observedRadius() const { return observed_radius_; }

  /// The vehicle's body was centred at `position` [m]: the voxels of its sphere count as observed free.
  void markSwept(const Eigen::Vector3d& position);
  /// Voxels whose centre lies within `radius` + res/2 [m] of `position` count as observed free.
  void markFree(const Eigen::Vector3d& position, double radius);
  /// The take-off assumption at the vehicle's first position: voxels whose centre lies within the
  /// vertical cylinder of CommittedSafetyConfig::initial_free_radius and initial_free_half_height (at
  /// least observedRadius() + res when it is not 0) round `position` count as observed free.
  void markTakeOff(const Eigen::Vector3d& position);
  /// Voxels (navigation_detail keys, voxel_keys.hpp) that count as observed free from now on: what depth
  /// showed free through a surface that a touch has just found open (the Navigator keeps them, with
  /// glass_bounds_depth, while the surface is unresolved).
  void markObserved(const std::unordered_set<std::uint64_t>& keys);
  /// What depth showed free through each unresolved surface, by id (kept by the caller, which outlives
  /// this): during the touch of a surface (`exempt`) its voxels count as observed, since the touch gets
  /// past the plane only where the surface is open (nullptr: none).
  void setSeenThrough(const std::map<int, std::unordered_set<std::uint64_t>>* seen) { seen_through_ = seen; }
  /// Body-frame tips of the contact modules (ContactGeometryConfig::tips, body +x forward, z up) [m].
  /// With them a check of a trajectory that has a yaw profile (and safeStop / veeringStop, at the
  /// state's yaw) also keeps every tip surface_margin from every surface but the exempt one, or no
  /// nearer than at the check's start, wherever the body moves faster than v_touch (a backup that
  /// starts faster: along its whole path): the modules reach past the body sphere, and a tip that meets
  /// a pane while the vehicle flies past it is an impact, not a touch. Empty (the default): no tips.
  void setTips(std::vector<Eigen::Vector3d> tips_body);
  const std::vector<Eigen::Vector3d>& tips() const { return tips_; }
  /// Forgets every swept voxel (a new flight).
  void clearSwept();
  size_t sweptVoxelCount() const { return swept_.size(); }

  /// One camera frame for the unresolved-glass layer: first every unresolved voxel in view in front of
  /// its pixel's valid depth, through a pixel that `support` does not flag, is released (that look saw
  /// plain free space, or glass that now has a surface); then every ray through a flagged pixel (every
  /// unresolved_pixel_stride) marks the voxels it crosses from unresolved_near_fraction × the pixel's
  /// support range (at least the vehicle radius: nearer glass would be a collision already) to its depth,
  /// or to the map's max_range where the depth is invalid. `support` is row-major, depth.width ×
  /// depth.height: 0 where not flagged, else the range of the nearest frame point in view of the glass
  /// segmented there without a plane (RejectedInstance::nearest_support; +∞ without one) [m]; nullptr
  /// flags none (release only). `known` are the map's surfaces (framed polygons): a flagged ray that
  /// meets a known polygon (within a voxel) before its end marks only beyond it (that glass is kept
  /// clear of already; more may stand behind it), and nothing where it passes a known opening
  /// (Invalidated), through which a flagged pixel also releases. Throws glassnav::Error for a
  /// non-finite pose or an image that does not match `intrinsics`.
  void observeUnresolved(const DepthImageView& depth, const float* support, const PinholeIntrinsics& intrinsics,
                         const Eigen::Isometry3d& T_world_camera, const std::vector<GlassSurface>& known = {});
  /// True when the voxel of `p` is unresolved glass (and not swept).
  bool isUnresolved(const Eigen::Vector3d& p) const;
  size_t unresolvedVoxelCount() const { return unresolved_.size(); }

  /// Whether a check that starts near a surface may only leave it (strict_glass or glass_bounds_depth:
  /// across a touched pane space stays unobserved). Without, the caller leaves out the surfaces the
  /// vehicle is already within the radius of, and a check's start is tested like any sample.
  bool keepsOrigin() const { return config_.strict_glass || config_.glass_bounds_depth; }

  /// The least distance the swept volume keeps from a surface polygon: vehicle radius + surface_margin [m].
  double surfaceClearance() const { return radius_ + config_.surface_margin; }

  /// True when the sphere at `p` is free in the map, every voxel whose centre lies within observedRadius()
  /// + res/2 of `p` is observed free or swept, and `p` is at least surfaceClearance() from every
  /// surface polygon in `surfaces` except those `exempt` exempts at `p`. For the exempt target (a touch's
  /// target) unresolved voxels across its plane from `p` are not required either: a pane behind the
  /// target is met by the touch's modules first, and a touch of an opening must reach the plane. Sets
  /// `problem` when not.
  /// `unobserved`, when given, gets the centre of the unobserved voxel that failed it [m].
  bool isSafe(const Eigen::Vector3d& p, const std::vector<GlassSurface>& surfaces,
              const Exemption& exempt = {}, std::string* problem = nullptr, Eigen::Vector3d* unobserved = nullptr) const;

  /// Checks `trajectory` as committed at trajectory time `tau_now` [s] for `horizon` [s]: the piece up to
  /// tau_now + horizon, then planStop's braking from the state there. The exempt surface is ignored (the
  /// touch segment toward its own target; an approach only on its touch line, see Exemption). A surface
  /// nearer than surfaceClearance() to the position at tau_now must not come nearer anywhere after it.
  BackupVerdict check(const MinSnapTrajectory& trajectory, double tau_now, double horizon,
                      const std::vector<GlassSurface>& surfaces, const Exemption& exempt = {}) const;

  /// planStop from `state` with the rule as its collision check: verified_free tells whether the braking
  /// path lies in observed free space. Surfaces nearer than surfaceClearance() to `state.position` must
  /// not come nearer, as in check().
  StopPlan safeStop(const VehicleState& state, const std::vector<GlassSurface>& surfaces,
                    const Exemption& exempt = {}) const;
  /// planVeeringStop over CommittedSafetyConfig::veer_angles with the rule as its check (as safeStop):
  /// a verified stop turned off the direction of travel, or nothing.
  std::optional<StopPlan> veeringStop(const VehicleState& state, const std::vector<GlassSurface>& surfaces,
                                      const Exemption& exempt = {}) const;

 private:
  friend class RuleChecker;
  bool observedFree(long x, long y, long z) const;
  /// Where a check starts: the vehicle is already there, so what is near it may only get farther. Per
  /// surface the distance to keep (surfaceClearance(), or less where the start is nearer already), and
  /// the start position, round which an unobserved voxel only fails a sample nearer to it than the start.
  struct Origin {
    Eigen::Vector3d position;
    std::vector<double> clearance;
  };
  Origin origin(const std::vector<GlassSurface>& surfaces, const Eigen::Vector3d& from) const;
  /// The tips' side of a check (setTips): per surface the distance each tip keeps (surface_margin, or
  /// less where a tip is nearer at the start already), per tip the distance it keeps from occupied
  /// voxels (tip_obstacle_clearance, or less as before); `yaw` is the body's where the check fixes it
  /// (a backup brakes at the yaw it starts with) [rad].
  struct TipCheck {
    std::vector<double> clearance;
    std::vector<double> obstacle_clearance;  ///< per tip: from the map's occupied voxels [m]
    double yaw = 0.0;
  };
  /// The tip check of a start at `from` with body yaw `yaw`; none without tips or with a non-finite yaw.
  std::optional<TipCheck> tipStart(const std::vector<GlassSurface>& surfaces, const Eigen::Vector3d& from,
                                   double yaw) const;
  /// The modules are made to meet glass at the touch speed (the simulator calls a contact above
  /// 1.5 v_touch an impact): the tips are kept off surfaces only where the body moves faster.
  bool tipsMatter(const Eigen::Vector3d& velocity) const {
    return velocity.norm() > planning_.touch.touch_velocity;
  }
  /// True when every tip of the body at `p` with `yaw` keeps `tips.clearance` from its surface.
  bool tipsSafe(const Eigen::Vector3d& p, double yaw, const std::vector<GlassSurface>& surfaces,
                const TipCheck& tips, const Exemption& exempt, std::string* problem) const;
  /// The start of a check: origin() with strict glass or glass_bounds_depth; else none.
  std::optional<Origin> startOf(const std::vector<GlassSurface>& surfaces, const Eigen::Vector3d& from) const;
  /// isSafe() from `origin` (nullptr: no start, surfaceClearance() for every surface).
  bool safeAt(const Eigen::Vector3d& p, const std::vector<GlassSurface>& surfaces, const Origin* origin,
              const Exemption& exempt, std::string* problem, Eigen::Vector3d* unobserved) const;
  /// Whether surface `id` is exempt for the body at `p`.
  bool exempts(const Exemption& exempt, int id, const Eigen::Vector3d& p) const;
  /// The target's id where the exemption holds at `p`, else −1.
  int exemptAt(const Exemption& exempt, const Eigen::Vector3d& p) const;
  template <typename F>
  void forSphere(const Eigen::Vector3d& p, double radius, F&& visit) const;
  /// One depth frame as the unresolved layer reads it (committed_safety_unresolved.cpp).
  struct LayerFrame;
  void releaseSeen(const LayerFrame& f);
  void markFlagged(const LayerFrame& f);

  const VolumetricMap& map_;
  PlanningConfig planning_;
  CommittedSafetyConfig config_;
  double rest_speed_;
  double radius_;
  double observed_radius_;
  double res_;
  std::vector<Eigen::Vector3d> tips_;
  std::unordered_set<std::uint64_t> swept_;
  const std::map<int, std::unordered_set<std::uint64_t>>* seen_through_ = nullptr;
  std::unordered_set<std::uint64_t> unresolved_;
  mutable std::unordered_map<std::uint64_t, bool> memo_;
};

/// `trajectory` from trajectory time `tau0` to `tau1` [s], then `tail` (which starts at the state there):
/// what the vehicle flies when it falls back to a verified backup. Yaw follows `trajectory`, then `tail`.
MinSnapTrajectory spliceTrajectory(const MinSnapTrajectory& trajectory, double tau0, double tau1,
                                   const MinSnapTrajectory& tail, double yaw_interval = 0.01);

/// A hold at `position` turning from `start_yaw` by `angle` [rad] (signed; a full turn is 2π) within
/// `limits`' yaw rate and acceleration (time-optimal, rest to rest): the camera scans round the body.
MinSnapTrajectory turnOnSpot(const Eigen::Vector3d& position, double start_yaw, double angle,
                             const DynamicLimits& limits, double yaw_interval = 0.01);

/// `trajectory` preceded by a turn on the spot at its start position from `start_yaw` [rad] to the
/// trajectory's initial yaw within `limits`' yaw rate and acceleration (time-optimal, from rest to rest).
MinSnapTrajectory turnFirst(const MinSnapTrajectory& trajectory, double start_yaw, const DynamicLimits& limits,
                            double yaw_interval = 0.01);

/// Direction of first travel of `trajectory` in the horizontal plane [rad], or nullopt when it never
/// moves `min_distance` [m] horizontally from its start; sampled every `sample_interval` [s].
std::optional<double> firstHeading(const MinSnapTrajectory& trajectory, double min_distance = 0.1,
                                   double sample_interval = 0.02);

}  // namespace glassnav
