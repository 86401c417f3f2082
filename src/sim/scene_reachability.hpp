#pragma once
// Private: the ground-truth reachability grid behind reachableGoals (scene_reachability.cpp).

#include "glassnav/sim/random_scene.hpp"
#include "glassnav/sim/scene_truth.hpp"

#include <Eigen/Core>

#include <vector>

namespace glassnav::sim_detail {

/// Cell centres over scene.bounds, at most `resolution` apart on each axis; a cell is free when its
/// centre is `clearance` from every obstacle (tested lazily, once per cell). flood() marks what a
/// 6-connected walk over free cells reaches.
class ReachGrid {
 public:
  /// Throws glassnav::Error where the grid would exceed 50 million cells.
  ReachGrid(const Scene& scene, double clearance, double resolution);

  /// Whether point p [m] is `clearance` from every obstacle.
  bool clear(const Eigen::Vector3d& p) const;
  /// The free centres within `resolution` of p (p itself clear): where a point joins the grid.
  std::vector<Eigen::Vector3i> near(const Eigen::Vector3d& p);
  /// Marks the seeds and every free cell 6-connected to them as visited.
  void flood(const std::vector<Eigen::Vector3i>& seeds);
  bool visited(const Eigen::Vector3i& c) const { return visited_[static_cast<std::size_t>(index(c))]; }

 private:
  long index(const Eigen::Vector3i& c) const {
    return (static_cast<long>(c.z()) * n_.y() + c.y()) * n_.x() + c.x();
  }
  Eigen::Vector3d centre(const Eigen::Vector3i& c) const;
  bool isFree(const Eigen::Vector3i& c);
  bool inGrid(const Eigen::Vector3i& c) const {
    return (c.array() >= 0).all() && (c.array() < n_.array()).all();
  }

  SceneTruth truth_;
  double clearance_, resolution_;
  Eigen::Vector3d lo_, step_;
  Eigen::Vector3i n_;
  std::vector<signed char> state_;  // -1 unknown, 0 blocked, 1 free
  std::vector<bool> visited_;
};

}  // namespace glassnav::sim_detail
