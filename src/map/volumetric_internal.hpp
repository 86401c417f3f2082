#pragma once
// Internals of VolumetricMap shared by its implementation files: the per-frame key sets, the
// saturation flags and lazy octree of depth insertion, and VolumetricMap::Impl. The packed keys, the
// hash set and the inflation cache are in volumetric_cache.hpp.

#include "glassnav/map/volumetric_map.hpp"
#include "volumetric_cache.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace glassnav {

inline octomap::point3d toOcto(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}

/// Open-addressing set of packed keys that remembers its insertion order, so that clearing costs the
/// number of keys inserted, not the table size. Reused frame after frame.
class FlatKeySet {
 public:
  /// True when `key` was not in the set yet.
  bool insert(std::uint64_t key) {
    const size_t n = keys_.size();
    return indexOf(key) == n;
  }
  /// The position of `key` in keys(), inserting it at the end when it was not in the set yet.
  size_t indexOf(std::uint64_t key) {
    if ((keys_.size() + 1) * 2 > table_.size()) grow();
    size_t i = slot(key);
    while (table_[i] != kEmpty) {
      if (table_[i] == key) return index_[i];
      i = (i + 1) & mask_;
    }
    table_[i] = key;
    index_[i] = static_cast<std::uint32_t>(keys_.size());
    keys_.push_back(key);
    slots_.push_back(i);
    return keys_.size() - 1;
  }
  bool contains(std::uint64_t key) const {
    if (table_.empty()) return false;
    for (size_t i = slot(key); table_[i] != kEmpty; i = (i + 1) & mask_)
      if (table_[i] == key) return true;
    return false;
  }
  void clear() {
    if (keys_.size() * 16 < table_.size()) {
      for (size_t i : slots_) table_[i] = kEmpty;
    } else {
      std::fill(table_.begin(), table_.end(), kEmpty);
    }
    keys_.clear();
    slots_.clear();
  }
  const std::vector<std::uint64_t>& keys() const { return keys_; }
  size_t size() const { return keys_.size(); }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::vector<std::uint64_t> table_;
  std::vector<std::uint64_t> keys_;
  std::vector<size_t> slots_;  // where each of keys_ sits in table_
  std::vector<std::uint32_t> index_;  // per slot of table_: the key's position in keys_
  size_t mask_ = 0;

  size_t slot(std::uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_;
  }
  void grow() {
    const size_t n = table_.empty() ? 1024 : table_.size() * 2;
    table_.assign(n, kEmpty);
    index_.assign(n, 0);
    mask_ = n - 1;
    for (size_t j = 0; j < keys_.size(); ++j) {
      size_t i = slot(keys_[j]);
      while (table_[i] != kEmpty) i = (i + 1) & mask_;
      table_[i] = keys_[j];
      index_[i] = static_cast<std::uint32_t>(j);
      slots_[j] = i;
    }
  }
};

/// The set of voxels the rays of one depth frame pass, plus the frame's hit voxels: a bit per cell of a
/// cube of side 2·radius + 1 voxels centred on the sensor's voxel (every ray of a frame ends within
/// max_range, so inside it), and FlatKeySets for keys outside it. The rays of a frame cross the voxels
/// near the sensor thousands of times; setting a bit in a cube that fits the cache is what keeps that
/// cheap. Rows along x are padded to whole 64-bit words, so the set is read back a word at a time in
/// z, y, x order (forEachFree), not in the order the rays found the voxels: nothing downstream depends
/// on that order.
class LocalKeySet {
 public:
  /// Empties the set and centres its cube on `centre`; `radius` [voxels] is clamped to kMaxRadius.
  void reset(const octomap::OcTreeKey& centre, int radius) {
    radius = std::clamp(radius, 0, kMaxRadius);
    side_ = 2 * radius + 1;
    row_words_ = (side_ + 63) / 64;
    const size_t words = static_cast<size_t>(row_words_) * side_ * side_;
    cells_.assign(words, 0);
    hits_.assign(words, 0);
    for (int a = 0; a < 3; ++a) lo_[a] = static_cast<int>(centre[a]) - radius;
    far_keys_.clear();
    far_cells_.clear();
    far_hits_.clear();
  }
  /// Adds a voxel a ray passes.
  void insert(const octomap::OcTreeKey& k) {
    const long i = index(k);
    if (i >= 0) {
      setAt(i);
      return;
    }
    if (far_cells_.insert(packKey(k))) far_keys_.push_back(packKey(k));
  }
  /// Marks a voxel that a reading ends in.
  void markHit(std::uint64_t packed) {
    const long i = index(unpackKey(packed));
    if (i >= 0)
      set(hits_, i);
    else
      far_hits_.insert(packed);
  }

  /// Calls f(packed key) for every voxel passed that is not a hit voxel, each once.
  template <typename F>
  void forEachFree(F&& f) const {
    size_t w = 0;
    for (int z = 0; z < side_; ++z)
      for (int y = 0; y < side_; ++y)
        for (int x0 = 0; x0 < row_words_ * 64; x0 += 64, ++w) {
          std::uint64_t bits = cells_[w] & ~hits_[w];
          if (bits == 0) continue;
          const std::uint64_t yz =
              (static_cast<std::uint64_t>(lo_[1] + y) << 16) | (static_cast<std::uint64_t>(lo_[2] + z) << 32);
          for (; bits != 0; bits &= bits - 1)
            f(yz | static_cast<std::uint64_t>(lo_[0] + x0 + __builtin_ctzll(bits)));
        }
    for (std::uint64_t k : far_keys_)
      if (!far_hits_.contains(k)) f(k);
  }

  /// Cell index of `k` when it lies inside the cube at least `margin` voxels from its faces, else −1.
  long index(const octomap::OcTreeKey& k, int margin = 0) const {
    const unsigned x = static_cast<unsigned>(k[0] - lo_[0] - margin),
                   y = static_cast<unsigned>(k[1] - lo_[1] - margin),
                   z = static_cast<unsigned>(k[2] - lo_[2] - margin);
    const auto inner = static_cast<unsigned>(side_ - 2 * margin);
    if (side_ - 2 * margin <= 0 || x >= inner || y >= inner || z >= inner) return -1;
    const auto pitch = static_cast<size_t>(row_words_) * 64, side = static_cast<size_t>(side_);
    return static_cast<long>(((z + margin) * side + (y + margin)) * pitch + (x + margin));
  }
  /// Index steps of one voxel along x, y and z.
  std::array<long, 3> strides() const {
    const long pitch = static_cast<long>(row_words_) * 64;
    return {1L, pitch, pitch * side_};
  }
  /// insert() for a key whose index(k) is `i` >= 0.
  void setAt(long i) { set(cells_, i); }

  static constexpr int kMaxRadius = 100;  // 201 × 201 × 256 bits, 1.3 MB per bit set at most

 private:
  static void set(std::vector<std::uint64_t>& bits, long i) {
    bits[static_cast<size_t>(i) >> 6] |= std::uint64_t{1} << (i & 63);
  }

  std::vector<std::uint64_t> cells_, hits_;
  int side_ = 0, row_words_ = 0;
  std::array<int, 3> lo_{0, 0, 0};
  std::vector<std::uint64_t> far_keys_;  // far_cells_ in insertion order
  FlatKeySet far_cells_, far_hits_;
};

/// The voxels whose octree value sits at a clamping threshold (volumetric_depth.cpp): 2 bits per voxel
/// over the map's bounds when it has them (spatially coherent, unlike a hash table), hash sets for the
/// voxels outside.
class SaturationFlags {
 public:
  enum State : unsigned { None = 0, Free = 1, Occupied = 2 };
  /// Dense flags over keys [lo, hi] (inclusive) when they need at most `max_voxels`.
  void enableDense(const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi, std::uint64_t max_voxels) {
    std::uint64_t n = 1;
    for (int a = 0; a < 3; ++a) {
      lo_[a] = lo[a];
      size_[a] = static_cast<int>(hi[a]) - static_cast<int>(lo[a]) + 1;
      if (size_[a] <= 0) return;
      n *= static_cast<std::uint64_t>(size_[a]);
    }
    if (n > max_voxels) return;
    bits_.assign(static_cast<size_t>((n + 31) / 32), 0);
  }
  State get(std::uint64_t packed) const {
    const long i = index(packed);
    if (i >= 0) return static_cast<State>((bits_[static_cast<size_t>(i) >> 5] >> (2 * (i & 31))) & 3u);
    return free_.contains(packed) ? Free : occupied_.contains(packed) ? Occupied : None;
  }
  void set(std::uint64_t packed, State state) {
    const long i = index(packed);
    if (i >= 0) {
      std::uint64_t& word = bits_[static_cast<size_t>(i) >> 5];
      const unsigned shift = 2 * static_cast<unsigned>(i & 31);
      word = (word & ~(std::uint64_t{3} << shift)) | (std::uint64_t{state} << shift);
      return;
    }
    if (state == Free)
      free_.insert(packed);
    else
      free_.erase(packed);
    if (state == Occupied)
      occupied_.insert(packed);
    else
      occupied_.erase(packed);
  }

 private:
  long index(std::uint64_t packed) const {
    if (bits_.empty()) return -1;
    const int x = static_cast<int>(packed & 0xffff) - lo_[0],
              y = static_cast<int>((packed >> 16) & 0xffff) - lo_[1],
              z = static_cast<int>((packed >> 32) & 0xffff) - lo_[2];
    if (x < 0 || y < 0 || z < 0 || x >= size_[0] || y >= size_[1] || z >= size_[2]) return -1;
    return (static_cast<long>(z) * size_[1] + y) * size_[0] + x;
  }

  std::vector<std::uint64_t> bits_;  // 2 bits per voxel of [lo_, lo_ + size_), empty when disabled
  std::array<int, 3> lo_{0, 0, 0}, size_{0, 0, 0};
  FlatHashSet free_, occupied_;
};

/// The octree, with a lazy update for voxels not known to sit at a clamping threshold (volumetric_depth.cpp)
/// that skips OcTree::updateNode's early-abort search from the root. Where that search would have
/// returned early (a voxel at the threshold the flags did not know of), the update leaves the value at
/// the threshold and at most expands a pruned node, which settling the inner nodes prunes again: the
/// tree ends the same.
class DepthOcTree : public octomap::OcTree {
 public:
  using octomap::OcTree::OcTree;

  /// Ancestors kLevels above the leaves (8³ voxels each) met by earlier lazy updates, so that an update
  /// descends kLevels levels instead of the tree's 16. Valid only while every update is lazy: settling
  /// the inner nodes prunes and deletes nodes, so clear() before each frame's updates.
  struct Ancestors {
    static constexpr unsigned kLevels = 3;
    std::array<std::uint64_t, 256> prefix;
    std::array<octomap::OcTreeNode*, 256> node;
    Ancestors() { clear(); }
    void clear() { prefix.fill(~std::uint64_t{0}); }
  };

  /// OcTree::updateNode(key, occupied, lazy_eval = true) without its early-abort search; the same nodes
  /// are created or expanded on the way down.
  octomap::OcTreeNode* updateLeafLazily(const octomap::OcTreeKey& key, bool occupied, Ancestors& cache) {
    const float update = occupied ? prob_hit_log : prob_miss_log;
    const unsigned depth = tree_depth - Ancestors::kLevels;
    const std::uint64_t prefix =
        packKey(octomap::OcTreeKey(static_cast<octomap::key_type>(key[0] >> Ancestors::kLevels),
                                   static_cast<octomap::key_type>(key[1] >> Ancestors::kLevels),
                                   static_cast<octomap::key_type>(key[2] >> Ancestors::kLevels)));
    const auto slot = static_cast<size_t>((prefix * 0x9E3779B97F4A7C15ull) >> 56);
    // A cached ancestor has been descended through, so it has children: "just created" is false.
    if (cache.prefix[slot] == prefix)
      return updateNodeRecurs(cache.node[slot], false, key, depth, update, true);
    bool created = false;
    if (root == nullptr) {
      root = new octomap::OcTreeNode();
      ++tree_size;
      created = true;
    }
    // updateNodeRecurs' descent, stopped at `depth`.
    octomap::OcTreeNode* node = root;
    for (unsigned d = 0; d < depth; ++d) {
      const unsigned pos = octomap::computeChildIdx(key, static_cast<int>(tree_depth - 1 - d));
      bool child_created = false;
      if (!nodeChildExists(node, pos)) {
        if (!nodeHasChildren(node) && !created) {
          expandNode(node);
        } else {
          createNodeChild(node, pos);
          child_created = true;
        }
      }
      node = getNodeChild(node, pos);
      created = child_created;
    }
    cache.prefix[slot] = prefix;
    cache.node[slot] = node;
    return updateNodeRecurs(node, created, key, depth, update, true);
  }
};

struct VolumetricMap::Impl {
  explicit Impl(const VolumetricMapConfig& c);
  /// The sphere check of isFree() for one voxel (inline: the planner calls it per lattice point).
  bool keyFree(const octomap::OcTreeKey& k, bool unknown_is_free) const {
    return !cache.blocked(k) && (unknown_is_free || !unknownNear(k));
  }
  /// True when a voxel of the sphere round `k` is unknown (or outside the key range).
  bool unknownNear(const octomap::OcTreeKey& k) const;

  /// OcTree::coordToKeyChecked(point3d, key), inline and with the same arithmetic (it is called per reading).
  bool keyOf(const octomap::point3d& p, octomap::OcTreeKey& key) const {
    for (unsigned i = 0; i < 3; ++i) {
      const int scaled = static_cast<int>(std::floor(key_factor * static_cast<double>(p(i)))) + key_max;
      if (scaled < 0 || static_cast<unsigned>(scaled) >= 2u * static_cast<unsigned>(key_max)) return false;
      key[i] = static_cast<octomap::key_type>(scaled);
    }
    return true;
  }

  DepthOcTree tree;
  double key_factor;     // OcTree's resolution_factor, 1 / resolution [1/m]
  int key_max;           // OcTree's tree_max_val [-]
  FlatHashSet glass;     // the confirmed-glass layer
  FlatHashSet occupied;  // keys occupied in tree or glass: what the cache holds
  InflationCache cache;
  SaturationFlags saturation;  // voxels at a clamping threshold (volumetric_depth.cpp)
  long revision = 0;           // VolumetricMap::revision()
  // VolumetricMap::changedSince: the recorded keys, journal[i] at stamp journal_base + i, and the key box
  // of every kJournalChunk of them (lo x, y, z, hi x, y, z), so a query skips chunks far from its box.
  std::vector<std::uint64_t> journal;
  std::vector<std::array<octomap::key_type, 6>> journal_boxes;
  long journal_base = 0;
  void record(std::uint64_t packed) {
    // Bounded: the older half goes, and stamps before it answer "changed".
    if (journal.size() >= kJournalCapacity) {
      journal.erase(journal.begin(), journal.begin() + static_cast<long>(kJournalCapacity / 2));
      journal_boxes.erase(journal_boxes.begin(),
                          journal_boxes.begin() + static_cast<long>(kJournalCapacity / 2 / kJournalChunk));
      journal_base += static_cast<long>(kJournalCapacity / 2);
    }
    const octomap::OcTreeKey k = unpackKey(packed);
    if (journal.size() % kJournalChunk == 0) {
      journal_boxes.push_back({k[0], k[1], k[2], k[0], k[1], k[2]});
    } else {
      auto& b = journal_boxes.back();
      for (int a = 0; a < 3; ++a) b[a] = std::min(b[a], k[a]), b[a + 3] = std::max(b[a + 3], k[a]);
    }
    journal.push_back(packed);
  }
  static constexpr std::size_t kJournalChunk = 256;
  static constexpr std::size_t kJournalCapacity = std::size_t{1} << 18;  // 2 MiB
  // Per-insertion scratch, kept to avoid re-allocation.
  FlatKeySet hits, ends;
  std::uint64_t last_hit = ~std::uint64_t{0}, last_end = ~std::uint64_t{0};  // the last key put in each
  size_t last_hit_index = 0, last_end_index = 0;                              // its position in keys()
  // Per key of hits and ends (same positions): the sum of the readings' end points that fell in it and
  // their count. Each voxel's ray is cast to their mean (volumetric_depth.cpp).
  std::vector<Eigen::Vector3d> hit_sum, end_sum;
  std::vector<std::uint32_t> hit_count, end_count;
  void clearReadings() {
    hits.clear(), ends.clear();
    last_hit = last_end = ~std::uint64_t{0};
    hit_sum.clear(), end_sum.clear(), hit_count.clear(), end_count.clear();
  }
  LocalKeySet free_cells;
  std::vector<std::uint64_t> updated;  // Morton codes of the voxels updated in the frame
  DepthOcTree::Ancestors ancestors;    // of this frame's lazy updates

  /// Re-evaluates the combined occupancy of `k` after an update and keeps the cache in step; true
  /// when it flipped.
  bool refresh(std::uint64_t packed, bool tree_occupied);
  /// Rebuilds `occupied` and the cache from the tree and the glass layer.
  void rebuild();
};

}  // namespace glassnav
