#include "glassnav/map/volumetric_map.hpp"

#include "glassnav/error.hpp"
#include "volumetric_internal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

namespace {

bool probability(double p) {
  return std::isfinite(p) && p > 0.0 && p < 1.0;
}

}  // namespace

const char* toString(VoxelState state) {
  switch (state) {
    case VoxelState::Unknown:
      return "unknown";
    case VoxelState::Free:
      return "free";
    case VoxelState::Occupied:
      return "occupied";
  }
  return "invalid";
}

void VolumetricMapConfig::validate() const {
  require(std::isfinite(resolution) && resolution >= 0.01 && resolution <= 10.0,
          "VolumetricMapConfig.resolution", resolution, "must be in [0.01, 10] m");
  require(std::isfinite(collision_radius) && collision_radius >= 0 && collision_radius <= 50 * resolution,
          "VolumetricMapConfig.collision_radius", collision_radius, "must be in [0, 50 resolution] m");
  require(std::isfinite(max_range) && max_range > 0, "VolumetricMapConfig.max_range", max_range,
          "must be finite and > 0 m");
  require(std::isfinite(min_range) && min_range >= 0 && min_range < max_range,
          "VolumetricMapConfig.min_range", min_range, "must be in [0, max_range) m");
  require(pixel_stride >= 1, "VolumetricMapConfig.pixel_stride", pixel_stride, "must be >= 1");
  require(probability(prob_hit) && prob_hit > 0.5, "VolumetricMapConfig.prob_hit", prob_hit,
          "must be in (0.5, 1)");
  require(probability(prob_miss) && prob_miss < 0.5, "VolumetricMapConfig.prob_miss", prob_miss,
          "must be in (0, 0.5)");
  require(probability(clamp_min), "VolumetricMapConfig.clamp_min", clamp_min, "must be in (0, 1)");
  require(probability(clamp_max) && clamp_max > clamp_min, "VolumetricMapConfig.clamp_max", clamp_max,
          "must be in (clamp_min, 1)");
  require(
      probability(occupancy_threshold) && occupancy_threshold > clamp_min && occupancy_threshold < clamp_max,
      "VolumetricMapConfig.occupancy_threshold", occupancy_threshold, "must be in (clamp_min, clamp_max)");
  require(!bounds.empty() && !bounds.min.hasNaN() && !bounds.max.hasNaN(), "VolumetricMapConfig.bounds",
          "(box)", "must not be empty");
}

InflationCache::InflationCache(double resolution, double radius) {
  // Voxel centres within radius + res/2: the sphere reaches the inscribed ball of the voxel.
  const double reach = radius / resolution + 0.5;
  const int r = static_cast<int>(std::ceil(reach));
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (dx * dx + dy * dy + dz * dz <= reach * reach + 1e-9) offsets_.push_back({dx, dy, dz});
}

void InflationCache::stamp(const octomap::OcTreeKey& k, int delta) {
  const auto bump = [delta](std::uint16_t& count) {  // true when "count > 0" flipped
    const bool was = count != 0;
    count = static_cast<std::uint16_t>(delta > 0 ? count + 1 : (count > 0 ? count - 1 : 0));
    return was != (count != 0);
  };
  const auto mirror = [this](long i, bool on) {
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if (on)
      dense_[static_cast<size_t>(i) >> 6] |= bit;
    else
      dense_[static_cast<size_t>(i) >> 6] &= ~bit;
  };
  // The sphere inside the dense counts: one index and fixed index steps, no hashing.
  const long centre = denseIndex(k[0], k[1], k[2]);
  if (!counts_.empty() && centre >= 0 && k[0] - reach_ >= lo_[0] && k[1] - reach_ >= lo_[1] &&
      k[2] - reach_ >= lo_[2] && k[0] + reach_ < lo_[0] + size_[0] && k[1] + reach_ < lo_[1] + size_[1] &&
      k[2] + reach_ < lo_[2] + size_[2]) {
    for (const long step : index_offsets_) {
      const long i = centre + step;
      if (bump(counts_[static_cast<size_t>(i)])) mirror(i, counts_[static_cast<size_t>(i)] != 0);
    }
    return;
  }
  std::uint64_t last = ~std::uint64_t{0};
  Brick* brick = nullptr;
  for (const auto& o : offsets_) {
    const int x = k[0] + o[0], y = k[1] + o[1], z = k[2] + o[2];
    if (x < 0 || y < 0 || z < 0 || x > 0xffff || y > 0xffff || z > 0xffff) continue;
    const long i = dense_.empty() ? -1 : denseIndex(x, y, z);
    if (i >= 0 && !counts_.empty()) {
      if (bump(counts_[static_cast<size_t>(i)])) mirror(i, counts_[static_cast<size_t>(i)] != 0);
      continue;
    }
    const std::uint64_t b = brickIndex(x, y, z);
    if (b != last) {
      last = b;
      if (delta > 0) {
        brick = &bricks_.try_emplace(b).first->second;  // value-initialised: all counts zero
      } else {
        const auto it = bricks_.find(b);
        brick = it == bricks_.end() ? nullptr : &it->second;
      }
    }
    if (brick == nullptr) continue;
    auto& count = (*brick)[cellIndex(x, y, z)];
    if (bump(count) && i >= 0) mirror(i, count != 0);
  }
}

void InflationCache::enableDense(const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi,
                                 std::uint64_t max_bits, std::uint64_t max_counts) {
  std::uint64_t bits = 1;
  for (int a = 0; a < 3; ++a) {
    lo_[a] = lo[a];
    size_[a] = static_cast<int>(hi[a]) - static_cast<int>(lo[a]) + 1;
    if (size_[a] <= 0) return;
    bits *= static_cast<std::uint64_t>(size_[a]);
  }
  if (bits > max_bits) {
    size_ = {0, 0, 0};
    return;
  }
  dense_.assign(static_cast<size_t>((bits + 63) / 64), 0);
  if (bits > max_counts) return;
  counts_.assign(static_cast<size_t>(bits), 0);
  index_offsets_.clear();
  reach_ = 0;
  for (const auto& o : offsets_) {
    index_offsets_.push_back((static_cast<long>(o[2]) * size_[1] + o[1]) * size_[0] + o[0]);
    reach_ = std::max({reach_, std::abs(o[0]), std::abs(o[1]), std::abs(o[2])});
  }
}

VolumetricMap::Impl::Impl(const VolumetricMapConfig& c)
    : tree(c.resolution),
      key_factor(1. / tree.getResolution()),
      key_max(1 << (tree.getTreeDepth() - 1)),
      cache(c.resolution, c.collision_radius) {
  tree.setProbHit(c.prob_hit);
  tree.setProbMiss(c.prob_miss);
  tree.setClampingThresMin(c.clamp_min);
  tree.setClampingThresMax(c.clamp_max);
  tree.setOccupancyThres(c.occupancy_threshold);
}

bool VolumetricMap::Impl::refresh(std::uint64_t packed, bool tree_occupied) {
  // One probe of `occupied` decides in the common case; the glass layer is consulted only when a
  // voxel is about to be released, or (for the journal) when an occupied one is hit again.
  if (tree_occupied) {
    if (!occupied.insert(packed)) {
      if (glass.contains(packed)) record(packed);  // its octree state may have flipped
      return false;
    }
    cache.add(unpackKey(packed));
    record(packed);
    return true;
  }
  if (!occupied.contains(packed)) return false;
  if (glass.contains(packed)) {
    record(packed);
    return false;
  }
  occupied.erase(packed);
  cache.remove(unpackKey(packed));
  record(packed);
  return true;
}

void VolumetricMap::Impl::rebuild() {
  occupied.clear();
  cache.clear();
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    // A pruned leaf stands for 2^(depth − d) voxels per axis.
    const octomap::OcTreeKey base = it.getIndexKey();
    const unsigned n = 1u << (depth - it.getDepth());
    for (unsigned z = 0; z < n; ++z)
      for (unsigned y = 0; y < n; ++y)
        for (unsigned x = 0; x < n; ++x)
          refresh(packKey(octomap::OcTreeKey(static_cast<octomap::key_type>(base[0] + x),
                                             static_cast<octomap::key_type>(base[1] + y),
                                             static_cast<octomap::key_type>(base[2] + z))),
                  true);
  }
  glass.forEach([&](std::uint64_t g) {
    if (occupied.insert(g)) cache.add(unpackKey(g));
  });
}

VolumetricMap::VolumetricMap(VolumetricMapConfig config) : config_(std::move(config)) {
  config_.validate();
  impl_ = std::make_unique<Impl>(config_);
  octomap::OcTreeKey lo, hi;
  // 2^28 bits (32 MiB) covers e.g. 100 × 100 × 25 m at 0.1 m; larger bounds use the bricks alone (and
  // the saturation flags their hash sets).
  if (config_.bounds.bounded() && impl_->tree.coordToKeyChecked(toOcto(config_.bounds.min), lo) &&
      impl_->tree.coordToKeyChecked(toOcto(config_.bounds.max), hi)) {
    impl_->cache.enableDense(lo, hi, std::uint64_t{1} << 28, std::uint64_t{1} << 24);
    impl_->saturation.enableDense(lo, hi, std::uint64_t{1} << 27);  // 32 MiB at most
  }
}

VolumetricMap::~VolumetricMap() = default;
VolumetricMap::VolumetricMap(VolumetricMap&&) noexcept = default;
VolumetricMap& VolumetricMap::operator=(VolumetricMap&&) noexcept = default;

const octomap::OcTree& VolumetricMap::octree() const {
  return impl_->tree;
}
long VolumetricMap::revision() const {
  return impl_->revision;
}
long VolumetricMap::changeStamp() const {
  return impl_->journal_base + static_cast<long>(impl_->journal.size());
}
bool VolumetricMap::changedSince(long stamp, const Eigen::AlignedBox3d& box) const {
  const Impl& m = *impl_;
  if (stamp < m.journal_base || stamp > changeStamp()) return true;
  if (stamp == changeStamp()) return false;
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) return true;
  // Keys of the voxels whose centres may lie in the box, one voxel of slack for rounding.
  const double r = m.tree.getResolution();
  octomap::OcTreeKey lo, hi;
  if (!m.tree.coordToKeyChecked(toOcto(Eigen::Vector3d(box.min().array() - r)), lo) ||
      !m.tree.coordToKeyChecked(toOcto(Eigen::Vector3d(box.max().array() + r)), hi))
    return true;
  const auto inBox = [&](const octomap::OcTreeKey& k) {
    return k[0] >= lo[0] && k[0] <= hi[0] && k[1] >= lo[1] && k[1] <= hi[1] && k[2] >= lo[2] && k[2] <= hi[2];
  };
  const std::size_t chunk = Impl::kJournalChunk;
  for (std::size_t i = static_cast<std::size_t>(stamp - m.journal_base); i < m.journal.size();) {
    const std::size_t c = i / chunk, end = std::min(m.journal.size(), (c + 1) * chunk);
    const auto& b = m.journal_boxes[c];
    if (b[0] <= hi[0] && b[3] >= lo[0] && b[1] <= hi[1] && b[4] >= lo[1] && b[2] <= hi[2] && b[5] >= lo[2])
      for (std::size_t j = i; j < end; ++j)
        if (inBox(unpackKey(m.journal[j]))) return true;
    i = end;
  }
  return false;
}
size_t VolumetricMap::occupiedVoxelCount() const {
  return impl_->occupied.size();
}
size_t VolumetricMap::glassVoxelCount() const {
  return impl_->glass.size();
}

std::vector<Eigen::Vector3d> VolumetricMap::glassVoxels() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(impl_->glass.size());
  impl_->glass.forEach([&](std::uint64_t g) {
    const octomap::point3d c = impl_->tree.keyToCoord(unpackKey(g));
    out.emplace_back(c.x(), c.y(), c.z());
  });
  return out;
}

long VolumetricMap::insertGlassPoints(const std::vector<Eigen::Vector3d>& points, long* skipped) {
  long added = 0, outside = 0;
  for (const auto& p : points) {
    octomap::OcTreeKey k;
    if (!p.allFinite() || !impl_->tree.coordToKeyChecked(toOcto(p), k)) {
      ++outside;
      continue;
    }
    const std::uint64_t packed = packKey(k);
    if (!impl_->glass.insert(packed)) continue;
    impl_->record(packed);
    ++added;
    if (impl_->occupied.insert(packed)) impl_->cache.add(k);
  }
  if (skipped) *skipped = outside;
  if (added > 0) ++impl_->revision;
  return added;
}

long VolumetricMap::insertConfirmedGlass(const GlassSurface& surface, long* skipped) {
  std::vector<Eigen::Vector3d> points;
  if (!isDegenerate(surface.polygon))
    points = samplePolygonCloud(surface.frame, surface.polygon, 0.5 * config_.resolution);
  points.insert(points.end(), surface.cloud.begin(), surface.cloud.end());
  if (points.empty())
    fail("VolumetricMap::insertConfirmedGlass: surface ", surface.id, " has neither a polygon nor a cloud");
  return insertGlassPoints(points, skipped);
}

VoxelState VolumetricMap::state(const Eigen::Vector3d& p) const {
  octomap::OcTreeKey k;
  if (!p.allFinite() || !impl_->tree.coordToKeyChecked(toOcto(p), k)) return VoxelState::Unknown;
  if (impl_->glass.contains(packKey(k))) return VoxelState::Occupied;
  const octomap::OcTreeNode* node = impl_->tree.search(k);
  if (node == nullptr) return VoxelState::Unknown;
  return impl_->tree.isNodeOccupied(node) ? VoxelState::Occupied : VoxelState::Free;
}

bool VolumetricMap::isGlass(const Eigen::Vector3d& p) const {
  octomap::OcTreeKey k;
  return p.allFinite() && impl_->tree.coordToKeyChecked(toOcto(p), k) && impl_->glass.contains(packKey(k));
}

double VolumetricMap::nearestOccupied(const Eigen::Vector3d& p, double radius) const {
  double best = std::numeric_limits<double>::infinity();
  octomap::OcTreeKey k;
  if (!p.allFinite() || !(radius >= 0) || !impl_->tree.coordToKeyChecked(toOcto(p), k)) return best;
  const double res = config_.resolution;
  const int n = static_cast<int>(std::ceil(radius / res));
  for (int dz = -n; dz <= n; ++dz)
    for (int dy = -n; dy <= n; ++dy)
      for (int dx = -n; dx <= n; ++dx) {
        const int x = k[0] + dx, y = k[1] + dy, z = k[2] + dz;
        if (x < 0 || y < 0 || z < 0 || x > 0xffff || y > 0xffff || z > 0xffff) continue;
        const octomap::OcTreeKey q(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                   static_cast<octomap::key_type>(z));
        if (!impl_->occupied.contains(packKey(q))) continue;
        const octomap::point3d c = impl_->tree.keyToCoord(q);
        const double d = (Eigen::Vector3d(c.x(), c.y(), c.z()) - p).norm();
        if (d <= radius) best = std::min(best, d);
      }
  return best;
}

bool VolumetricMap::Impl::unknownNear(const octomap::OcTreeKey& k) const {
  for (const auto& o : cache.offsets()) {
    const int x = k[0] + o[0], y = k[1] + o[1], z = k[2] + o[2];
    if (x < 0 || y < 0 || z < 0 || x > 0xffff || y > 0xffff || z > 0xffff) return true;
    const octomap::OcTreeKey q(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                               static_cast<octomap::key_type>(z));
    if (tree.search(q) == nullptr) return true;
  }
  return false;
}

namespace {

// A point this close to a voxel face counts as lying in the voxels on both sides: the planner's
// lattice points sit exactly on faces (lattice spacing = voxel size), and a trajectory evaluated there
// lands a rounding error to either side.
constexpr double kFaceTolerance = 1e-5;  // [m]

// floor(x / res) + 32768 without a call into libm (x86-64 has no rounding instruction before SSE4.1,
// and the planner asks this six times per point): truncate, then step down below a negative
// non-integer. The same value as std::floor for |x / res| < 2⁶³.
long voxelIndex(double x, double res) {
  const double q = x / res;
  long f = static_cast<long>(q);
  if (static_cast<double>(f) > q) --f;
  return f + 32768;
}

}  // namespace

bool VolumetricMap::isFree(const Eigen::Vector3d& p) const {
  if (!p.allFinite() || !config_.bounds.contains(p)) return false;
  const double res = impl_->tree.getResolution();
  std::array<long, 3> lo, hi;
  for (int i = 0; i < 3; ++i) {
    lo[i] = voxelIndex(p[i] - kFaceTolerance, res);
    hi[i] = voxelIndex(p[i] + kFaceTolerance, res);
    if (lo[i] < 0 || hi[i] > 0xffff) return false;
  }
  if (impl_->cache.anyBlocked(lo, hi)) return false;
  if (config_.unknown_is_free) return true;
  for (long x = lo[0]; x <= hi[0]; ++x)
    for (long y = lo[1]; y <= hi[1]; ++y)
      for (long z = lo[2]; z <= hi[2]; ++z) {
        const octomap::OcTreeKey k(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                   static_cast<octomap::key_type>(z));
        if (impl_->unknownNear(k)) return false;
      }
  return true;
}

bool VolumetricMap::isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) const {
  if (!std::isfinite(step) || !(step > 0))
    fail("VolumetricMap::isSegmentFree: step must be > 0 m (got ", step, ")");
  // The bounds are a box, so both ends inside means the whole segment is inside.
  if (!isFree(a) || !isFree(b)) return false;
  const double res = impl_->tree.getResolution();
  // Amanatides–Woo traversal of every voxel the line from p to q passes through.
  const auto traverse = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    long k[3], end[3];
    int dir[3];
    double t_max[3], t_delta[3];
    const Eigen::Vector3d d = q - p;
    long budget = 1;
    for (int i = 0; i < 3; ++i) {
      k[i] = voxelIndex(p[i], res);
      end[i] = voxelIndex(q[i], res);
      if (k[i] < 0 || k[i] > 0xffff || end[i] < 0 || end[i] > 0xffff) return false;
      budget += std::abs(end[i] - k[i]);
      const double lower = static_cast<double>(k[i] - 32768) * res;
      if (d[i] > 0) {
        dir[i] = 1, t_max[i] = (lower + res - p[i]) / d[i], t_delta[i] = res / d[i];
      } else if (d[i] < 0) {
        dir[i] = -1, t_max[i] = (lower - p[i]) / d[i], t_delta[i] = -res / d[i];
      } else {
        dir[i] = 0, t_max[i] = t_delta[i] = std::numeric_limits<double>::infinity();
      }
    }
    for (long visited = 0; visited <= budget; ++visited) {
      const octomap::OcTreeKey key(static_cast<octomap::key_type>(k[0]), static_cast<octomap::key_type>(k[1]),
                                   static_cast<octomap::key_type>(k[2]));
      if (!impl_->keyFree(key, config_.unknown_is_free)) return false;
      if (k[0] == end[0] && k[1] == end[1] && k[2] == end[2]) return true;
      const int axis = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
      if (t_max[axis] > 1.0) break;  // rounding at the far end; the end voxel was checked by isFree
      k[axis] += dir[axis];
      t_max[axis] += t_delta[axis];
    }
    return true;
  };
  // isFree() looks at a small cube round the point; the cube's corners trace these eight lines.
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d o((c & 1) ? kFaceTolerance : -kFaceTolerance,
                            (c & 2) ? kFaceTolerance : -kFaceTolerance,
                            (c & 4) ? kFaceTolerance : -kFaceTolerance);
    if (!traverse(a + o, b + o)) return false;
  }
  return true;
}

void VolumetricMap::save(const std::string& path) const {
  octomap::OcTree copy(impl_->tree);
  impl_->glass.forEach(
      [&](std::uint64_t g) { copy.setNodeValue(unpackKey(g), copy.getClampingThresMaxLog()); });
  copy.toMaxLikelihood();
  copy.prune();
  if (!copy.writeBinary(path)) fail(path, ": cannot write the OctoMap .bt file");
}

VolumetricMap VolumetricMap::load(const std::string& path, VolumetricMapConfig config) {
  octomap::OcTree file_tree(config.resolution > 0 ? config.resolution : 0.1);
  if (!file_tree.readBinary(path)) fail(path, ": cannot read an OctoMap .bt file");
  config.resolution = file_tree.getResolution();
  VolumetricMap map(std::move(config));
  map.impl_->tree.swapContent(file_tree);
  map.impl_->rebuild();
  ++map.impl_->revision;
  map.impl_->journal_base = 1;  // a stamp of a map before it (0 and up) is not this map's
  return map;
}

}  // namespace glassnav
