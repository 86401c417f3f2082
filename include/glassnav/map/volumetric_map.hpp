#pragma once
/// @file
/// The volumetric map of subsec:navigation: an OctoMap occupancy octree built from depth frames, plus a
/// confirmed-glass layer that depth never clears (glass is transparent to depth, so the next frame's
/// rays would otherwise carve a confirmed pane out of the octree and the vehicle would fly back into
/// it). It is the planner's CollisionChecker: the vehicle is a sphere, checked against an inflated
/// occupancy cache that is kept up to date as voxels change state (see docs/PLANNING.md).

#include "glassnav/geometry/camera.hpp"
#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/geometry/collision_checker.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace glassnav {

/// Parameters of the volumetric map.
struct VolumetricMapConfig {
  double resolution = 0.1;           ///< voxel edge length [m]
  double collision_radius = 0.25;    ///< radius of the vehicle's safety sphere [m]
  bool unknown_is_free = true;       ///< optimistic planning: unknown space counts as free [-]
  double max_range = 5.0;            ///< rays longer than this only clear space up to it [m]
  double min_range = 0.1;            ///< closer depth readings are ignored (and counted) [m]
  int pixel_stride = 1;              ///< every n-th pixel in u and v is used [-]
  double prob_hit = 0.7;             ///< OctoMap hit probability [-]
  double prob_miss = 0.4;            ///< OctoMap miss probability [-]
  double clamp_min = 0.12;           ///< OctoMap lower clamping probability [-]
  double clamp_max = 0.97;           ///< OctoMap upper clamping probability [-]
  double occupancy_threshold = 0.5;  ///< occupied above this probability [-]
  /// insertDepth clears a voxel it holds occupied only where the frame sees through it (every pixel ray
  /// that crosses it reads on to within half a voxel of where it leaves it), not where a discretised ray
  /// grazes one of its corners: a surface that fills part of a voxel keeps it occupied. false: OctoMap's
  /// rule (any ray through the voxel clears it). insertPointCloud always uses OctoMap's rule (no image) [-].
  bool conservative_clearing = true;
  AxisAlignedBox bounds;  ///< scene bounds for planning; outside is not free (default unbounded) [m]

  /// Throws glassnav::Error naming the field and value that is out of range.
  void validate() const;
};

/// State of the voxel that contains a point.
enum class VoxelState { Unknown, Free, Occupied };

const char* toString(VoxelState state);

/// A depth image in memory, row-major: either 16-bit with `depth_scale` units per metre, or 32-bit
/// float metres. 0 (and, for float, NaN or ±∞) is invalid.
struct DepthImageView {
  const std::uint16_t* data16 = nullptr;  ///< 16-bit depth, or nullptr
  const float* data32f = nullptr;         ///< float depth in metres, or nullptr
  int width = 0;                          ///< [px]
  int height = 0;                         ///< [px]
  long row_stride = 0;                    ///< elements per row; 0: width
  /// 16-bit units per metre (1000 RealSense, 5000 TUM); no default: a 16-bit view must say (fromU16),
  /// insertDepth rejects 0 [units/m].
  double depth_scale = 0.0;
  /// Optional, width·height values row-major (no row stride): the range along each pixel's ray beyond
  /// which its reading clears no space, e.g. where the ray meets glass (depth seen through a pane shows
  /// what lies behind it, not that the way there is open). A reading beyond its bound clears up to the
  /// bound and marks nothing occupied (its end is behind the glass too); NaN or +∞: no bound; nullptr:
  /// none [m].
  const float* clear_limit = nullptr;

  static DepthImageView fromU16(const std::uint16_t* data, int width, int height, double depth_scale);
  static DepthImageView fromFloat(const float* data, int width, int height);
};

/// What one insertion did. Every pixel is accounted for: used + invalid + too_close + skipped_outside
/// + (pixels not visited because of the stride) = width·height.
struct InsertStats {
  long pixels_visited = 0;   ///< pixels read (after the stride) [-]
  long used = 0;             ///< readings that became rays [-]
  long invalid = 0;          ///< zero, NaN or infinite readings [-]
  long too_close = 0;        ///< readings below min_range [-]
  long beyond_range = 0;     ///< rays clipped at max_range (clear space only), included in `used` [-]
  /// Readings beyond their DepthImageView::clear_limit, included in `used`: they cleared space up to the
  /// bound only (nothing when it is below min_range) and marked nothing occupied [-].
  long bounded = 0;
  long skipped_outside = 0;  ///< endpoints outside the octree's key range [-]
  long hit_voxels = 0;       ///< distinct voxels updated as occupied [-]
  long free_voxels = 0;      ///< distinct voxels updated as free [-]
  long changed_voxels = 0;   ///< voxels whose (depth or glass) occupancy flipped [-]
  /// Occupied voxels rays passed but the frame did not see through (conservative_clearing): left as
  /// they were, not counted in free_voxels [-].
  long kept_occupied = 0;
};

/// OctoMap occupancy + confirmed-glass layer + inflated collision cache.
class VolumetricMap : public CollisionChecker {
 public:
  explicit VolumetricMap(VolumetricMapConfig config = {});
  ~VolumetricMap() override;
  VolumetricMap(VolumetricMap&&) noexcept;
  VolumetricMap& operator=(VolumetricMap&&) noexcept;

  /// Integrates a depth frame taken at `T_world_camera` (camera optical frame). Rays are discretised:
  /// readings that end in the same voxel share one ray, cast from the camera centre to that voxel's
  /// centre. Throws glassnav::Error when the image size differs from the intrinsics or the pose is not
  /// finite.
  InsertStats insertDepth(const DepthImageView& depth, const PinholeIntrinsics& intrinsics,
                          const Eigen::Isometry3d& T_world_camera);
  /// The same for a 16-bit image held in a vector (row-major, width·height values).
  InsertStats insertDepth(const std::vector<std::uint16_t>& depth, double depth_scale,
                          const PinholeIntrinsics& intrinsics, const Eigen::Isometry3d& T_world_camera);
  /// Integrates world points observed from `sensor_origin` [m] (max_range applies; min_range too).
  InsertStats insertPointCloud(const std::vector<Eigen::Vector3d>& points,
                               const Eigen::Vector3d& sensor_origin);

  /// Adds a confirmed surface to the glass layer: its polygon sampled at half the resolution plus its
  /// cloud C_i. Returns the number of voxels new to the layer; points outside the key range are counted
  /// in `skipped` when given.
  long insertConfirmedGlass(const GlassSurface& surface, long* skipped = nullptr);
  /// Glass fills its frame: marches outward in the surface's plane from every edge of its polygon and
  /// adds the points passed to the glass layer wherever the march meets an occupied voxel that is not
  /// glass (the frame) within `reach` [m]; rays that meet none add nothing, so glass never spreads into
  /// open space. Returns the voxels new to the layer (0 for reach 0 or a degenerate polygon).
  long extendGlassToFrame(const GlassSurface& surface, double reach);
  /// Glass seen in part reaches its frame: `surface`'s polygon (in its frame) grown to the convex hull of
  /// itself and the in-plane points where the march of extendGlassToFrame meets the frame within `reach`
  /// [m]. Writes nothing: the safety check uses it for potential surfaces, whose glass is not confirmed.
  /// Returns the polygon unchanged for reach 0, a degenerate polygon, or no frame met.
  Polygon2 framedPolygon(const GlassSurface& surface, double reach) const;
  /// Adds world points to the glass layer; returns the voxels new to it.
  long insertGlassPoints(const std::vector<Eigen::Vector3d>& points, long* skipped = nullptr);

  /// Occupied when the octree or the glass layer says so; Free when the octree knows it free; else Unknown.
  VoxelState state(const Eigen::Vector3d& p) const;
  /// True when the voxel of `p` is in the glass layer.
  bool isGlass(const Eigen::Vector3d& p) const;
  /// Distance from `p` to the nearest centre of an occupied voxel (octree or glass layer) within
  /// `radius` of it, +∞ when there is none (or `p` is not finite) [m]. A point farther than
  /// res·√3/2 from every occupied centre lies outside every occupied voxel.
  double nearestOccupied(const Eigen::Vector3d& p, double radius) const;
  /// Sphere check: false when an occupied (or glass) voxel centre lies within collision_radius + res/2
  /// of the centre of p's voxel, when p is outside `bounds`, or (unknown_is_free = false) when a voxel
  /// of that sphere is unknown. A point within 10 µm of a voxel face must pass for the voxels on both
  /// sides (planner lattice points lie on faces; a trajectory through them lands either side).
  bool isFree(const Eigen::Vector3d& p) const override;
  /// Exact for this map: visits every voxel that isFree() would look at for a point of the segment, so a
  /// chord found free is free at every point. `step` [m] is not used (no sampling: any valid step gives
  /// the same answer); it is checked finite and > 0 as CollisionChecker::isSegmentFree requires of every
  /// checker (glassnav::Error naming the value).
  bool isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) const override;
  AxisAlignedBox bounds() const override { return config_.bounds; }

  /// Writes an OctoMap binary (.bt) file with the glass layer merged in as occupied voxels, so any
  /// OctoMap tool sees both. Throws glassnav::Error when the file cannot be written.
  void save(const std::string& path) const;
  /// Reads a .bt file; the map takes the file's resolution (the rest of `config` applies). The glass
  /// layer is not stored separately in .bt, so it comes back as ordinary occupied voxels.
  static VolumetricMap load(const std::string& path, VolumetricMapConfig config = {});

  /// Grows by at least one with every call that changed what isFree() can answer: an insertion whose
  /// InsertStats::changed_voxels > 0, glass-layer voxels added (insertGlassPoints, insertConfirmedGlass,
  /// extendGlassToFrame), a load. Free/unknown changes alone (no occupancy flip) do not count. Users
  /// that cache checks against the map (the Navigator, also over a map the caller writes into) compare
  /// revisions instead of tracking every writer [-].
  long revision() const;
  /// A position in the map's change journal [-]: every voxel whose combined occupancy or glass-layer
  /// membership changed, and every glass-layer voxel the octree updated, is recorded after it.
  long changeStamp() const;
  /// False only when no voxel whose centre lies in `box` (world) [m] was recorded after `stamp`
  /// (changeStamp()); true as well when the journal no longer reaches back that far, or `stamp` is not
  /// this map's. Lets a cache of a computation over a region (framedPolygon) outlive revisions that
  /// changed the map elsewhere.
  bool changedSince(long stamp, const Eigen::AlignedBox3d& box) const;
  /// The depth octree (without the glass layer).
  const octomap::OcTree& octree() const;
  /// Voxels that are occupied in the octree or the glass layer, at full resolution [-].
  size_t occupiedVoxelCount() const;
  size_t glassVoxelCount() const;
  /// Centres of the glass-layer voxels [m].
  std::vector<Eigen::Vector3d> glassVoxels() const;
  const VolumetricMapConfig& config() const { return config_; }

  struct Impl;  ///< defined in src/map; public so that the implementation files share it

 private:
  VolumetricMapConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glassnav
