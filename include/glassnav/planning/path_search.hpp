#pragma once
/// @file
/// A* on a 26-connected grid over a CollisionChecker (the inflated map), bounded by the checker's
/// bounds, and line-of-sight pruning of the path to a few waypoints. "No path" is a result.

#include "glassnav/planning/collision_checker.hpp"
#include "glassnav/planning/planning_config.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// Outcome of one search.
struct PathSearchResult {
  PlanStatus status = PlanStatus::NoPath;  ///< Ok, NoPath, StartBlocked, GoalBlocked or OutOfBounds
  std::vector<Eigen::Vector3d> path;       ///< start, grid points, goal (exact start and goal) [m]
  long expansions = 0;                     ///< nodes expanded [-]
  long checks = 0;                         ///< collision checks made [-]
  std::string message;                     ///< why it failed, empty when ok
  bool budget_exhausted = false;           ///< NoPath because max_expansions was reached
  bool too_large = false;                  ///< NoPath because the grid would exceed max_cells

  bool ok() const { return status == PlanStatus::Ok; }
};

/// Weighted A* (ε = heuristic_weight, octile heuristic), coarse lattice first, whose buffers are
/// reused between searches, so repeated replanning allocates nothing once the grid size has been seen.
class PathSearch {
 public:
  explicit PathSearch(PathSearchConfig config = {});

  /// Path from `start` to `goal` [m]. The search box is checker.bounds() where they are bounded and
  /// fit max_cells; otherwise bbox(start, goal) grown by config.region_margin (∩ bounds), the margin
  /// doubled (at most 4 times) while the box holds no path. Grid points lie on a lattice anchored at
  /// the box's minimum corner. A lattice coarse_factor times coarser is searched first; its path is
  /// used when every step of it is free at check_step (a step that is not is re-searched on the fine
  /// lattice in a small box around it), else the config.resolution lattice decides.
  PathSearchResult search(const CollisionChecker& checker, const Eigen::Vector3d& start,
                          const Eigen::Vector3d& goal);

  const PathSearchConfig& config() const { return config_; }

 private:
  PathSearchResult searchIn(const CollisionChecker& checker, const Eigen::Vector3d& start,
                            const Eigen::Vector3d& goal, const AxisAlignedBox& box, double resolution,
                            bool verify_steps);
  bool repairSteps(const CollisionChecker& checker, PathSearchResult& coarse, const AxisAlignedBox& box);
  // The pieces of searchIn: the lattice of one search, the scratch arrays' reset, the A* loop, the
  // first step of a path that clips an obstacle, and the path read back from the parents.
  struct Lattice;
  void resetScratch(long cells);
  void touch(long i);
  bool expand(const CollisionChecker& checker, const Lattice& grid, const std::array<long, 3>& sc,
              const std::array<long, 3>& gc, PathSearchResult& r);
  std::optional<long> clippingPoint(const CollisionChecker& checker, const Lattice& grid,
                                    const std::vector<Eigen::Vector3d>& path, long& checks) const;
  void tracePath(const Lattice& grid, long g_idx, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                 PathSearchResult& r) const;
  PathSearchConfig config_;
  std::vector<float> g_;
  std::vector<std::int32_t> parent_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint8_t> flags_;
  std::vector<std::vector<std::uint32_t>> buckets_;
  std::uint32_t generation_ = 0;
};

/// Line-of-sight pruning: indices of the kept points of `path` (first and last always kept) such that
/// the straight segment between consecutive kept points is free at samples every `step` [m]. Greedy
/// with galloping search for the farthest visible point, so it needs O(log n) segment checks per kept
/// point.
std::vector<size_t> prunePath(const CollisionChecker& checker, const std::vector<Eigen::Vector3d>& path,
                              double step);

}  // namespace glassnav
