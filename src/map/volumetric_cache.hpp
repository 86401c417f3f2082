#pragma once
// Internals of VolumetricMap (volumetric_internal.hpp): packed voxel keys, the hash set of the occupied
// and glass layers, and the inflated occupancy cache behind the sphere check.

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace glassnav {

/// 48-bit packing of an octomap key (16 bits per axis).
inline std::uint64_t packKey(const octomap::OcTreeKey& k) {
  return static_cast<std::uint64_t>(k[0]) | (static_cast<std::uint64_t>(k[1]) << 16) |
         (static_cast<std::uint64_t>(k[2]) << 32);
}
inline octomap::OcTreeKey unpackKey(std::uint64_t p) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(p & 0xffff),
                            static_cast<octomap::key_type>((p >> 16) & 0xffff),
                            static_cast<octomap::key_type>((p >> 32) & 0xffff));
}

/// Open-addressing hash set of packed keys with deletion (backward-shift, no tombstones): the
/// occupied and glass sets are probed once per updated voxel, several times faster than
/// std::unordered_set.
class FlatHashSet {
 public:
  bool contains(std::uint64_t key) const {
    if (size_ == 0) return false;
    for (size_t i = slot(key); table_[i] != kEmpty; i = (i + 1) & mask_)
      if (table_[i] == key) return true;
    return false;
  }
  /// True when inserted (not present before).
  bool insert(std::uint64_t key) {
    if ((size_ + 1) * 2 > table_.size()) grow();
    size_t i = slot(key);
    for (; table_[i] != kEmpty; i = (i + 1) & mask_)
      if (table_[i] == key) return false;
    table_[i] = key;
    ++size_;
    return true;
  }
  /// True when erased (was present).
  bool erase(std::uint64_t key) {
    if (size_ == 0) return false;
    size_t i = slot(key);
    while (table_[i] != key) {
      if (table_[i] == kEmpty) return false;
      i = (i + 1) & mask_;
    }
    // Shift later members of the probe chain back so that no lookup stops early at the hole.
    size_t hole = i;
    for (size_t j = (i + 1) & mask_; table_[j] != kEmpty; j = (j + 1) & mask_) {
      const size_t home = slot(table_[j]);
      const bool movable = hole <= j ? (home <= hole || home > j) : (home <= hole && home > j);
      if (movable) {
        table_[hole] = table_[j];
        hole = j;
      }
    }
    table_[hole] = kEmpty;
    --size_;
    return true;
  }
  size_t size() const { return size_; }
  void clear() {
    std::fill(table_.begin(), table_.end(), kEmpty);
    size_ = 0;
  }
  template <typename F>
  void forEach(F&& f) const {
    for (std::uint64_t k : table_)
      if (k != kEmpty) f(k);
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::vector<std::uint64_t> table_;
  size_t size_ = 0;
  size_t mask_ = 0;

  size_t slot(std::uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_;
  }
  void grow() {
    std::vector<std::uint64_t> old;
    old.swap(table_);
    const size_t n = old.empty() ? 1024 : old.size() * 2;
    table_.assign(n, kEmpty);
    mask_ = n - 1;
    size_ = 0;
    for (std::uint64_t k : old)
      if (k != kEmpty) insert(k);
  }
};

/// Inflated occupancy: for every voxel, how many occupied voxels have their centre within the
/// inflation radius of its centre. A voxel with a non-zero count blocks the vehicle. Counts (rather than
/// flags) let a voxel that turns free be removed exactly. Where the map has bounds, a dense bit per voxel
/// of the bounds mirrors "count > 0", so the sphere check there is one bit test, and where the bounds
/// are small enough the counts are dense too (2 bytes per voxel), so a flip costs no hashing. Elsewhere
/// the counts are stored in 8³ bricks in a hash map, so memory follows the occupied surface.
class InflationCache {
 public:
  InflationCache(double resolution, double radius);
  /// Enables the dense mirror over keys [lo, hi] (inclusive) when it needs at most `max_bits`, and dense
  /// counts there when they need at most `max_counts` voxels.
  void enableDense(const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi, std::uint64_t max_bits,
                   std::uint64_t max_counts);
  void add(const octomap::OcTreeKey& k) { stamp(k, +1); }
  void remove(const octomap::OcTreeKey& k) { stamp(k, -1); }
  bool blocked(const octomap::OcTreeKey& k) const {
    if (!dense_.empty()) {
      const long i = denseIndex(k[0], k[1], k[2]);
      if (i >= 0) return (dense_[static_cast<size_t>(i) >> 6] >> (i & 63)) & 1u;
    }
    const auto it = bricks_.find(brickIndex(k[0], k[1], k[2]));
    return it != bricks_.end() && it->second[cellIndex(k[0], k[1], k[2])] != 0;
  }
  /// True when any voxel of the box of keys [lo, hi] (inclusive, each within 0…0xffff) blocks: the
  /// cube of isFree(), one bounds test and a few bit tests where it lies in the dense mirror.
  bool anyBlocked(const std::array<long, 3>& lo, const std::array<long, 3>& hi) const {
    if (!dense_.empty() && lo[0] >= lo_[0] && lo[1] >= lo_[1] && lo[2] >= lo_[2] &&
        hi[0] < lo_[0] + size_[0] && hi[1] < lo_[1] + size_[1] && hi[2] < lo_[2] + size_[2]) {
      for (long z = lo[2]; z <= hi[2]; ++z)
        for (long y = lo[1]; y <= hi[1]; ++y) {
          const long row = ((z - lo_[2]) * size_[1] + (y - lo_[1])) * size_[0] - lo_[0];
          for (long x = lo[0]; x <= hi[0]; ++x) {
            const auto i = static_cast<size_t>(row + x);
            if ((dense_[i >> 6] >> (i & 63)) & 1u) return true;
          }
        }
      return false;
    }
    for (long x = lo[0]; x <= hi[0]; ++x)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long z = lo[2]; z <= hi[2]; ++z)
          if (blocked(octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                         static_cast<octomap::key_type>(z))))
            return true;
    return false;
  }
  const std::vector<std::array<int, 3>>& offsets() const { return offsets_; }
  void clear() {
    bricks_.clear();
    std::fill(dense_.begin(), dense_.end(), 0);
    std::fill(counts_.begin(), counts_.end(), 0);
  }

 private:
  using Brick = std::array<std::uint16_t, 512>;
  std::vector<std::array<int, 3>> offsets_;  // z, y, x order: consecutive offsets mostly share a brick
  std::unordered_map<std::uint64_t, Brick> bricks_;
  std::vector<std::uint64_t> dense_;   // bit per voxel of [lo_, lo_ + size_), empty when disabled
  std::vector<std::uint16_t> counts_;  // count per voxel of [lo_, lo_ + size_) when dense, else empty
  std::vector<long> index_offsets_;    // offsets_ as steps of the dense index
  int reach_ = 0;                      // largest |offset| on any axis [voxels]
  std::array<int, 3> lo_{0, 0, 0}, size_{0, 0, 0};

  static std::uint64_t brickIndex(unsigned x, unsigned y, unsigned z) {
    return static_cast<std::uint64_t>(x >> 3) | (static_cast<std::uint64_t>(y >> 3) << 13) |
           (static_cast<std::uint64_t>(z >> 3) << 26);
  }
  static unsigned cellIndex(unsigned x, unsigned y, unsigned z) {
    return (x & 7) | ((y & 7) << 3) | ((z & 7) << 6);
  }
  long denseIndex(int x, int y, int z) const {
    x -= lo_[0], y -= lo_[1], z -= lo_[2];
    if (x < 0 || y < 0 || z < 0 || x >= size_[0] || y >= size_[1] || z >= size_[2]) return -1;
    return (static_cast<long>(z) * size_[1] + y) * size_[0] + x;
  }
  void stamp(const octomap::OcTreeKey& k, int delta);
};

}  // namespace glassnav
