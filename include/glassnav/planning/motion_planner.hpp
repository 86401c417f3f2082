#pragma once
/// @file
/// The one planning path of every navigator (the proposed Navigator, its non-contact and oracle
/// variants, and the contact-based baseline): the Replanner behind a bounds margin with its retries,
/// plus the handling of moving starts and ends (a lead leg along the velocity, the rest-to-rest plan
/// re-solved with the real end derivatives, then the replanner's own time scaling with a cut budget).
/// Sharing it keeps a comparison between navigators about their strategies, not their planners.

#include "glassnav/planning/collision_checker.hpp"
#include "glassnav/planning/replanner.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace glassnav {

/// PlanningConfig{} with the time-scaling search of generateTrajectory limited to 4 trials. With a
/// moving start or end that search can find no feasible scale and then grows the durations as α^k; 30
/// trials sample trajectories of ~10⁹ s and do not return (docs/NAVIGATION.md, "Notes"). Rest-to-rest
/// problems need 2 trials (the first prediction is exact); with moving ends 4 trials leave durations up
/// to ~1.4× the shortest feasible scale.
PlanningConfig motionPlanningDefaults();

/// MotionPlanner's own parameters, beyond the planning configuration, bounds margin and rest speed that
/// a navigator shares with it: FlightConfig::motion_tuning holds them for the Navigator and the contact-based
/// baseline, so that both tune them in one place. Errors name them as MotionPlannerConfig's fields.
struct MotionPlannerTuning {
  /// With moving ends, the rest-to-rest plan's durations are scaled by each of these in turn and the path
  /// solved again in closed form with the real end derivatives; the first within the limits and free is
  /// taken. Increasing, so the first found is the fastest; bounded work, unlike the time-scaling search
  /// with moving ends [-].
  std::vector<double> moving_end_scales{1.0, 1.1, 1.25, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0};
  /// From a moving start the path first continues straight along the velocity for this many braking
  /// distances v²/(2 a_m): a moving vehicle cannot turn on the spot, and a short first leg against the
  /// velocity is what no duration scale can meet [-].
  double lead_braking_distances = 1.5;
  /// ... but at least this many A* cells (PathSearchConfig::resolution), so that at low speed the lead
  /// point is still a lattice cell of its own, apart from the start's [-].
  double lead_min_cells = 2.0;
  /// The lead point is used only when the target lies farther than this many lead lengths from the
  /// start: nearer, a path forced straight on for most of the way would have to turn back to the target [-].
  double lead_target_factor = 2.0;
  /// Trials of the replanner's time-scaling search for plans with a moving start or end, when the
  /// closed-form re-solve failed: 4 bound the durations' growth to α³ (see motionPlanningDefaults()) [-].
  int moving_scaling_trials = 4;
  /// plannable() clips the speed and acceleration of a start state to this fraction of v_m and a_m: the
  /// replanner rejects a start beyond the limits, tracking error may exceed them, and a start exactly at
  /// a limit leaves the time scaling no room to meet it [-].
  double state_limit_fraction = 0.98;
  /// A plan still colliding after the waypoint insertions (InCollision) is retried with the bounds margin
  /// times this: farther from the bounds, the smooth trajectory has room to overshoot its waypoints [-].
  double collision_margin_factor = 2.0;

  /// Throws glassnav::Error naming the field (as MotionPlannerConfig.<field>) and value of the first
  /// invalid field.
  void validate() const;
};

/// Parameters of MotionPlanner. The defaults are the Navigator's.
struct MotionPlannerConfig : MotionPlannerTuning {
  /// Defaults as below. User-provided so that `config = {}` value-initializes through it: GCC 12 warns
  /// (-Wmaybe-uninitialized, falsely) on brace-initialising the tuning base of an aggregate.
  MotionPlannerConfig() {}
  /// Dynamics, A*, time allocation and yaw of every plan (see motionPlanningDefaults()).
  PlanningConfig planning = motionPlanningDefaults();
  /// A* keeps this far inside the checker's bounds so that smooth trajectories through its waypoints do
  /// not overshoot them; a plan whose start or goal lies in the margin (OutOfBounds) is retried without
  /// it, one still colliding after the waypoint insertions (InCollision) with collision_margin_factor
  /// times the margin. 0 turns the margin and its retries off [m].
  double bounds_margin = 0.1;
  /// Below this speed a start counts as at rest: planned rest-to-rest, without the lead leg [m/s].
  double rest_speed = 0.05;

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// The facade's configuration of a navigator: its `planning`, `bounds_margin` [m], `rest_speed` [m/s] and
/// the facade's own `tuning` (FlightConfig::motionPlanner(), for NavigatorConfig and ContactBasedConfig).
MotionPlannerConfig motionPlannerConfig(const PlanningConfig& planning, double bounds_margin,
                                        double rest_speed, const MotionPlannerTuning& tuning = {});

/// A CollisionChecker that offers the planner the bounds of `base` shrunk by a margin on every finite
/// side (AxisAlignedBox::shrunk), while isFree() and isSegmentFree() are the base's own: A* then keeps
/// that far from the boundary, and a point in the margin is still free. Keeps `base` by reference.
class BoundsMarginChecker : public CollisionChecker {
 public:
  explicit BoundsMarginChecker(const CollisionChecker& base) : base_(base) {}
  /// `margin` [m] ≥ 0; throws glassnav::Error otherwise. 0 turns it off.
  void setMargin(double margin);
  double margin() const { return margin_; }

  bool isFree(const Eigen::Vector3d& p) const override { return base_.isFree(p); }
  bool isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) const override {
    return base_.isSegmentFree(a, b, step);
  }
  AxisAlignedBox bounds() const override { return base_.bounds().shrunk(margin_); }
  const CollisionChecker& base() const { return base_; }

 private:
  const CollisionChecker& base_;
  double margin_ = 0.0;
};

/// Plans against one CollisionChecker (kept by reference: it must outlive the planner and may change
/// between calls, e.g. a growing map or a changing set of surface obstacles). Holds references to its
/// own members, so it is neither copied nor moved. Planning outcomes are results, never exceptions.
class MotionPlanner {
 public:
  /// Validates `config` (glassnav::Error).
  MotionPlanner(const CollisionChecker& checker, MotionPlannerConfig config = {});
  MotionPlanner(const MotionPlanner&) = delete;
  MotionPlanner& operator=(const MotionPlanner&) = delete;

  /// From `start` to `target` [m], ending as `options` says. At rest at both ends: the replanner through
  /// the bounds-margin retries. Moving (start faster than rest_speed, or a goal velocity): through a lead
  /// point straight along the velocity (where it is free and the target is far enough), planned
  /// rest-to-rest and re-solved with the real ends at moving_end_scales; failing that, the replanner's
  /// own time scaling with moving_scaling_trials, through the lead point and then without it.
  ReplanResult planTo(const VehicleState& start, const Eigen::Vector3d& target, const GoalOptions& options = {});
  /// A stop planned from `start` (moving or not) to rest at `target`: the moving-start replanner straight
  /// there through the bounds-margin retries, without the lead leg (a brake that cannot go straight on).
  ReplanResult planStopAt(const VehicleState& start, const Eigen::Vector3d& target);
  /// `waypoints` solved in closed form with `durations` × `scale` [s] and the given ends; nothing when
  /// beyond the limits or not free (firstCollision).
  std::optional<TrajectoryResult> solveScaled(const std::vector<Eigen::Vector3d>& waypoints,
                                              std::vector<double> durations, double scale,
                                              const EndpointDerivatives& begin,
                                              const EndpointDerivatives& end) const;
  /// Earliest sample time [s] from `t_begin` at which `trajectory` is not free (Replanner::firstCollision).
  std::optional<double> firstCollision(const MinSnapTrajectory& trajectory, double t_begin = 0.0) const;
  /// `state` with velocity and acceleration clipped to state_limit_fraction (98 %) of v_m and a_m (the
  /// replanner rejects a start beyond them, and tracking error may exceed them), the yaw rate to ξ̇_m, the
  /// yaw wrapped.
  VehicleState plannable(const VehicleState& state) const;

  /// Runs `plan` (a call on replanner() or movingReplanner()) with the bounds margin and its retries.
  ReplanResult withBoundsRetries(const std::function<ReplanResult()>& plan);

  const MotionPlannerConfig& config() const { return config_; }
  const CollisionChecker& checker() const { return margin_.base(); }
  /// The rest-to-rest replanner and the one for moving ends (moving_scaling_trials), both over the
  /// bounds-margin checker.
  Replanner& replanner() { return replanner_; }
  Replanner& movingReplanner() { return moving_replanner_; }

 private:
  // The rest-to-rest plan `rest` re-solved with the moving ends of `start` and `options`.
  ReplanResult withMovingEnds(const ReplanResult& rest, const VehicleState& start,
                              const GoalOptions& options) const;

  MotionPlannerConfig config_;
  BoundsMarginChecker margin_;
  Replanner replanner_;
  Replanner moving_replanner_;
};

}  // namespace glassnav
