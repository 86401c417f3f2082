#include "glassnav/planning/path_search.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

namespace glassnav {

namespace {

constexpr std::uint8_t kClosed = 1, kChecked = 2, kFree = 4;

// Octile distance on a 26-connected grid, in cells.
double octile(long dx, long dy, long dz) {
  long a = std::labs(dx), b = std::labs(dy), c = std::labs(dz);
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return 1.7320508075688772 * a + 1.4142135623730951 * (b - a) + static_cast<double>(c - b);
}

double gridCells(const AxisAlignedBox& box, double res) {
  double cells = 1;
  for (int a = 0; a < 3; ++a) cells *= std::floor((box.max(a) - box.min(a)) / res) + 1;
  return cells;
}

}  // namespace

bool PathSearch::repairSteps(const CollisionChecker& checker, PathSearchResult& coarse,
                             const AxisAlignedBox& box) {
  // A coarse step may clip an obstacle between its two free lattice points; such a step is replaced by
  // a fine search in a small box around it.
  const double margin = 2.0 * config_.resolution * config_.coarse_factor;
  std::vector<Eigen::Vector3d> out{coarse.path.front()};
  for (size_t i = 1; i < coarse.path.size(); ++i) {
    const Eigen::Vector3d& a = coarse.path[i - 1];
    const Eigen::Vector3d& b = coarse.path[i];
    if (checker.isSegmentFree(a, b, config_.check_step)) {
      out.push_back(b);
      continue;
    }
    const AxisAlignedBox local = AxisAlignedBox{a.cwiseMin(b), a.cwiseMax(b)}.grown(margin).intersection(box);
    const PathSearchResult fine = searchIn(checker, a, b, local, config_.resolution, true);
    coarse.expansions += fine.expansions;
    coarse.checks += fine.checks;
    if (!fine.ok()) return false;
    out.insert(out.end(), fine.path.begin() + 1, fine.path.end());
  }
  coarse.path = std::move(out);
  return true;
}

PathSearch::PathSearch(PathSearchConfig config) : config_(std::move(config)) {
  config_.validate();
}

PathSearchResult PathSearch::search(const CollisionChecker& checker, const Eigen::Vector3d& start,
                                    const Eigen::Vector3d& goal) {
  if (!start.allFinite() || !goal.allFinite()) fail("PathSearch::search: start and goal must be finite");
  long expansions = 0, checks = 0;
  // Coarse lattice first: a concave obstacle makes A* flood the space in front of it, and a lattice
  // `coarse_factor` times coarser floods that many³ fewer cells. Its path is used once every step is
  // free on the fine checks (steps that are not are re-searched finely nearby); where it finds none
  // (e.g. a door narrower than its cells) or a step cannot be repaired, the fine lattice decides, so
  // "no path" always comes from the fine search.
  auto attempt = [&](const AxisAlignedBox& box) {
    if (config_.coarse_factor > 1) {
      PathSearchResult c = searchIn(checker, start, goal, box, config_.resolution * config_.coarse_factor, false);
      const bool usable = c.ok() && repairSteps(checker, c, box);
      expansions += c.expansions;
      checks += c.checks;
      if (c.status == PlanStatus::StartBlocked || c.status == PlanStatus::GoalBlocked ||
          c.status == PlanStatus::OutOfBounds || usable) {
        c.expansions = expansions;
        c.checks = checks;
        return c;
      }
    }
    PathSearchResult f = searchIn(checker, start, goal, box, config_.resolution, true);
    expansions += f.expansions;
    checks += f.checks;
    f.expansions = expansions;
    f.checks = checks;
    return f;
  };
  const AxisAlignedBox bounds = checker.bounds();
  // A bounded checker whose whole box fits the grid budget is searched at once: the heuristic keeps
  // the search local anyway, and a failed search in a smaller box would flood it for nothing.
  if (bounds.bounded() && gridCells(bounds, config_.resolution) <= static_cast<double>(config_.max_cells))
    return attempt(bounds);
  // Otherwise search near start and goal first; where that box holds no path, grow it (doubling the
  // margin) up to the checker's bounds, so a detour round a long wall is still found.
  const AxisAlignedBox span{start.cwiseMin(goal), start.cwiseMax(goal)};
  double margin = config_.region_margin;
  for (int round = 0;; ++round) {
    const AxisAlignedBox box = span.grown(margin).intersection(bounds);
    PathSearchResult r = attempt(box);
    const double grown = 2 * margin + config_.resolution;
    const AxisAlignedBox next = span.grown(grown).intersection(bounds);
    const bool can_grow =
        (next.min.array() < box.min.array()).any() || (next.max.array() > box.max.array()).any();
    if (r.status != PlanStatus::NoPath || r.budget_exhausted || r.too_large || !can_grow || round >= 4)
      return r;
    margin = grown;
  }
}

// One search's lattice: grid points every `res` from the box's minimum corner, indexed x fastest.
struct PathSearch::Lattice {
  const AxisAlignedBox& box;
  double res;
  std::array<long, 3> dims;
  long nx, ny, nz, nxy;

  Lattice(const AxisAlignedBox& b, double r) : box(b), res(r) {
    for (int a = 0; a < 3; ++a) dims[a] = static_cast<long>(std::floor((box.max(a) - box.min(a)) / res)) + 1;
    nx = dims[0];
    ny = dims[1];
    nz = dims[2];
    nxy = nx * ny;
  }
  std::array<long, 3> cellOf(const Eigen::Vector3d& p) const {
    std::array<long, 3> c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<long>(std::lround((p(a) - box.min(a)) / res)), 0L, dims[a] - 1);
    return c;
  }
  long indexOf(const std::array<long, 3>& c) const { return (c[2] * ny + c[1]) * nx + c[0]; }
  // Cell coordinates of an index: in 32 bits (the grid has at most max_cells < 2³² cells), where a
  // 64-bit division costs several times more and the search divides at every expansion.
  void coordinatesOf(long idx, long& x, long& y, long& z) const {
    const auto i = static_cast<std::uint32_t>(idx), ux = static_cast<std::uint32_t>(nx);
    const std::uint32_t row = i / ux;
    x = static_cast<long>(i - row * ux);
    y = static_cast<long>(row % static_cast<std::uint32_t>(ny));
    z = static_cast<long>(row / static_cast<std::uint32_t>(ny));
  }
  Eigen::Vector3d pointAt(long x, long y, long z) const {
    return Eigen::Vector3d(box.min.x() + x * res, box.min.y() + y * res, box.min.z() + z * res);
  }
  Eigen::Vector3d pointOf(long idx) const {
    long x, y, z;
    coordinatesOf(idx, x, y, z);
    return pointAt(x, y, z);
  }
};

namespace {

struct Neighbour {
  int dx, dy, dz;
  long delta;
  float cost;
};

// The 26 steps to a cell's neighbours, with their index offsets and lengths [cells].
std::array<Neighbour, 26> neighbourSteps(long nx, long nxy) {
  std::array<Neighbour, 26> neighbours;
  int count = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int k = std::abs(dx) + std::abs(dy) + std::abs(dz);
        if (k == 0) continue;
        neighbours[count++] = {dx, dy, dz, dz * nxy + dy * nx + dx,
                               static_cast<float>(k == 1   ? 1.0
                                                  : k == 2 ? std::sqrt(2.0)
                                                           : std::sqrt(3.0))};
      }
  return neighbours;
}

// Open list: a bucket queue over f (in cells, bucket width 1/8 cell). Push and pop are O(1), where a
// binary heap spent most of the search sifting; within a bucket the last pushed comes first, which
// only reorders nodes whose f differs by less than a bucket.
struct BucketQueue {
  static constexpr double kBucketsPerCell = 8.0;
  std::vector<std::vector<std::uint32_t>>& buckets;
  size_t lowest = std::numeric_limits<size_t>::max();
  long queued = 0;

  explicit BucketQueue(std::vector<std::vector<std::uint32_t>>& storage) : buckets(storage) {
    for (auto& b : buckets) b.clear();
  }
  void push(double f, long idx) {
    const size_t b = static_cast<size_t>(f * kBucketsPerCell);
    if (b >= buckets.size()) buckets.resize(b + 1 + b / 2);
    buckets[b].push_back(static_cast<std::uint32_t>(idx));
    lowest = std::min(lowest, b);
    ++queued;
  }
  long pop() {
    while (buckets[lowest].empty()) ++lowest;
    const long cur = buckets[lowest].back();
    buckets[lowest].pop_back();
    --queued;
    return cur;
  }
};

// Fills r's status and message where start or goal cannot be searched from; true where both can.
bool endpointsUsable(const CollisionChecker& checker, const Eigen::Vector3d& start,
                     const Eigen::Vector3d& goal, const AxisAlignedBox& box, PathSearchResult& r) {
  if (!box.contains(start) || !box.contains(goal)) {
    r.status = PlanStatus::OutOfBounds;
    r.message =
        box.contains(start) ? "goal lies outside the search bounds" : "start lies outside the search bounds";
    return false;
  }
  if (!checker.isFree(start)) {
    r.status = PlanStatus::StartBlocked;
    r.message = "start is in collision";
    return false;
  }
  if (!checker.isFree(goal)) {
    r.status = PlanStatus::GoalBlocked;
    r.message = "goal is in collision";
    return false;
  }
  return true;
}

}  // namespace

void PathSearch::resetScratch(long n) {
  if (static_cast<long>(g_.size()) < n) {
    g_.assign(n, 0.0f);
    parent_.assign(n, -1);
    stamp_.assign(n, 0);
    flags_.assign(n, 0);
    generation_ = 0;
  }
  if (++generation_ == 0) {  // wrapped: forget every stamp
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 1;
  }
}

inline void PathSearch::touch(long i) {
  if (stamp_[i] != generation_) {
    stamp_[i] = generation_;
    g_[i] = std::numeric_limits<float>::infinity();
    parent_[i] = -1;
    flags_[i] = 0;
  }
}

bool PathSearch::expand(const CollisionChecker& checker, const Lattice& grid, const std::array<long, 3>& sc,
                        const std::array<long, 3>& gc, PathSearchResult& r) {
  const long nx = grid.nx, ny = grid.ny, nz = grid.nz;
  const std::array<Neighbour, 26> neighbours = neighbourSteps(nx, grid.nxy);
  const long s_idx = grid.indexOf(sc), g_idx = grid.indexOf(gc);
  const double weight = config_.heuristic_weight;
  // Start and goal grid points count as free: the exact points were checked by the caller.
  touch(s_idx);
  touch(g_idx);
  flags_[s_idx] |= kChecked | kFree;
  flags_[g_idx] |= kChecked | kFree;
  g_[s_idx] = 0.0f;
  BucketQueue open(buckets_);
  open.push(weight * octile(gc[0] - sc[0], gc[1] - sc[1], gc[2] - sc[2]), s_idx);
  while (open.queued > 0) {
    const long cur = open.pop();
    if (flags_[cur] & kClosed) continue;
    flags_[cur] |= kClosed;
    if (cur == g_idx) return true;
    if (++r.expansions > config_.max_expansions) return false;
    long cx, cy, cz;
    grid.coordinatesOf(cur, cx, cy, cz);
    const bool interior = cx > 0 && cy > 0 && cz > 0 && cx < nx - 1 && cy < ny - 1 && cz < nz - 1;
    const float g_cur = g_[cur];
    for (const Neighbour& nb_step : neighbours) {
      const long x = cx + nb_step.dx, y = cy + nb_step.dy, z = cz + nb_step.dz;
      if (!interior && (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz)) continue;
      const long nb = cur + nb_step.delta;
      touch(nb);
      std::uint8_t& f = flags_[nb];
      if (f & kClosed) continue;
      const float g = g_cur + nb_step.cost;
      if (!(g < g_[nb])) continue;
      if (!(f & kChecked)) {
        f |= kChecked;
        ++r.checks;
        if (checker.isFree(grid.pointAt(x, y, z))) f |= kFree;
      }
      if (!(f & kFree)) continue;
      g_[nb] = g;
      parent_[nb] = static_cast<std::int32_t>(cur);
      open.push(g + weight * octile(gc[0] - x, gc[1] - y, gc[2] - z), nb);
    }
  }
  return false;
}

void PathSearch::tracePath(const Lattice& grid, long g_idx, const Eigen::Vector3d& start,
                           const Eigen::Vector3d& goal, PathSearchResult& r) const {
  std::vector<Eigen::Vector3d> reversed;
  for (long i = g_idx; i != -1; i = parent_[i]) reversed.push_back(grid.pointOf(i));
  r.path.assign(reversed.rbegin(), reversed.rend());
  r.path.front() = start;
  if (r.path.size() == 1)
    r.path.push_back(goal);
  else
    r.path.back() = goal;
}

PathSearchResult PathSearch::searchIn(const CollisionChecker& checker, const Eigen::Vector3d& start,
                                      const Eigen::Vector3d& goal, const AxisAlignedBox& box, double res,
                                      bool verify_steps) {
  PathSearchResult r;
  if (!endpointsUsable(checker, start, goal, box, r)) return r;
  const Lattice grid(box, res);
  const double cells = gridCells(box, res);
  if (cells > static_cast<double>(config_.max_cells)) {
    r.too_large = true;
    r.message = detail::concat("search grid of ", cells, " cells exceeds PathSearchConfig.max_cells (",
                               config_.max_cells, ")");
    return r;
  }
  const auto sc = grid.cellOf(start), gc = grid.cellOf(goal);
  std::vector<long> banned;  // lattice points whose step from their parent clipped an obstacle
  std::vector<Eigen::Vector3d> clipping;  // the last path found, whose step clipped
  for (int round = 0;; ++round) {
    resetScratch(static_cast<long>(cells));
    for (long i : banned) {
      touch(i);
      flags_[i] |= kChecked;  // checked, and not free
    }
    if (!expand(checker, grid, sc, gc, r)) {
      if (!clipping.empty()) {
        // Taking the point out closed the way (a passage only the clipping step reaches): the path as
        // found is returned, as without the check; the replanner's insertions may still clear it.
        r.path = std::move(clipping);
        r.status = PlanStatus::Ok;
        return r;
      }
      r.budget_exhausted = r.expansions > config_.max_expansions;
      r.message = r.budget_exhausted
                      ? detail::concat("search stopped after PathSearchConfig.max_expansions = ",
                                       config_.max_expansions)
                      : std::string("no collision-free path between start and goal");
      return r;
    }
    tracePath(grid, grid.indexOf(gc), start, goal, r);
    r.status = PlanStatus::Ok;
    // A coarse path's steps are repaired by fine searches instead (repairSteps).
    if (!verify_steps || round >= config_.max_step_repairs) return r;
    const std::optional<long> ban = clippingPoint(checker, grid, r.path, r.checks);
    if (!ban) return r;
    banned.push_back(*ban);
    clipping = std::move(r.path);
    r.path.clear();
    r.status = PathSearchResult{}.status;
  }
}

std::optional<long> PathSearch::clippingPoint(const CollisionChecker& checker, const Lattice& grid,
                                              const std::vector<Eigen::Vector3d>& path, long& checks) const {
  // The first step that is not free on the fine checks: its lattice end is taken out (its start where
  // the end is the exact goal; neither where the step joins the exact start and goal).
  for (size_t i = 1; i < path.size(); ++i) {
    ++checks;
    if (checker.isSegmentFree(path[i - 1], path[i], config_.check_step)) continue;
    const size_t k = i + 1 < path.size() ? i : i - 1;
    if (k == 0) return std::nullopt;
    return grid.indexOf(grid.cellOf(path[k]));
  }
  return std::nullopt;
}

std::vector<size_t> prunePath(const CollisionChecker& checker, const std::vector<Eigen::Vector3d>& path,
                              double step) {
  std::vector<size_t> keep;
  if (path.empty()) return keep;
  keep.push_back(0);
  const size_t last = path.size() - 1;
  size_t anchor = 0;
  while (anchor < last) {
    // Gallop to bracket the farthest visible point, then bisect inside the bracket.
    size_t good = anchor + 1, probe = 1;
    size_t bad = last + 1;
    while (good < last) {
      const size_t j = std::min(last, anchor + 2 * probe);
      if (checker.isSegmentFree(path[anchor], path[j], step)) {
        good = j;
        probe *= 2;
      } else {
        bad = j;
        break;
      }
    }
    while (bad - good > 1) {
      const size_t mid = good + (bad - good) / 2;
      if (checker.isSegmentFree(path[anchor], path[mid], step))
        good = mid;
      else
        bad = mid;
    }
    keep.push_back(good);
    anchor = good;
  }
  return keep;
}

}  // namespace glassnav
