// Per-pixel bounds of the space a depth reading may clear, from known glass and this frame's masks.
#include "glass_depth_bounds.hpp"

#include "glassnav/geometry/polygon.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"

#include "ray_polygon.hpp"
#include "voxel_keys.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

namespace glassnav::navigation_detail {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Range along the unit ray `dir` from `eye` to the plane of `frame`, if ahead.
std::optional<double> toPlane(const PlaneFrame& frame, const Eigen::Vector3d& eye, const Eigen::Vector3d& dir) {
  const double along = frame.normal.dot(dir);
  if (std::abs(along) < 1e-9) return std::nullopt;
  const double at = frame.normal.dot(frame.origin - eye) / along;
  if (!(at > 0)) return std::nullopt;
  return at;
}

// Planes within 10° and `tolerance` [m] of each other at a's origin.
bool coplanar(const GlassSurface& a, const GlassSurface& b, double tolerance) {
  return std::abs(a.frame.normal.dot(b.frame.normal)) > std::cos(10.0 * M_PI / 180.0) &&
         std::abs(b.frame.normal.dot(a.frame.origin - b.frame.origin)) < tolerance;
}

// Pixel bounds of points (camera frame, z > 0), grown by `margin` px and clipped to the image.
cv::Rect pixelBox(const PinholeIntrinsics& k, const std::vector<Eigen::Vector3d>& points, int margin) {
  double lo_u = 1e18, lo_v = 1e18, hi_u = -1e18, hi_v = -1e18;
  for (const Eigen::Vector3d& c : points) {
    const Eigen::Vector2d px = *k.project(c);
    lo_u = std::min(lo_u, px.x()), hi_u = std::max(hi_u, px.x());
    lo_v = std::min(lo_v, px.y()), hi_v = std::max(hi_v, px.y());
  }
  const auto clampd = [](double x, double lo, double hi) { return std::max(lo, std::min(hi, x)); };
  const int u0 = static_cast<int>(std::floor(clampd(lo_u, -1e6, 1e6))) - margin;
  const int v0 = static_cast<int>(std::floor(clampd(lo_v, -1e6, 1e6))) - margin;
  const int u1 = static_cast<int>(std::ceil(clampd(hi_u, -1e6, 1e6))) + margin;
  const int v1 = static_cast<int>(std::ceil(clampd(hi_v, -1e6, 1e6))) + margin;
  if (u1 < 0 || v1 < 0 || u0 >= k.width || v0 >= k.height) return cv::Rect();
  return cv::Rect(u0, v0, u1 - u0, v1 - v0) & cv::Rect(0, 0, k.width, k.height);
}

// The pixels whose rays can meet a surface's box grown by `tolerance` (Crosser's first test) when part
// of the surface lies behind the camera: the box clipped to the depth in front of the camera below which
// no point of its plane is in the field of view (a point on the plane lies at least the plane's distance
// d from the eye, and a ray in the image at most the corner ray's angle off the axis), then projected.
cv::Rect windowBehind(const GlassDepthBoundsInput& in, const Eigen::Isometry3d& T_camera_world,
                      const GlassSurface& g, double tolerance) {
  const cv::Rect image(0, 0, in.k.width, in.k.height);
  const double d = std::abs(g.frame.normal.dot(g.frame.origin - in.T_world_camera.translation()));
  const double ax = std::max(in.k.cx, in.k.width - 1 - in.k.cx) / in.k.fx;
  const double ay = std::max(in.k.cy, in.k.height - 1 - in.k.cy) / in.k.fy;
  const double z_min = 0.999 * d / std::sqrt(1.0 + ax * ax + ay * ay);
  if (!(z_min > 1e-6)) return image;
  const Eigen::AlignedBox2d box = boundingBox(g.polygon);
  Eigen::Vector2d lo = box.min(), hi = box.max();
  lo.array() -= tolerance;
  hi.array() += tolerance;
  const Eigen::Vector2d corners2[4] = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  std::vector<Eigen::Vector3d> corners, clipped;
  for (const Eigen::Vector2d& q : corners2) corners.push_back(T_camera_world * g.frame.to3d(q));
  for (size_t i = 0; i < corners.size(); ++i) {  // Sutherland–Hodgman against z >= z_min
    const Eigen::Vector3d& a = corners[i];
    const Eigen::Vector3d& b = corners[(i + 1) % corners.size()];
    const bool a_in = a.z() >= z_min, b_in = b.z() >= z_min;
    if (a_in) clipped.push_back(a);
    if (a_in != b_in) clipped.push_back(a + (b - a) * ((z_min - a.z()) / (b.z() - a.z())));
  }
  if (clipped.empty()) return cv::Rect();
  for (Eigen::Vector3d& c : clipped) c.z() = std::max(c.z(), z_min);  // rounding of the cut
  return pixelBox(in.k, clipped, 2);
}

// The pixel window a surface can cover: its polygon's projection, or (part of it behind the camera)
// windowBehind's; nothing when all of it lies behind or it is out of range.
cv::Rect window(const GlassDepthBoundsInput& in, const Eigen::Isometry3d& T_camera_world,
                const GlassSurface& g) {
  if (distanceToSurfacePolygon(g.frame, g.polygon, in.T_world_camera.translation()) > in.max_range)
    return cv::Rect();
  std::vector<Eigen::Vector3d> in_front;
  in_front.reserve(g.polygon.size());
  for (const Eigen::Vector2d& q : g.polygon) {
    const Eigen::Vector3d c = T_camera_world * g.frame.to3d(q);
    if (c.z() >= 0.05) in_front.push_back(c);
  }
  if (in_front.empty()) return cv::Rect();
  if (in_front.size() < g.polygon.size()) return windowBehind(in, T_camera_world, g, in.resolution);
  return pixelBox(in.k, in_front, 2 + in.pixel_stride);  // the polygon grown by a voxel, edges between pixels
}

// One frame's bounds: the images, the unit rays of the pixels at the stride, and the two passes.
class Bounder {
 public:
  Bounder(const GlassDepthBoundsInput& in, cv::Mat& limit, cv::Mat& known_by)
      : in_(in), limit_(limit), known_by_(known_by), step_(std::max(1, in.pixel_stride)),
        cols_((in.k.width + step_ - 1) / step_), eye_(in.T_world_camera.translation()) {
    limit_.create(in.k.height, in.k.width, CV_32FC1);
    limit_.setTo(cv::Scalar(kInf));
    known_by_.create(in.k.height, in.k.width, CV_32SC1);
    known_by_.setTo(cv::Scalar(-1));
    const Eigen::Matrix3d R = in.T_world_camera.linear();
    rays_.resize(static_cast<size_t>(cols_) * static_cast<size_t>((in.k.height + step_ - 1) / step_));
    for (int v = 0; v < in.k.height; v += step_)
      for (int u = 0; u < in.k.width; u += step_)
        rays_[index(u, v)] = (R * Eigen::Vector3d((u - in.k.cx) / in.k.fx, (v - in.k.cy) / in.k.fy, 1.0)).normalized();
    masks_ = in.instances && in.detections && !in.instances->empty();
    if (masks_) opening_ = cv::Mat::zeros(in.k.height, in.k.width, CV_8UC1);
  }

  // Known glass bounds every ray through it, whatever this frame's masks say (a missed mask, an eroded
  // one, a pane seen edge-on); known openings are noted for the instances.
  void known() {
    const Eigen::Isometry3d T_camera_world = in_.T_world_camera.inverse();
    for (const GlassSurface& g : in_.known) {
      const bool open = g.state == SurfaceState::Invalidated;
      if (g.polygon.size() < 3 || (open && !masks_)) continue;
      const cv::Rect w = window(in_, T_camera_world, g);
      if (w.area() == 0) continue;
      const Crosser crossing(g, eye_, in_.max_range, in_.resolution);
      const int u0 = (w.x + step_ - 1) / step_ * step_;
      for (int v = (w.y + step_ - 1) / step_ * step_; v < w.y + w.height; v += step_) {
        const Eigen::Vector3d* ray = &rays_[index(u0, v)];
        float* lim = limit_.ptr<float>(v);
        int* by = known_by_.ptr<int>(v);
        std::uint8_t* opening = open ? opening_.ptr<std::uint8_t>(v) : nullptr;
        for (int u = u0; u < w.x + w.width; u += step_, ++ray) {
          const std::optional<double> at = crossing(*ray);
          if (!at) continue;
          if (open) {
            opening[u] = 1;
          } else if (*at < lim[u]) {
            by[u] = g.id;
            lim[u] = std::min(lim[u], static_cast<float>(std::max(0.0, *at)));  // lower()
          }
        }
      }
    }
  }

  // Segmented glass bounds its own pixels at its plane: the detector's, or, with no frame in view (up
  // close), that of the known surface most of its pixels look through (the instance is taken for that
  // pane). Without either, at the camera: with its frame seen in part (narrow support, too few ring
  // points) or edge-on, the pane may stand anywhere along its rays, nearer than any share of its
  // frame's range (seen obliquely, a pane passes far nearer than the part of its frame in view). An
  // instance seen mostly through a known opening is that opening (a touch found it open).
  void instances() {
    if (!masks_) return;
    for (const GlassInstance& inst : *in_.instances) instance(inst);
  }

  // A ray that sees glass behind the known surface it crosses shows nothing of what lies behind that
  // surface (collectSeenThrough): it is no longer recorded as through it.
  void forgetThroughWhereGlassBehind() {
    for (const cv::Point& p : behind_) known_by_.at<int>(p) = -1;
  }

  long bounded() const {
    long n = 0;
    for (int v = 0; v < limit_.rows; v += step_) {
      const float* row = limit_.ptr<float>(v);
      for (int u = 0; u < limit_.cols; u += step_) n += std::isfinite(row[u]);
    }
    return n;
  }

 private:
  size_t index(int u, int v) const { return static_cast<size_t>(v / step_) * cols_ + u / step_; }
  void lower(int u, int v, double range) {
    float& l = limit_.at<float>(v, u);
    l = std::min(l, static_cast<float>(std::max(0.0, range)));
  }

  void instance(const GlassInstance& inst) {
    if (inst.mask.empty()) return;
    if (inst.behind_opening) {
      // Glass somewhere along these rays, behind an opening: no reading through it clears space,
      // except up to a known pane that bounds the ray already.
      for (int v = 0; v < std::min(inst.mask.rows, in_.k.height); v += step_) {
        const std::uint8_t* m = inst.mask.ptr<std::uint8_t>(v);
        for (int u = 0; u < std::min(inst.mask.cols, in_.k.width); u += step_) {
          if (!m[u]) continue;
          if (known_by_.at<int>(v, u) < 0)
            lower(u, v, 0.0);
          else
            behind_.emplace_back(u, v);
        }
      }
      return;
    }
    const FrameDetections& d = *in_.detections;
    const PlaneFrame* plane = nullptr;
    for (size_t j = 0; j < d.labels.size() && j < d.surfaces.size(); ++j)
      if (d.labels[j] == inst.label) plane = &d.surfaces[j].frame;
    const RejectedInstance* rejected = nullptr;
    if (!plane) {
      const auto r = std::find_if(d.rejected.begin(), d.rejected.end(),
                                  [&](const RejectedInstance& x) { return x.label == inst.label; });
      // Not glass by the detector's own tests: below τ_s, or depth on its plane (a solid surface).
      if (r == d.rejected.end() || r->reason == DetectionRejection::LowConfidence ||
          r->reason == DetectionRejection::SolidSurface || r->reason == DetectionRejection::EmptyMask)
        return;
      rejected = &*r;
    }
    pixels_.clear();
    std::map<int, long> through_known;
    long through_opening = 0;
    // The whole mask, not its box: a segmenter's box need not bound a perturbed or dilated mask.
    for (int v = 0; v < std::min(inst.mask.rows, in_.k.height); v += step_) {
      const std::uint8_t* m = inst.mask.ptr<std::uint8_t>(v);
      for (int u = 0; u < std::min(inst.mask.cols, in_.k.width); u += step_) {
        if (!m[u]) continue;
        pixels_.emplace_back(u, v);
        through_opening += opening_.at<std::uint8_t>(v, u);
        if (known_by_.at<int>(v, u) >= 0) ++through_known[known_by_.at<int>(v, u)];
      }
    }
    const long n = static_cast<long>(pixels_.size());
    if (n == 0 || 2 * through_opening >= n) return;
    // With part of its frame in view a rejected instance that looks through a known pane may be a
    // nearer pane in front of it (an enclosure's panes share frame posts, so a frame point on the
    // known plane would not tell which): only with none in view (+inf; NaN: not measured, so not known
    // to have none) is it taken for the known pane.
    if (!plane && std::isinf(rejected->nearest_support)) {
      const auto best = std::max_element(through_known.begin(), through_known.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      if (best != through_known.end() && 2 * best->second >= n)
        for (const GlassSurface& g : in_.known)
          if (g.id == best->first) plane = &g.frame;
    }
    for (const cv::Point& p : pixels_) {
      const std::optional<double> at = plane ? toPlane(*plane, eye_, rays_[index(p.x, p.y)]) : std::nullopt;
      lower(p.x, p.y, at ? *at : 0.0);
    }
  }

  const GlassDepthBoundsInput& in_;
  cv::Mat& limit_;
  cv::Mat& known_by_;
  int step_, cols_;
  Eigen::Vector3d eye_;
  std::vector<Eigen::Vector3d> rays_;
  bool masks_ = false;
  cv::Mat opening_;  // CV_8UC1: the ray crosses a known opening
  std::vector<cv::Point> pixels_;
  std::vector<cv::Point> behind_;  // bounded by a known surface, glass segmented behind it
};

}  // namespace

long glassDepthBounds(const GlassDepthBoundsInput& in, cv::Mat& limit, cv::Mat& known_by) {
  Bounder b(in, limit, known_by);
  b.known();
  b.instances();
  b.forgetThroughWhereGlassBehind();
  return b.bounded();
}

void collectSeenThrough(const GlassDepthBoundsInput& in, const DepthImageView& depth, const cv::Mat& limit,
                        const cv::Mat& known_by, int stride, double depth_beyond, std::size_t cap,
                        std::map<int, std::unordered_set<std::uint64_t>>& out) {
  const int step = std::max(1, stride);
  const long row = depth.row_stride == 0 ? depth.width : depth.row_stride;
  const double inv_scale = depth.data16 ? 1.0 / depth.depth_scale : 1.0;
  const Eigen::Vector3d eye = in.T_world_camera.translation();
  const Eigen::Matrix3d R = in.T_world_camera.linear();
  struct Recent {
    std::uint64_t key = 0;
    const std::unordered_set<std::uint64_t>* set = nullptr;
  };
  // Direct-mapped by a hash of the key; scratch kept per thread (128 KiB, an mmap and its page faults
  // per frame otherwise), cleared on a call's first ray: a slot must never outlive the sets of its call.
  thread_local std::vector<Recent> recent;
  bool cleared = false;
  // Every other known surface (an opening shows nothing): a segment ends a voxel short of the first
  // it crosses, since what the reading showed past that one is behind glass too.
  std::vector<Crosser> others;
  bool prepared = false;
  std::vector<char> skip;  // others[k] not glass behind surface `skip_for`
  int skip_for = -1;       // no surface: ids here are >= 0
  for (int v = 0; v < limit.rows; v += step) {
    const float* lim = limit.ptr<float>(v);
    const int* id = known_by.ptr<int>(v);
    for (int u = 0; u < limit.cols; u += step) {
      if (id[u] < 0) continue;
      const auto it = out.find(id[u]);
      if (it == out.end() || it->second.size() >= cap) continue;  // only the surfaces the caller keeps
      const long i = static_cast<long>(v) * row + u;
      const double z = depth.data16 ? depth.data16[i] * inv_scale : static_cast<double>(depth.data32f[i]);
      if (!(std::isfinite(z) && z > 0)) continue;
      const Eigen::Vector3d ray_c((u - in.k.cx) / in.k.fx, (v - in.k.cy) / in.k.fy, 1.0);
      const double range = z * ray_c.norm();
      const double from = lim[u];
      // A reading within range showed free space up to its own voxel (occupied); a longer one, up to
      // max_range and through that voxel, as the map clears it.
      const double shown = range > in.max_range ? in.max_range : range - 0.5 * in.resolution;
      double to = std::min(shown, from + depth_beyond);
      if (!(to > from)) continue;
      const Eigen::Vector3d dir = R * ray_c.normalized();
      if (!prepared) {
        others.reserve(in.known.size());
        for (const GlassSurface& g : in.known)
          if (g.polygon.size() >= 3 && g.state != SurfaceState::Invalidated)
            others.emplace_back(g, eye, in.max_range, in.resolution);
        prepared = true;
      }
      if (id[u] != skip_for) {  // neighbouring rays cross the same surface: decided once per run of them
        const GlassSurface* self = nullptr;
        for (const Crosser& c : others)
          if (c.g.id == id[u]) self = &c.g;
        // A second surface of the same pane (its parts seen apart, GlassSurfaceMap::lyingOn) is no
        // glass behind it.
        skip.resize(others.size());
        for (size_t k = 0; k < others.size(); ++k)
          skip[k] = others[k].g.id == id[u] || (self && coplanar(*self, others[k].g, in.resolution));
        skip_for = id[u];
      }
      for (size_t k = 0; k < others.size(); ++k) {
        if (skip[k]) continue;
        const std::optional<double> at = others[k](dir);
        if (at && *at > from - in.resolution && *at - in.resolution < to) to = *at - in.resolution;
      }
      if (!(to > from)) continue;
      if (!cleared) recent.assign(std::size_t{1} << 13, Recent{}), cleared = true;
      for (double r = from;; r = std::min(to, r + 0.5 * in.resolution)) {
        const std::uint64_t key = keyOf(eye + r * dir, in.resolution);
        // Neighbouring rays and half-voxel steps meet the same voxels: a key this call already put into
        // this set needs no hash-set probe (keys are only added here, so a remembered one is there).
        Recent& slot = recent[static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 51)];
        if (slot.key != key || slot.set != &it->second) {
          it->second.insert(key);
          slot = {key, &it->second};
        }
        if (r >= to) break;
      }
    }
  }
}

}  // namespace glassnav::navigation_detail
