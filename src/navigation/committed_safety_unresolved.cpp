// The committed-safe rule's unresolved-glass layer (docs/NAVIGATION.md, "Unresolved glass"): glass
// segmented without a plane marks the voxels along its rays as not observed free, until a clear look
// releases them (CommittedSafety::observeUnresolved, strict glass only).
#include "glassnav/navigation/committed_safety.hpp"

#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon.hpp"

#include "ray_polygon.hpp"
#include "voxel_keys.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace glassnav {

// One depth frame with its per-pixel support image, as the layer reads it.
struct CommittedSafety::LayerFrame {
  const DepthImageView& depth;
  const float* support;  // the nearest frame point [m] of a rejected mask's ring; 0: not flagged
  const PinholeIntrinsics& k;
  const Eigen::Isometry3d& T_world_camera;
  const std::vector<GlassSurface>& known;
  double res;  // [m]
  long stride = depth.row_stride == 0 ? depth.width : depth.row_stride;
  double inv_scale = depth.data16 ? 1.0 / depth.depth_scale : 1.0;
  Eigen::Vector3d eye = T_world_camera.translation();

  // Depth along the optical axis at (u, v) [m], 0 where invalid.
  double depthAt(int u, int v) const {
    const long i = static_cast<long>(v) * stride + u;
    const double d = depth.data16 ? depth.data16[i] * inv_scale : static_cast<double>(depth.data32f[i]);
    return std::isfinite(d) && d > 0 ? d : 0.0;
  }
  double supportAt(int u, int v) const {
    return support ? static_cast<double>(support[static_cast<size_t>(v) * depth.width + u]) : 0.0;
  }
  bool flagged(int u, int v) const { return supportAt(u, v) > 0; }

  // The known surfaces prepared for rays from the eye (within a voxel of their polygons).
  std::vector<navigation_detail::Crosser> crossers = [this] {
    std::vector<navigation_detail::Crosser> out;
    out.reserve(known.size());
    for (const GlassSurface& g : known)
      out.emplace_back(g, eye, std::numeric_limits<double>::infinity(), res);
    return out;
  }();

  // Where the ray from the eye along the unit `dir` meets the polygon of known[j] before `length`.
  std::optional<double> crossing(size_t j, const Eigen::Vector3d& dir, double length) const {
    const std::optional<double> at = crossers[j](dir);
    return at && *at <= length ? at : std::nullopt;
  }

  // A voxel (camera frame `c`) seen through a known opening: what a touch found free.
  bool throughOpening(const Eigen::Vector3d& c) const {
    const Eigen::Vector3d w = T_world_camera * c;
    const double length = (w - eye).norm();
    if (length <= 0) return false;
    const Eigen::Vector3d dir = (w - eye) / length;
    for (size_t j = 0; j < known.size(); ++j)
      if (known[j].state == SurfaceState::Invalidated && crossing(j, dir, length)) return true;
    return false;
  }
};

void CommittedSafety::observeUnresolved(const DepthImageView& depth, const float* support,
                                        const PinholeIntrinsics& k, const Eigen::Isometry3d& T_world_camera,
                                        const std::vector<GlassSurface>& known) {
  if (!T_world_camera.matrix().allFinite()) fail("CommittedSafety::observeUnresolved: the pose is not finite");
  if (depth.width != k.width || depth.height != k.height || (!depth.data16 && !depth.data32f))
    fail("CommittedSafety::observeUnresolved: depth is ", depth.width, "x", depth.height,
         " px, the intrinsics ", k.width, "x", k.height, " px (or it has no data)");
  const LayerFrame f{depth, support, k, T_world_camera, known, res_};
  if (!unresolved_.empty()) releaseSeen(f);
  if (support) markFlagged(f);
}

// Voxels of the layer seen in front of the depth through an unflagged pixel (or through a known opening)
// are released.
void CommittedSafety::releaseSeen(const LayerFrame& f) {
  const PinholeIntrinsics& k = f.k;
  const Eigen::Isometry3d T_camera_world = f.T_world_camera.inverse();
  for (auto it = unresolved_.begin(); it != unresolved_.end();) {
    const Eigen::Vector3d c = T_camera_world * navigation_detail::centreOf(*it, res_);
    bool release = false;
    if (c.z() > map_.config().min_range) {
      // Pixel centres at integer coordinates (PinholeIntrinsics::backProject).
      const int iu = static_cast<int>(std::floor(k.fx * c.x() / c.z() + k.cx + 0.5));
      const int iv = static_cast<int>(std::floor(k.fy * c.y() / c.z() + k.cy + 0.5));
      if (iu >= 0 && iv >= 0 && iu < k.width && iv < k.height) {
        const double d = f.depthAt(iu, iv);
        release = d > 0 && c.z() < d - res_ && (!f.flagged(iu, iv) || f.throughOpening(c));
      }
    }
    it = release ? unresolved_.erase(it) : std::next(it);
  }
}

// Every `unresolved_pixel_stride`-th flagged pixel marks its ray, from the nearer of half its frame's range
// (or the body) or just beyond a known surface, to its depth.
void CommittedSafety::markFlagged(const LayerFrame& f) {
  const PinholeIntrinsics& k = f.k;
  const Eigen::Vector3d& origin = f.eye;
  const Eigen::Matrix3d R = f.T_world_camera.linear();
  const double max_range = map_.config().max_range;
  const int step = config_.unresolved_pixel_stride;
  for (int v = step / 2; v < k.height; v += step)
    for (int u = step / 2; u < k.width; u += step) {
      if (!f.flagged(u, v)) continue;
      const Eigen::Vector3d ray_c((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double d = f.depthAt(u, v);
      const double length = std::min(max_range, (d > 0 ? d : max_range) * ray_c.norm());
      const Eigen::Vector3d dir = R * ray_c.normalized();
      // A known surface on the way: through an opening (invalidated) the ray shows plain space; any
      // other known glass is itself kept clear of, and only what lies beyond it may be more glass.
      double beyond = 0.0;
      bool opening = false;
      for (size_t j = 0; j < f.known.size(); ++j) {
        const std::optional<double> at = f.crossing(j, dir, length);
        if (!at) continue;
        if (f.known[j].state == SurfaceState::Invalidated)
          opening = true;
        else beyond = std::max(beyond, *at + res_);
      }
      if (opening) continue;
      const double frame = f.supportAt(u, v);  // +inf: no frame in view, nothing bounds it
      const double bound = std::isfinite(frame) ? config_.unresolved_near_fraction * frame : 0.0;
      const double near = std::max({beyond, radius_, bound});
      for (double r = near; r <= length; r += 0.5 * res_) {
        const std::uint64_t key = navigation_detail::keyOf(origin + r * dir, res_);
        if (!swept_.count(key)) unresolved_.insert(key);
      }
    }
}

bool CommittedSafety::isUnresolved(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return false;
  const std::uint64_t key = navigation_detail::keyOf(p, res_);
  return unresolved_.count(key) && !swept_.count(key);
}

}  // namespace glassnav
