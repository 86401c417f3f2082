// Depth and point-cloud integration of VolumetricMap with discretised rays: readings that end in the
// same voxel share one ray, cast from the sensor to the mean of their end points (rayEnd), and every
// voxel is updated at most once per frame (free first, then occupied, a voxel hit in this frame never
// also cleared). A voxel held occupied is cleared only by a frame that sees through all of it
// (conservative_clearing).
// Ray casting per voxel instead of per pixel is what makes a 640×480 frame cheap.
#include "glassnav/error.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "volumetric_internal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

namespace {

constexpr double kNoLimit = std::numeric_limits<double>::infinity();

// Adds a reading's end point to its voxel's sum. Neighbouring pixels mostly end in one voxel: a repeat
// of the last key needs no probe.
inline void accumulate(std::uint64_t key, const Eigen::Vector3d& point, FlatKeySet& set,
                       std::uint64_t& last, size_t& last_index, std::vector<Eigen::Vector3d>& sum,
                       std::vector<std::uint32_t>& count) {
  if (key != last) {
    last_index = set.indexOf(key);
    last = key;
    if (last_index == sum.size()) sum.emplace_back(Eigen::Vector3d::Zero()), count.push_back(0);
  }
  sum[last_index] += point;
  ++count[last_index];
}

// Sorts one reading (a world point observed from `origin` at ray length `range`) into hits or clipped
// ends, counting what it skips. `limit` bounds the space the reading may clear (DepthImageView::
// clear_limit; +inf: none) [m].
void classify(VolumetricMap::Impl& m, const VolumetricMapConfig& c, const Eigen::Vector3d& origin,
              const Eigen::Vector3d& point, double range, double limit, InsertStats& st) {
  if (range < c.min_range) {
    ++st.too_close;
    return;
  }
  octomap::OcTreeKey k;
  const bool bounded = range > limit;
  if (bounded) {
    ++st.bounded;
    ++st.used;
    // Its end is not marked either: a reading through glass that later rays could not clear (they are
    // bounded too) would leave its noise behind the glass as obstacles for good.
    if (limit < c.min_range) return;
  }
  const double reach = bounded ? std::min(limit, c.max_range) : c.max_range;
  if (range > reach) {
    const Eigen::Vector3d end = origin + (point - origin) * (reach / range);
    if (!m.keyOf(toOcto(end), k)) {
      if (!bounded) ++st.skipped_outside;
      return;
    }
    accumulate(packKey(k), end, m.ends, m.last_end, m.last_end_index, m.end_sum, m.end_count);
    if (!bounded) {
      ++st.beyond_range;
      ++st.used;
    }
    return;
  }
  if (!m.keyOf(toOcto(point), k)) {
    ++st.skipped_outside;
    return;
  }
  accumulate(packKey(k), point, m.hits, m.last_hit, m.last_hit_index, m.hit_sum, m.hit_count);
  ++st.used;
}

// The Amanatides–Woo state of a ray at its first voxel, as OcTree::computeRayKeys sets it up.
struct RayWalk {
  float length;  // |end − origin| [m]
  int step[3];
  double t_max[3], t_delta[3];
};

inline RayWalk startWalk(const octomap::OcTree& tree, const octomap::OcTreeKey& key_origin,
                         const octomap::point3d& origin, const octomap::point3d& end) {
  RayWalk w;
  octomap::point3d direction = end - origin;
  w.length = static_cast<float>(direction.norm());
  direction /= w.length;
  const double resolution = tree.getResolution();
  for (unsigned i = 0; i < 3; ++i) {
    w.step[i] = direction(i) > 0.0 ? 1 : direction(i) < 0.0 ? -1 : 0;
    if (w.step[i] != 0) {
      double border = tree.keyToCoord(key_origin[i]);
      border += static_cast<float>(w.step[i] * resolution * 0.5);
      w.t_max[i] = (border - origin(i)) / direction(i);
      w.t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      w.t_max[i] = w.t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  return w;
}

// OctoMap's choice of axis (the smallest t_max, ties to the later axis) without branches: the choice is
// data-dependent and would mispredict on every other step of an oblique ray.
inline unsigned nextAxis(const double (&t_max)[3]) {
  const bool first = t_max[0] < t_max[1];
  const unsigned d01 = first ? 0u : 1u;
  const double m01 = first ? t_max[0] : t_max[1];
  return m01 < t_max[2] ? d01 : 2u;
}

// The walk inside the cube of `cells`, from cell index i_origin to i_end: the cell index advances by a
// constant per axis, and t_max stays in registers (adding 0.0 leaves a value unchanged), which keeps the
// step-to-step dependency off the stack.
inline void walkIndexed(const RayWalk& w, unsigned dim, long i_origin, long i_end, LocalKeySet& cells) {
  const std::array<long, 3> strides = cells.strides();
  const long index_step[3] = {w.step[0] * strides[0], w.step[1] * strides[1], w.step[2] * strides[2]};
  double tx = w.t_max[0], ty = w.t_max[1], tz = w.t_max[2];
  const double dx = w.t_delta[0], dy = w.t_delta[1], dz = w.t_delta[2];
  const float length = w.length;
  long i = i_origin;
  for (;;) {
    i += index_step[dim];
    tx += dim == 0 ? dx : 0.0;
    ty += dim == 1 ? dy : 0.0;
    tz += dim == 2 ? dz : 0.0;
    if (i == i_end) return;
    const bool first = tx < ty;
    const double m01 = first ? tx : ty;
    const bool third = !(m01 < tz);
    dim = third ? 2u : (first ? 0u : 1u);
    if ((third ? tz : m01) > length) return;  // rounding missed key_end (OctoMap's dist_from_origin)
    cells.setAt(i);
  }
}

// The walk by keys, for rays that leave the cube of `cells`.
inline void walkKeys(RayWalk& w, unsigned dim, const octomap::OcTreeKey& key_origin,
                     const octomap::OcTreeKey& key_end, LocalKeySet& cells) {
  octomap::OcTreeKey current = key_origin;
  for (;;) {
    current[dim] = static_cast<octomap::key_type>(current[dim] + w.step[dim]);
    w.t_max[dim] += w.t_delta[dim];
    if (current == key_end) return;
    dim = nextAxis(w.t_max);
    if (w.t_max[dim] > w.length) return;
    cells.insert(current);
  }
}

// Inserts the voxels of OcTree::computeRayKeys(origin, end) into `cells`: the same Amanatides–Woo
// traversal with the same float and double arithmetic, so the same voxels. Inside the cube of `cells`
// (every ray of a frame) it steps a cell index along with the key.
void castRay(const VolumetricMap::Impl& m, const octomap::OcTreeKey& key_origin,
             const octomap::point3d& origin, const octomap::point3d& end, LocalKeySet& cells) {
  const octomap::OcTree& tree = m.tree;
  octomap::OcTreeKey key_end;
  if (!m.keyOf(end, key_end) || key_origin == key_end) return;
  // One voxel of margin: a traversal stays within a voxel of the box spanned by its two ends.
  const long i_origin = cells.index(key_origin, 1), i_end = cells.index(key_end, 1);
  const bool indexed = i_origin >= 0 && i_end >= 0;
  if (indexed)
    cells.setAt(i_origin);
  else
    cells.insert(key_origin);
  RayWalk w = startWalk(tree, key_origin, origin, end);
  const unsigned dim = nextAxis(w.t_max);
  if (indexed)
    walkIndexed(w, dim, i_origin, i_end, cells);
  else
    walkKeys(w, dim, key_origin, key_end, cells);
}

// Morton order with the tree's top level most significant: sorted keys are grouped by subtree at every
// depth.
std::uint64_t mortonCode(std::uint64_t packed) {
  const auto spread = [](std::uint64_t v) {  // 16 bits → every third of 48
    v &= 0xffff;
    v = (v | (v << 16)) & 0x0000ff0000ffULL;
    v = (v | (v << 8)) & 0x00f00f00f00fULL;
    v = (v | (v << 4)) & 0x0c30c30c30c3ULL;
    v = (v | (v << 2)) & 0x249249249249ULL;
    return v;
  };
  return spread(packed) | (spread(packed >> 16) << 1) | (spread(packed >> 32) << 2);
}

// After lazy updates the inner nodes above the updated voxels are stale. This settles each of them the
// way OcTree::updateNode does after every single update on its way back up (prune the node when its
// eight children are equal leaves, else give it the maximum of its children), but once per inner node
// instead of once per voxel and level. `codes` are the sorted Morton codes of the updated voxels.
void settleInnerNodes(octomap::OcTree& tree, octomap::OcTreeNode* node, unsigned depth,
                      const std::uint64_t* begin, const std::uint64_t* end) {
  const unsigned tree_depth = tree.getTreeDepth();
  if (depth >= tree_depth || !tree.nodeHasChildren(node)) return;
  const unsigned shift = 3 * (tree_depth - 1 - depth);
  for (const std::uint64_t* group = begin; group != end;) {
    const auto child = static_cast<unsigned>((*group >> shift) & 7);
    const std::uint64_t* next = group;
    while (next != end && ((*next >> shift) & 7) == child) ++next;
    if (tree.nodeChildExists(node, child))
      settleInnerNodes(tree, tree.getNodeChild(node, child), depth + 1, group, next);
    group = next;
  }
  if (!tree.pruneNode(node)) node->updateOccupancyChildren();
}

// Whether a depth frame sees through a voxel: the voxel lies in front of the camera and inside the
// image, at least one reading used crosses it, and every reading whose pixel ray crosses it ends no
// nearer than half a voxel before that ray leaves it. A reading that ends inside the voxel makes it a
// hit voxel, never cleared in the same frame, so what this refuses is a pixel ray that a nearer surface
// stops before the voxel, or a clear limit in its near half (the voxel is not in view along it). The
// voxels a frame's discretised rays pass include voxels they only graze (a ray to a far voxel's centre
// crosses the corner of a voxel that a surface fills in part, where the pixel rays through that voxel end
// on the surface); a voxel the map holds occupied is cleared only when this holds, so a surface seen at a
// grazing angle is not carved away from the side. Every other voxel a ray passes is cleared as OctoMap
// does.
struct SeeThrough {
  const DepthImageView& depth;
  const PinholeIntrinsics& k;
  Eigen::Matrix3d R_world_camera;
  Eigen::Vector3d origin;
  const VolumetricMapConfig& c;
  long stride;       // row stride of the depth image [elements]
  double inv_scale;  // [m/unit]

  bool operator()(const octomap::OcTree& tree, std::uint64_t packed) const {
    const octomap::point3d w = tree.keyToCoord(unpackKey(packed));
    const double half = 0.5 * tree.getResolution();
    // The voxel's box relative to the camera centre.
    const Eigen::Vector3d lo =
        Eigen::Vector3d(w.x(), w.y(), w.z()) - origin - Eigen::Vector3d::Constant(half);
    const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(2 * half);
    const Eigen::Matrix3d R_camera_world = R_world_camera.transpose();
    double u_lo = kNoLimit, u_hi = -kNoLimit, v_lo = kNoLimit, v_hi = -kNoLimit;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                                   (i & 4) ? hi.z() : lo.z());
      const Eigen::Vector3d p = R_camera_world * corner;
      if (!(p.z() > c.min_range)) return false;  // reaches behind the camera or inside the unread range
      const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
      u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u), v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
    }
    if (u_lo < 0 || v_lo < 0 || u_hi > depth.width - 1 || v_hi > depth.height - 1) return false;
    const int step = c.pixel_stride;
    const int u0 = static_cast<int>(std::ceil(u_lo / step)) * step;
    const int v0 = static_cast<int>(std::ceil(v_lo / step)) * step;
    int crossing = 0;
    for (int v = v0; v <= v_hi; v += step) {
      const double ry = (v - k.cy) / k.fy;
      for (int u = u0; u <= u_hi; u += step) {
        const double rx = (u - k.cx) / k.fx;
        // The pixel ray (unit camera depth per step) against the voxel's box: where it leaves it.
        const Eigen::Vector3d d = R_world_camera * Eigen::Vector3d(rx, ry, 1.0);
        double t_in = 0, t_out = kNoLimit;
        for (int a = 0; a < 3; ++a) {
          if (d[a] == 0) {
            if (lo[a] > 0 || hi[a] < 0) t_out = -1;
            continue;
          }
          const double t0 = lo[a] / d[a], t1 = hi[a] / d[a];
          t_in = std::max(t_in, std::min(t0, t1)), t_out = std::min(t_out, std::max(t0, t1));
        }
        if (!(t_out > t_in)) continue;  // this pixel's ray misses the voxel
        ++crossing;
        const long i = static_cast<long>(v) * stride + u;
        const double z = depth.data16 ? depth.data16[i] * inv_scale : static_cast<double>(depth.data32f[i]);
        if (!(std::isfinite(z) && z > 0)) return false;  // nothing read along it: not seen through
        const double per_z = d.norm();                    // range per metre of depth
        if (z * per_z < c.min_range) return false;
        double reach = std::min(z * per_z, c.max_range);
        if (depth.clear_limit) {
          const double limit = depth.clear_limit[static_cast<long>(v) * depth.width + u];
          if (!std::isnan(limit)) reach = std::min(reach, limit);
        }
        if (reach < (t_out * per_z) - half) return false;
      }
    }
    return crossing > 0;
  }
};

// Where a voxel's one ray ends: the mean of the end points of the readings in it, not the voxel's
// centre. Every reading's ray from the sensor is observed space, so a ray to a convex combination of their
// ends stays inside what they saw: on the near side of any plane none of them crosses, such as a pane
// that depth cannot see, met at a grazing angle next to its frame. A ray to the centre of a frame post's
// voxel can run behind the pane over its last voxels and clear them. The end moves a thousandth of the
// way to the centre (under 0.1 mm): readings on a voxel's face, as a synthetic wall on the grid gives,
// would end the ray on the boundary, and the walk's rounding would then leave the voxel before it out.
// (Rounding can still put the end on the next voxel's side: then the centre.)
octomap::point3d rayEnd(const VolumetricMap::Impl& m, std::uint64_t packed, const Eigen::Vector3d& sum,
                        std::uint32_t count) {
  const octomap::point3d centre = m.tree.keyToCoord(unpackKey(packed));
  const Eigen::Vector3d mean = sum / static_cast<double>(count);
  const octomap::point3d end =
      toOcto(mean + 1e-3 * (Eigen::Vector3d(centre.x(), centre.y(), centre.z()) - mean));
  octomap::OcTreeKey k;
  if (m.keyOf(end, k) && packKey(k) == packed) return end;
  return centre;
}

// The octree's own occupancy of a voxel in Impl::occupied (which also holds the confirmed-glass layer).
bool treeOccupied(const VolumetricMap::Impl& m, std::uint64_t packed) {
  if (!m.glass.contains(packed)) return true;
  const octomap::OcTreeNode* node = m.tree.search(unpackKey(packed));
  return node != nullptr && m.tree.isNodeOccupied(node);
}

void integrate(VolumetricMap::Impl& m, const VolumetricMapConfig& c, const Eigen::Vector3d& origin,
               InsertStats& st, const SeeThrough* see_through = nullptr) {
  const octomap::point3d o = toOcto(origin);
  octomap::OcTreeKey key_origin;
  if (!m.tree.coordToKeyChecked(o, key_origin)) return;  // checked by the callers already
  m.free_cells.reset(key_origin, static_cast<int>(std::ceil(c.max_range / m.tree.getResolution())) + 2);
  for (std::uint64_t h : m.hits.keys()) m.free_cells.markHit(h);
  const std::vector<std::uint64_t>& hit_keys = m.hits.keys();
  for (size_t j = 0; j < hit_keys.size(); ++j)
    castRay(m, key_origin, o, rayEnd(m, hit_keys[j], m.hit_sum[j], m.hit_count[j]), m.free_cells);
  const std::vector<std::uint64_t>& end_keys = m.ends.keys();
  for (size_t j = 0; j < end_keys.size(); ++j) {
    castRay(m, key_origin, o, rayEnd(m, end_keys[j], m.end_sum[j], m.end_count[j]), m.free_cells);
    m.free_cells.insert(unpackKey(end_keys[j]));  // a clipped ray passes through its last voxel
  }
  // A voxel already at a clamping threshold does not change when updated toward it (OctoMap returns
  // early after a search from the root): `saturation` remembers those voxels,
  // so most of the voxels a moving camera sees again cost one hash probe. The tree is exactly the same.
  // The voxels are updated lazily (leaves only) and their inner nodes settled once at the end.
  const float clamp_min = m.tree.getClampingThresMinLog(), clamp_max = m.tree.getClampingThresMaxLog();
  m.updated.clear();
  m.ancestors.clear();
  m.free_cells.forEachFree([&](std::uint64_t f) {
    const SaturationFlags::State was = m.saturation.get(f);
    if (was == SaturationFlags::Free) {
      ++st.free_voxels;
      return;
    }
    if (see_through && m.occupied.contains(f) && treeOccupied(m, f) && !(*see_through)(m.tree, f)) {
      ++st.kept_occupied;
      return;
    }
    ++st.free_voxels;
    const octomap::OcTreeNode* node = m.tree.updateLeafLazily(unpackKey(f), false, m.ancestors);
    m.updated.push_back(mortonCode(f));
    const bool saturated = node != nullptr && node->getLogOdds() <= clamp_min;
    if (saturated || was != SaturationFlags::None)
      m.saturation.set(f, saturated ? SaturationFlags::Free : SaturationFlags::None);
    if (m.refresh(f, node != nullptr && m.tree.isNodeOccupied(node))) ++st.changed_voxels;
  });
  for (std::uint64_t h : m.hits.keys()) {
    ++st.hit_voxels;
    const SaturationFlags::State was = m.saturation.get(h);
    if (was == SaturationFlags::Occupied) continue;
    const octomap::OcTreeNode* node = m.tree.updateLeafLazily(unpackKey(h), true, m.ancestors);
    m.updated.push_back(mortonCode(h));
    const bool saturated = node != nullptr && node->getLogOdds() >= clamp_max;
    if (saturated || was != SaturationFlags::None)
      m.saturation.set(h, saturated ? SaturationFlags::Occupied : SaturationFlags::None);
    if (m.refresh(h, node != nullptr && m.tree.isNodeOccupied(node))) ++st.changed_voxels;
  }
  if (st.changed_voxels > 0) ++m.revision;
  if (m.updated.empty() || m.tree.getRoot() == nullptr) return;
  std::sort(m.updated.begin(), m.updated.end());
  settleInnerNodes(m.tree, m.tree.getRoot(), 0, m.updated.data(), m.updated.data() + m.updated.size());
}

void checkOrigin(const octomap::OcTree& tree, const Eigen::Vector3d& origin, const char* who) {
  octomap::OcTreeKey k;
  if (!origin.allFinite() || !tree.coordToKeyChecked(toOcto(origin), k))
    fail(who, ": sensor origin (", origin.transpose(), ") is not finite or outside the map's key range");
}

}  // namespace

DepthImageView DepthImageView::fromU16(const std::uint16_t* data, int width, int height, double depth_scale) {
  DepthImageView v;
  v.data16 = data;
  v.width = width;
  v.height = height;
  v.depth_scale = depth_scale;
  return v;
}

DepthImageView DepthImageView::fromFloat(const float* data, int width, int height) {
  DepthImageView v;
  v.data32f = data;
  v.width = width;
  v.height = height;
  return v;
}

InsertStats VolumetricMap::insertDepth(const DepthImageView& depth, const PinholeIntrinsics& intrinsics,
                                       const Eigen::Isometry3d& T_world_camera) {
  intrinsics.validate();
  if ((depth.data16 == nullptr) == (depth.data32f == nullptr))
    fail("VolumetricMap::insertDepth: exactly one of data16 and data32f must be set");
  if (depth.width != intrinsics.width || depth.height != intrinsics.height)
    fail("VolumetricMap::insertDepth: depth image is ", depth.width, "x", depth.height,
         " px but the intrinsics are ", intrinsics.width, "x", intrinsics.height, " px");
  const long stride = depth.row_stride == 0 ? depth.width : depth.row_stride;
  if (stride < depth.width)
    fail("VolumetricMap::insertDepth: row_stride ", stride, " is below the width ", depth.width);
  if (depth.data16 && !(std::isfinite(depth.depth_scale) && depth.depth_scale > 0))
    fail("VolumetricMap::insertDepth: depth_scale must be finite and > 0 units/m (got ", depth.depth_scale,
         ")");
  if (!T_world_camera.matrix().allFinite()) fail("VolumetricMap::insertDepth: T_world_camera is not finite");
  const Eigen::Vector3d origin = T_world_camera.translation();
  checkOrigin(impl_->tree, origin, "VolumetricMap::insertDepth");

  InsertStats st;
  Impl& m = *impl_;
  m.clearReadings();
  const Eigen::Matrix3d r = T_world_camera.linear();
  const int step = config_.pixel_stride;
  const double inv_scale = depth.data16 ? 1.0 / depth.depth_scale : 1.0;
  for (int v = 0; v < depth.height; v += step) {
    const double ry = (v - intrinsics.cy) / intrinsics.fy;
    for (int u = 0; u < depth.width; u += step) {
      ++st.pixels_visited;
      const long i = static_cast<long>(v) * stride + u;
      const double z = depth.data16 ? depth.data16[i] * inv_scale : static_cast<double>(depth.data32f[i]);
      if (!(std::isfinite(z) && z > 0)) {
        ++st.invalid;
        continue;
      }
      const Eigen::Vector3d p_cam((u - intrinsics.cx) / intrinsics.fx * z, ry * z, z);
      const double limit =
          depth.clear_limit ? static_cast<double>(depth.clear_limit[static_cast<long>(v) * depth.width + u])
                            : kNoLimit;
      classify(m, config_, origin, r * p_cam + origin, p_cam.norm(), std::isnan(limit) ? kNoLimit : limit, st);
    }
  }
  if (config_.conservative_clearing) {
    const SeeThrough see{depth, intrinsics, r, origin, config_, stride, inv_scale};
    integrate(m, config_, origin, st, &see);
  } else {
    integrate(m, config_, origin, st);
  }
  return st;
}

InsertStats VolumetricMap::insertDepth(const std::vector<std::uint16_t>& depth, double depth_scale,
                                       const PinholeIntrinsics& intrinsics,
                                       const Eigen::Isometry3d& T_world_camera) {
  const size_t expected =
      static_cast<size_t>(intrinsics.width) * static_cast<size_t>(std::max(0, intrinsics.height));
  if (depth.size() != expected)
    fail("VolumetricMap::insertDepth: depth vector has ", depth.size(), " values, the intrinsics need ",
         intrinsics.width, "x", intrinsics.height, " = ", expected);
  return insertDepth(DepthImageView::fromU16(depth.data(), intrinsics.width, intrinsics.height, depth_scale),
                     intrinsics, T_world_camera);
}

InsertStats VolumetricMap::insertPointCloud(const std::vector<Eigen::Vector3d>& points,
                                            const Eigen::Vector3d& sensor_origin) {
  checkOrigin(impl_->tree, sensor_origin, "VolumetricMap::insertPointCloud");
  InsertStats st;
  Impl& m = *impl_;
  m.clearReadings();
  for (const auto& p : points) {
    ++st.pixels_visited;
    if (!p.allFinite()) {
      ++st.invalid;
      continue;
    }
    classify(m, config_, sensor_origin, p, (p - sensor_origin).norm(), kNoLimit, st);
  }
  integrate(m, config_, sensor_origin, st);
  return st;
}

}  // namespace glassnav
