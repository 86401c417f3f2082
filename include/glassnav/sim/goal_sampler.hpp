#pragma once
/// @file
/// Randomly sampled goals for the benchmark protocol (docs/SIMULATION.md, "Protocol"): subsec:exp_planning
/// flies "point-to-point tasks with randomly sampled non-linear target positions". Goals are drawn from the
/// scene's ground-truth free space so that every one is fair (reachable, clear of geometry) and every leg
/// has something in its way (its ground-truth shortest path is longer than its straight line).

#include "glassnav/io/scene.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace glassnav {

/// Parameters of sampleGoals.
struct GoalSamplerConfig {
  int goals = 10;  ///< goals per sequence [-]
  /// Distance from every box, frame and glass pane (openings are free) that the goals and the ground-truth
  /// paths keep: the 0.25 m safety sphere plus the planner's 0.30 m collision radius and half a voxel,
  /// rounded up, as RandomSceneConfig::clearance [m].
  double clearance = 0.45;
  /// Distance from the scene bounds that the goals keep: the navigator plans inside the bounds and needs
  /// room to brake into a goal [m].
  double bounds_clearance = 0.45;
  /// Straight-line distance between consecutive goals (and from the start to the first) at least: a leg
  /// shorter than this barely leaves the take-off space of a 0.25 m vehicle [m].
  double min_separation = 2.0;
  /// Each leg's ground-truth shortest path at least this times its straight line, so that glass or walls
  /// stand in the way (a leg in open space is the same task for every method) [-].
  double min_detour_ratio = 1.2;
  /// Cell size of the ground-truth grid (paths and reachability) [m].
  double resolution = 0.1;
  /// Candidates drawn per goal before giving up [-].
  int max_draws = 4000;

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// `config.goals` goals for `scene` (its own goals are ignored), drawn with `seed`: the same scene, seed
/// and config give the same goals. Each goal lies in a free, reachable cell of the ground-truth grid, at
/// least `min_separation` from the previous goal (the start for the first), and the ground-truth shortest
/// path of each leg is at least `min_detour_ratio` times its straight line. Throws glassnav::Error naming
/// the scene and the goal when no such goal is found in `max_draws` candidates.
std::vector<Eigen::Vector3d> sampleGoals(const Scene& scene, std::uint64_t seed,
                                         const GoalSamplerConfig& config = {});

/// Length of the ground-truth shortest path from `a` to `b` [m] on the grid of sampleGoals (every point
/// at least `clearance` from geometry; between grid points straight segments checked at that clearance),
/// shortened by line of sight; nullopt when `b` is unreachable from `a`. An upper bound of the true
/// shortest path, a few cells above it round corners (its vertices are cell centres).
std::optional<double> groundTruthPathLength(const Scene& scene, const Eigen::Vector3d& a,
                                            const Eigen::Vector3d& b, double clearance = 0.45,
                                            double resolution = 0.1);

}  // namespace glassnav
