#pragma once
/// @file
/// Configuration and result codes of the planning module: dynamics limits (subsec:exp_impl), time
/// allocation of minimum-snap trajectories, path search, safety check and touch action
/// (subsec:touch_action, tab:params). Every field has a default, a unit and, where the paper has one,
/// its symbol.

#include <Eigen/Geometry>

#include <array>

namespace glassnav {

/// Why planning failed, or Ok. Planning outcomes are results, never exceptions.
enum class PlanStatus {
  Ok,            ///< a trajectory satisfying every check was found
  NoPath,        ///< path search found no collision-free path (or ran out of its budget)
  StartBlocked,  ///< the start position is in collision
  GoalBlocked,   ///< the goal position is in collision
  OutOfBounds,   ///< start or goal lies outside the search bounds
  Infeasible,    ///< the dynamics limits cannot be met (e.g. the start speed already exceeds v_m)
  InCollision    ///< the trajectory still hit the map after the allowed waypoint insertions
};

/// "ok", "no_path", "start_blocked", "goal_blocked", "out_of_bounds", "infeasible", "in_collision".
const char* toString(PlanStatus status);

/// Linear and angular dynamics limits of the vehicle (subsec:exp_impl).
struct DynamicLimits {
  double max_velocity = 1.0;           ///< v_m, bound on the speed ‖v‖ [m/s]
  double max_acceleration = 1.0;       ///< a_m, bound on ‖a‖ [m/s²]
  double max_yaw_rate = 1.05;          ///< ξ̇_m [rad/s]
  double max_yaw_acceleration = 1.05;  ///< ξ̈_m [rad/s²]

  /// Throws glassnav::Error naming the field and value that is out of range.
  void validate() const;
};

/// Time allocation of minimum-snap trajectories (trapezoidal start, NLopt refinement, time scaling).
struct TimeAllocationConfig {
  /// Legs longer than this are split into equal pieces: one polynomial cannot cruise (its peak speed is
  /// about twice its mean), a chain of short ones can [m].
  double max_segment_length = 1.0;
  /// ρ in J = ∫‖snap‖² dt + ρ·ΣT_i, the refinement objective; large, so that time dominates and snap
  /// only breaks ties [m²/s⁸].
  double time_weight = 1000.0;
  /// The trapezoidal start accelerates at this fraction of a_m: a smooth polynomial speeding up from
  /// rest averages about 60 % of its peak acceleration [-].
  double trapezoid_acceleration_fraction = 0.6;
  bool refine = true;                   ///< run the NLopt refinement after the trapezoidal start [-]
  int max_evaluations = 60;             ///< NLopt (BOBYQA) objective evaluations per refinement at most [-]
  double relative_tolerance = 1e-3;     ///< NLopt relative tolerance on the log-durations [-]
  int refine_samples_per_segment = 12;  ///< limit samples per segment inside the refinement [-]
  double check_interval = 0.02;         ///< sampling interval of the final limit check (peaks refined) [s]
  double min_segment_duration = 0.05;   ///< no segment is shorter than this [s]
  int max_scaling_iterations = 30;      ///< trial solves of the final limit check and time scaling [-]
  /// The time scaling gives up beyond this factor on the refined durations: a start already at the
  /// limits (cruising at v_m) can make every scale infeasible, and the bracketing would otherwise grow
  /// the durations without bound, and the sampled check with them [-].
  double max_time_scale = 1000.0;
  /// The trapezoidal start slows to v_m·(1 + cos θ)/2 at a turn of θ between legs, but not below this
  /// fraction of v_m: a polynomial through a sharp turn still moves, and a stop there would cost a
  /// full deceleration and acceleration [-].
  double corner_speed_fraction = 0.2;
  /// The refinement searches each log-duration within ±this of the trapezoidal start, i.e. durations
  /// between e⁻² ≈ 0.14 and e² ≈ 7.4 times it: wide enough for any time-optimal reshaping, bounded so
  /// that BOBYQA's quadratic model stays local [-].
  double refine_log_range = 2.0;
  /// The refinement's first step on the log-durations (±28 % of a duration): a quarter of a unit moves the
  /// objective measurably at the first evaluations, far from the bounds [-].
  double refine_initial_step = 0.25;

  void validate() const;
};

/// A* path search and the collision-aware replanner.
struct PathSearchConfig {
  /// A* grid cell size: by default the map's voxel (VehicleGeometry::resolution). Another lattice is
  /// allowed, so no relation to the map's resolution is enforced: a coarser one searches faster but
  /// misses passages narrower than its cells; a finer one also has points inside voxels, where a lattice
  /// on the voxels' faces has none (VolumetricMap::isFree tests the voxels on both sides of a face), and
  /// can find a passage one voxel wide that such a lattice misses [m].
  double resolution = 0.1;
  int coarse_factor = 4;          ///< first search on a lattice this many times coarser (1: off) [-]
  double heuristic_weight = 1.5;  ///< ε of weighted A* (1 = optimal; larger expands fewer cells) [-]
  int max_expansions = 2000000;   ///< A* node expansions at most before reporting NoPath [-]
  long max_cells = 50000000;      ///< largest search grid allowed, at most 2³¹ − 1 [-]
  double region_margin = 4.0;     ///< search box: bbox(start, goal) grown by this, ∩ map bounds [m]
  double check_step = 0.05;       ///< spacing of collision samples along segments/trajectories [m]
  int max_insertions = 12;        ///< waypoints added to clear colliding segments at most [-]
  bool stop_and_go = true;  ///< after max_insertions, try stopping at every waypoint (straight legs) [-]
  /// A* tests lattice points, not the steps between them: a step may clip an obstacle between two free
  /// points (or from the exact start, which is no lattice point). Each found path's steps are checked;
  /// a clipping step's lattice point is taken out and the lattice searched again, this many times at
  /// most; then, or where taking a point out leaves no path, the last path is returned as found [-].
  int max_step_repairs = 8;

  void validate() const;
};

/// Where a touch action aims.
enum class TouchTarget {
  Centroid,  ///< the surface centroid c, as in the paper
  Crossing   ///< where the blocked trajectory crosses the polygon, kept inside it by a margin
};

/// Touch action of subsec:touch_action (tab:params).
struct TouchActionConfig {
  double start_distance = 1.0;  ///< δ_s, ready pose c + δ_s·n [m]
  double end_distance = 1.0;    ///< δ_e, touch end c − δ_e·n [m]
  double touch_velocity = 0.2;  ///< v_touch, constant speed of the touch segment [m/s]
  bool arrive_at_rest = false;  ///< approach ends at rest instead of at v_touch toward the surface [-]
  TouchTarget target = TouchTarget::Centroid;  ///< see TouchTarget [-]
  double crossing_margin = 0.3;  ///< Crossing: minimal distance of the aim point from the polygon edge [m]
  /// arrive_at_rest: the touch segment first ramps from rest to v_touch over
  /// max(ramp_min_duration, ramp_time_factor · v_touch / a_m), at half the touch speed on average: at
  /// least this long, so that the ramp is a gentle blend even where a_m is large [s] ...
  double ramp_min_duration = 1.0;
  /// ... and this many times the shortest ramp v_touch / a_m, i.e. at about a quarter of a_m: the
  /// approach toward a pane is never an acceleration at the limit [-].
  double ramp_time_factor = 4.0;
  /// Camera mounting in the body frame (x forward, y left, z up): default 0.1 m ahead of the centre,
  /// optical axis along body +x, image x along body −y, image y along body −z.
  Eigen::Isometry3d T_body_camera = defaultBodyCamera();

  static Eigen::Isometry3d defaultBodyCamera();
  void validate() const;
};

/// Braking to rest along the direction of travel (planStop): closed-form minimum-snap candidates, tried
/// nearest and quickest first, at most distance_factors × duration_stretches of them (bounded work).
struct BrakingConfig {
  /// Braking distances tried, as multiples of the constant-deceleration distance v²/(2·a_m): a smooth
  /// polynomial needs more room than bang-bang braking, so 1 never meets a_m; beyond 4 the stop is
  /// so far that a planned stop serves better [-] (increasing, >= 1).
  std::array<double, 4> distance_factors{1.5, 2.0, 3.0, 4.0};
  /// Durations tried per distance, as multiples of the constant-deceleration time 2d/v: longer ones
  /// lower the peak deceleration of the polynomial [-] (increasing, >= 1).
  std::array<double, 4> duration_stretches{1.0, 1.3, 1.7, 2.2};
  /// The shortest braking segment: a start barely above rest still gets a well-conditioned solve [s].
  double min_duration = 0.05;

  void validate() const;
};

/// The one configuration of the planning module.
struct PlanningConfig {
  DynamicLimits limits;                  ///< v_m, a_m, ξ̇_m, ξ̈_m
  TimeAllocationConfig time_allocation;  ///< see TimeAllocationConfig
  PathSearchConfig search;               ///< see PathSearchConfig
  TouchActionConfig touch;               ///< see TouchActionConfig
  /// Body sphere (VehicleGeometry::body_radius); grows glass polygons in the safety check. A navigator's
  /// volumetric map must keep at least this clearance (FlightConfig::validate) [m].
  double vehicle_radius = 0.25;
  double safety_sample_interval = 0.02;  ///< sampling interval of the safety check [s]
  double yaw_sample_interval = 0.01;     ///< sampling interval of planned yaw profiles [s]
  double heading_min_speed = 0.05;       ///< below this speed the travel direction is undefined [m/s]
  BrakingConfig braking;  ///< see BrakingConfig (planStop); last, so aggregate initialisers keep their order

  void validate() const;
};

}  // namespace glassnav

#include "glassnav/planning/detail/planning_config_impl.hpp"
