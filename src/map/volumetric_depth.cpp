// Depth and point-cloud integration of VolumetricMap with discretised rays: readings that end in the
// same voxel share one ray, cast from the sensor to that voxel's centre, and every voxel is updated at
// most once per frame (free first, then occupied, a voxel hit in this frame never also cleared).
// Ray casting per voxel instead of per pixel is what makes a 640×480 frame cheap.
#include "glassnav/error.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "volumetric_internal.hpp"

#include <cmath>

namespace glassnav {

namespace {

octomap::point3d toOcto(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}

// Sorts one reading (a world point observed from `origin` at ray length `range`) into hits or clipped
// ends, counting what it skips.
void classify(VolumetricMap::Impl& m, const VolumetricMapConfig& c, const Eigen::Vector3d& origin,
              const Eigen::Vector3d& point, double range, InsertStats& st) {
  if (range < c.min_range) {
    ++st.too_close;
    return;
  }
  octomap::OcTreeKey k;
  if (range > c.max_range) {
    const Eigen::Vector3d end = origin + (point - origin) * (c.max_range / range);
    if (!m.tree.coordToKeyChecked(toOcto(end), k)) {
      ++st.skipped_outside;
      return;
    }
    m.ends.insert(packKey(k));
    ++st.beyond_range;
    ++st.used;
    return;
  }
  if (!m.tree.coordToKeyChecked(toOcto(point), k)) {
    ++st.skipped_outside;
    return;
  }
  m.hits.insert(packKey(k));
  ++st.used;
}

void integrate(VolumetricMap::Impl& m, const Eigen::Vector3d& origin, InsertStats& st) {
  m.free_cells.clear();
  const octomap::point3d o = toOcto(origin);
  auto castTo = [&](std::uint64_t packed) {
    if (!m.tree.computeRayKeys(o, m.tree.keyToCoord(unpackKey(packed)), m.ray)) return;
    for (const auto& k : m.ray) m.free_cells.insert(packKey(k));
  };
  for (std::uint64_t h : m.hits.keys()) castTo(h);
  for (std::uint64_t e : m.ends.keys()) {
    castTo(e);
    m.free_cells.insert(e);  // a clipped ray passes through its last voxel
  }
  for (std::uint64_t f : m.free_cells.keys()) {
    if (m.hits.contains(f)) continue;
    const octomap::OcTreeNode* node = m.tree.updateNode(unpackKey(f), false, false);
    ++st.free_voxels;
    if (m.refresh(f, node != nullptr && m.tree.isNodeOccupied(node))) ++st.changed_voxels;
  }
  for (std::uint64_t h : m.hits.keys()) {
    const octomap::OcTreeNode* node = m.tree.updateNode(unpackKey(h), true, false);
    ++st.hit_voxels;
    if (m.refresh(h, node != nullptr && m.tree.isNodeOccupied(node))) ++st.changed_voxels;
  }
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
  m.hits.clear();
  m.ends.clear();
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
      classify(m, config_, origin, r * p_cam + origin, p_cam.norm(), st);
    }
  }
  integrate(m, origin, st);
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
  m.hits.clear();
  m.ends.clear();
  for (const auto& p : points) {
    ++st.pixels_visited;
    if (!p.allFinite()) {
      ++st.invalid;
      continue;
    }
    classify(m, config_, sensor_origin, p, (p - sensor_origin).norm(), st);
  }
  integrate(m, sensor_origin, st);
  return st;
}

}  // namespace glassnav
