// Goals sampled from the ground-truth free space, each leg with something in its way.
#include "glassnav/sim/goal_sampler.hpp"

#include "glassnav/error.hpp"
#include "glassnav/sim/scene_truth.hpp"
#include "splitmix.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>

namespace glassnav {

void GoalSamplerConfig::validate() const {
  require(goals >= 1 && goals <= 1000, "GoalSamplerConfig.goals", goals, "must be in [1, 1000]");
  require(std::isfinite(clearance) && clearance > 0, "GoalSamplerConfig.clearance", clearance, "must be > 0 m");
  require(std::isfinite(bounds_clearance) && bounds_clearance >= 0, "GoalSamplerConfig.bounds_clearance",
          bounds_clearance, "must be >= 0 m");
  require(std::isfinite(min_separation) && min_separation >= 0, "GoalSamplerConfig.min_separation",
          min_separation, "must be >= 0 m");
  require(std::isfinite(min_detour_ratio) && min_detour_ratio >= 1.0, "GoalSamplerConfig.min_detour_ratio",
          min_detour_ratio, "must be >= 1");
  require(std::isfinite(resolution) && resolution > 0, "GoalSamplerConfig.resolution", resolution,
          "must be > 0 m");
  require(max_draws >= 1, "GoalSamplerConfig.max_draws", max_draws, "must be >= 1");
}

namespace {

// The ground truth on a grid of cell centres: free where `clearance` from every box, frame and glass pane.
class TruthGrid {
 public:
  TruthGrid(const Scene& scene, double clearance, double resolution)
      : truth_(scene), clearance_(clearance), lo_(scene.bounds.min()) {
    const Eigen::Vector3d extent = scene.bounds.sizes();
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / resolution)));
    step_ = extent.cwiseQuotient(n_.cast<double>());  // ≤ resolution on every axis
    const long cells = static_cast<long>(n_.x()) * n_.y() * n_.z();
    if (cells > 50'000'000L) fail("sampleGoals: ", cells, " cells; use a coarser resolution than ", resolution, " m");
    free_.assign(static_cast<std::size_t>(cells), -1);
  }

  long cells() const { return static_cast<long>(free_.size()); }
  Eigen::Vector3d centre(long i) const {
    const Eigen::Vector3i c = cell(i);
    return lo_ + (c.cast<double>().array() + 0.5).matrix().cwiseProduct(step_);
  }
  bool clear(const Eigen::Vector3d& p) const { return !truth_.nearestObstacle(p, clearance_).hit(); }
  bool isFree(long i) {
    signed char& s = free_[static_cast<std::size_t>(i)];
    if (s < 0) s = clear(centre(i)) ? 1 : 0;
    return s == 1;
  }
  // Straight segment a → b clear at every sample half a cell apart.
  bool lineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const double h = 0.5 * step_.minCoeff();
    const int samples = std::max(1, static_cast<int>(std::ceil((b - a).norm() / h)));
    for (int k = 1; k < samples; ++k)
      if (!clear(a + (b - a) * (static_cast<double>(k) / samples))) return false;
    return true;
  }

  // Shortest 26-connected paths from `p` (joined to the grid through the free centres within one cell):
  // distance per cell (+∞ unreachable) and the predecessor (−1 at the roots).
  void dijkstra(const Eigen::Vector3d& p, std::vector<float>& dist, std::vector<long>& parent) {
    dist.assign(free_.size(), std::numeric_limits<float>::infinity());
    parent.assign(free_.size(), -1);
    using Item = std::pair<float, long>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    if (clear(p))
      for (long i : near(p)) {
        dist[static_cast<std::size_t>(i)] = static_cast<float>((centre(i) - p).norm());
        open.push({dist[static_cast<std::size_t>(i)], i});
      }
    while (!open.empty()) {
      const auto [d, i] = open.top();
      open.pop();
      if (d > dist[static_cast<std::size_t>(i)]) continue;
      const Eigen::Vector3i c = cell(i);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const Eigen::Vector3i m = c + Eigen::Vector3i(dx, dy, dz);
            if ((dx == 0 && dy == 0 && dz == 0) || !inGrid(m)) continue;
            const long j = index(m);
            const float w = static_cast<float>(Eigen::Vector3d(dx, dy, dz).cwiseProduct(step_).norm());
            if (d + w >= dist[static_cast<std::size_t>(j)] || !isFree(j)) continue;
            dist[static_cast<std::size_t>(j)] = d + w;
            parent[static_cast<std::size_t>(j)] = i;
            open.push({d + w, j});
          }
    }
  }

  // The free centres within one cell of p: where a point joins the grid.
  std::vector<long> near(const Eigen::Vector3d& p) {
    std::vector<long> out;
    const Eigen::Vector3i c0 = ((p - lo_).cwiseQuotient(step_)).array().floor().cast<int>();
    const double reach = step_.maxCoeff();
    for (int dz = -2; dz <= 2; ++dz)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const Eigen::Vector3i c = c0 + Eigen::Vector3i(dx, dy, dz);
          if (inGrid(c) && (centre(index(c)) - p).norm() <= reach && isFree(index(c))) out.push_back(index(c));
        }
    return out;
  }

  // Length of the path a → (cells back from `end` through `parent`) → b, shortened by line of sight.
  double pulledLength(const Eigen::Vector3d& a, long end, const Eigen::Vector3d& b,
                      const std::vector<long>& parent) const {
    std::vector<Eigen::Vector3d> path{b};
    for (long i = end; i >= 0; i = parent[static_cast<std::size_t>(i)]) path.push_back(centre(i));
    path.push_back(a);
    std::reverse(path.begin(), path.end());
    double length = 0.0;
    for (std::size_t i = 0; i + 1 < path.size();) {
      std::size_t j = i + 1;
      while (j + 1 < path.size() && lineOfSight(path[i], path[j + 1])) ++j;
      length += (path[j] - path[i]).norm();
      i = j;
    }
    return length;
  }

 private:
  Eigen::Vector3i cell(long i) const {
    const long x = i % n_.x(), y = (i / n_.x()) % n_.y(), z = i / (static_cast<long>(n_.x()) * n_.y());
    return {static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)};
  }
  long index(const Eigen::Vector3i& c) const {
    return (static_cast<long>(c.z()) * n_.y() + c.y()) * n_.x() + c.x();
  }
  bool inGrid(const Eigen::Vector3i& c) const { return (c.array() >= 0).all() && (c.array() < n_.array()).all(); }

  SceneTruth truth_;
  double clearance_;
  Eigen::Vector3d lo_, step_;
  Eigen::Vector3i n_;
  std::vector<signed char> free_;  // −1 not yet known, 0 blocked, 1 free
};

// A cell reached from `from` as the end of a leg: its pulled length, or nullopt when unreachable.
std::optional<double> legLength(TruthGrid& grid, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                const std::vector<float>& dist, const std::vector<long>& parent) {
  if (!grid.clear(to)) return std::nullopt;
  long best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (long i : grid.near(to)) {
    const double d = dist[static_cast<std::size_t>(i)] + (grid.centre(i) - to).norm();
    if (d < best_d) best_d = d, best = i;
  }
  if (best < 0 || !std::isfinite(best_d)) return std::nullopt;
  return grid.pulledLength(from, best, to, parent);
}

}  // namespace

std::optional<double> groundTruthPathLength(const Scene& scene, const Eigen::Vector3d& a,
                                            const Eigen::Vector3d& b, double clearance, double resolution) {
  require(std::isfinite(clearance) && clearance > 0, "groundTruthPathLength: clearance", clearance, "must be > 0 m");
  require(std::isfinite(resolution) && resolution > 0, "groundTruthPathLength: resolution", resolution,
          "must be > 0 m");
  TruthGrid grid(scene, clearance, resolution);
  std::vector<float> dist;
  std::vector<long> parent;
  grid.dijkstra(a, dist, parent);
  return legLength(grid, a, b, dist, parent);
}

std::vector<Eigen::Vector3d> sampleGoals(const Scene& scene, std::uint64_t seed, const GoalSamplerConfig& config) {
  config.validate();
  scene.validate();
  TruthGrid grid(scene, config.clearance, config.resolution);
  // SplitMix64 of the seed: nearby seeds give unrelated sequences; modulo draws keep it portable.
  sim_detail::SplitMix64 next(seed + 0x9E3779B97F4A7C15ULL);
  const Eigen::AlignedBox3d inner(scene.bounds.min().array() + config.bounds_clearance,
                                  scene.bounds.max().array() - config.bounds_clearance);
  std::vector<Eigen::Vector3d> goals;
  Eigen::Vector3d from = scene.start;
  std::vector<float> dist;
  std::vector<long> parent;
  for (int g = 0; g < config.goals; ++g) {
    grid.dijkstra(from, dist, parent);
    // Candidates: reachable free centres inside the inner bounds, in cell order (deterministic).
    std::vector<long> candidates;
    for (long i = 0; i < grid.cells(); ++i)
      if (std::isfinite(dist[static_cast<std::size_t>(i)]) && inner.contains(grid.centre(i))) candidates.push_back(i);
    if (candidates.empty()) fail("sampleGoals: scene '", scene.name, "': no reachable free space for goal ", g);
    bool found = false;
    for (int draw = 0; draw < config.max_draws && !found; ++draw) {
      const long i = candidates[static_cast<std::size_t>(next() % candidates.size())];
      const Eigen::Vector3d p = grid.centre(i);
      const double straight = (p - from).norm();
      if (straight < config.min_separation) continue;
      // The grid distance is an upper bound of the pulled one: a cheap rejection first.
      if (dist[static_cast<std::size_t>(i)] < config.min_detour_ratio * straight) continue;
      const double length = grid.pulledLength(from, i, p, parent);
      if (length < config.min_detour_ratio * straight) continue;
      goals.push_back(p);
      from = p;
      found = true;
    }
    if (!found)
      fail("sampleGoals: scene '", scene.name, "' seed ", seed, ": no goal ", g, " at least ", config.min_separation,
           " m from the last with a ground-truth path ", config.min_detour_ratio, "x its straight line in ",
           config.max_draws, " draws");
  }
  return goals;
}

}  // namespace glassnav
