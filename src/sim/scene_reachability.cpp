// Ground-truth reachability of a scene's goals: what keeps the random scene families fair.
#include "scene_reachability.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

namespace glassnav {

namespace sim_detail {

ReachGrid::ReachGrid(const Scene& scene, double clearance, double resolution)
    : truth_(scene), clearance_(clearance), resolution_(resolution), lo_(scene.bounds.min()) {
  const Eigen::Vector3d extent = scene.bounds.sizes();
  for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / resolution)));
  step_ = extent.cwiseQuotient(n_.cast<double>());  // ≤ resolution on every axis
  const long cells = static_cast<long>(n_.x()) * n_.y() * n_.z();
  if (cells > 50'000'000L)
    fail("reachableGoals: ", cells, " cells; use a coarser resolution than ", resolution, " m");
  state_.assign(static_cast<std::size_t>(cells), -1);
  visited_.assign(static_cast<std::size_t>(cells), false);
}

bool ReachGrid::clear(const Eigen::Vector3d& p) const {
  return !truth_.nearestObstacle(p, clearance_).hit();
}

Eigen::Vector3d ReachGrid::centre(const Eigen::Vector3i& c) const {
  return Eigen::Vector3d(lo_ + (c.cast<double>().array() + 0.5).matrix().cwiseProduct(step_));
}

bool ReachGrid::isFree(const Eigen::Vector3i& c) {
  signed char& s = state_[static_cast<std::size_t>(index(c))];
  if (s < 0) s = clear(centre(c)) ? 1 : 0;
  return s == 1;
}

std::vector<Eigen::Vector3i> ReachGrid::near(const Eigen::Vector3d& p) {
  std::vector<Eigen::Vector3i> out;
  const Eigen::Vector3i c0 = ((p - lo_).cwiseQuotient(step_)).array().floor().cast<int>();
  for (int dz = -2; dz <= 2; ++dz)
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const Eigen::Vector3i c = c0 + Eigen::Vector3i(dx, dy, dz);
        if (inGrid(c) && (centre(c) - p).norm() <= resolution_ && isFree(c)) out.push_back(c);
      }
  return out;
}

void ReachGrid::flood(const std::vector<Eigen::Vector3i>& seeds) {
  std::deque<Eigen::Vector3i> queue;
  for (const auto& c : seeds) {
    visited_[static_cast<std::size_t>(index(c))] = true;
    queue.push_back(c);
  }
  while (!queue.empty()) {
    const Eigen::Vector3i c = queue.front();
    queue.pop_front();
    for (int a = 0; a < 3; ++a)
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        Eigen::Vector3i m = c;
        m[a] += sgn;
        if (!inGrid(m)) continue;
        const std::size_t i = static_cast<std::size_t>(index(m));
        if (visited_[i] || !isFree(m)) continue;
        visited_[i] = true;
        queue.push_back(m);
      }
  }
}

}  // namespace sim_detail

std::vector<bool> reachableGoals(const Scene& scene, double clearance, double resolution) {
  require(std::isfinite(clearance) && clearance > 0, "reachableGoals: clearance", clearance, "must be > 0 m");
  require(std::isfinite(resolution) && resolution > 0, "reachableGoals: resolution", resolution,
          "must be > 0 m");
  sim_detail::ReachGrid grid(scene, clearance, resolution);
  if (grid.clear(scene.start)) grid.flood(grid.near(scene.start));
  std::vector<bool> out;
  for (const Eigen::Vector3d& g : scene.goals) {
    bool reached = false;
    if (grid.clear(g))
      for (const auto& c : grid.near(g)) reached = reached || grid.visited(c);
    out.push_back(reached);
  }
  return out;
}

}  // namespace glassnav
