#pragma once
// Packed integer keys of map voxels and the voxel sphere walk, shared by the committed-safe rule's files
// (committed_safety*.cpp) and the navigator's.

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace glassnav::navigation_detail {

inline constexpr long kVoxelKeyBias = 1L << 20;

/// Voxel indices (each within ±2^20) packed into one key.
inline std::uint64_t pack(long x, long y, long z) {
  return (static_cast<std::uint64_t>(x + kVoxelKeyBias) << 42) |
         (static_cast<std::uint64_t>(y + kVoxelKeyBias) << 21) | static_cast<std::uint64_t>(z + kVoxelKeyBias);
}

/// The packed key of the voxel (of size `res` [m]) that holds `p`.
inline std::uint64_t keyOf(const Eigen::Vector3d& p, double res) {
  return pack(static_cast<long>(std::floor(p.x() / res)), static_cast<long>(std::floor(p.y() / res)),
              static_cast<long>(std::floor(p.z() / res)));
}

/// The centre of a packed key's voxel [m].
inline Eigen::Vector3d centreOf(std::uint64_t key, double res) {
  constexpr std::uint64_t kMask = (1UL << 21) - 1;
  const long x = static_cast<long>(key >> 42) - kVoxelKeyBias;
  const long y = static_cast<long>((key >> 21) & kMask) - kVoxelKeyBias;
  const long z = static_cast<long>(key & kMask) - kVoxelKeyBias;
  return {(x + 0.5) * res, (y + 0.5) * res, (z + 0.5) * res};
}

/// Visits the indices of every voxel (of size `res` [m]) whose centre lies within `reach` [m] of `p`
/// itself (not of its voxel's centre), until `visit(x, y, z)` returns false.
template <typename F>
void forVoxelSphere(const Eigen::Vector3d& p, double reach, double res, F&& visit) {
  const double r2 = reach * reach + 1e-12;
  long lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<long>(std::floor((p[a] - reach) / res - 0.5)) + 1;
    hi[a] = static_cast<long>(std::floor((p[a] + reach) / res - 0.5));
  }
  for (long x = lo[0]; x <= hi[0]; ++x) {
    const double dx = (x + 0.5) * res - p.x();
    for (long y = lo[1]; y <= hi[1]; ++y) {
      const double dy = (y + 0.5) * res - p.y();
      for (long z = lo[2]; z <= hi[2]; ++z) {
        const double dz = (z + 0.5) * res - p.z();
        if (dx * dx + dy * dy + dz * dz <= r2 && !visit(x, y, z)) return;
      }
    }
  }
}

}  // namespace glassnav::navigation_detail
