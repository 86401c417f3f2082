// Synthetic RGB-D camera: depth noise and quantisation, mask perturbations, confidences.
#include "glassnav/sim/rgbd_camera.hpp"

#include "glassnav/error.hpp"
#include "rgbd_trace.hpp"

#include <array>
#include <cmath>
#include <vector>

namespace glassnav {

namespace {
std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser: a counter-based, seedable stream
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double uniform01(std::uint64_t h) {
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// Acklam's inverse normal CDF (relative error < 1.2e-9).
double inverseNormal(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - lo) return -inverseNormal(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// 2^16 standard-normal quantiles: one table lookup per pixel instead of a Box–Muller transform.
const std::array<float, 65536>& normalTable() {
  static const std::array<float, 65536> table = [] {
    std::array<float, 65536> t{};
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<float>(inverseNormal((i + 0.5) / 65536.0));
    return t;
  }();
  return table;
}

enum Stream : std::uint64_t { kDepthNoise = 1, kEdgeField = 2, kDropout = 3 };
std::uint64_t streamKey(std::uint64_t seed, std::uint64_t frame, Stream s) {
  return mix(mix(seed) ^ mix(frame + 0x51ed2701ULL) ^ (static_cast<std::uint64_t>(s) << 56));
}

bool validDepth(double z, bool glass, const RgbdCameraConfig& c) {
  return z >= c.min_range && z <= c.max_range && !(glass && c.glass_depth == GlassDepth::Invalid);
}

// Warps labels by a smooth random displacement field (bilinear over an 8-px lattice), so instance
// edges wobble like a segmenter's while interiors stay put.
void perturbEdges(const cv::Mat& labels, double amplitude, std::uint64_t key, cv::Mat& out) {
  constexpr int kCell = 8;
  const int gw = labels.cols / kCell + 2, gh = labels.rows / kCell + 2;
  std::vector<Eigen::Vector2d> field(static_cast<std::size_t>(gw * gh));
  for (std::size_t i = 0; i < field.size(); ++i)
    field[i] = amplitude *
               Eigen::Vector2d(2 * uniform01(mix(key + 2 * i)) - 1, 2 * uniform01(mix(key + 2 * i + 1)) - 1);
  out.create(labels.size(), CV_16UC1);
  for (int v = 0; v < labels.rows; ++v) {
    const int gy = v / kCell;
    const double fy = static_cast<double>(v % kCell) / kCell;
    for (int u = 0; u < labels.cols; ++u) {
      const int gx = u / kCell;
      const double fx = static_cast<double>(u % kCell) / kCell;
      const auto at = [&](int x, int y) { return field[static_cast<std::size_t>(y * gw + x)]; };
      const Eigen::Vector2d d = (1 - fy) * ((1 - fx) * at(gx, gy) + fx * at(gx + 1, gy)) +
                                fy * ((1 - fx) * at(gx, gy + 1) + fx * at(gx + 1, gy + 1));
      const int su = std::clamp(static_cast<int>(std::lround(u + d.x())), 0, labels.cols - 1);
      const int sv = std::clamp(static_cast<int>(std::lround(v + d.y())), 0, labels.rows - 1);
      out.at<std::uint16_t>(v, u) = labels.at<std::uint16_t>(sv, su);
    }
  }
}

// Drops `m`'s buffer if another cv::Mat shares it, so that writing into `m` cannot change that one.
void makeOwn(cv::Mat& m) {
  if (m.u && m.u->refcount > 1) m.release();
}

// The traced depth as the sensor reports it: range limits, depth noise, quantisation to 16 bits.
void quantiseDepth(const sim_detail::TraceOutput& t, const RgbdCameraConfig& c, std::uint64_t noise_key,
                   cv::Mat& depth) {
  depth.create(t.depth.size(), CV_16UC1);
  const auto& table = normalTable();
  for (int v = 0; v < t.depth.rows; ++v) {
    const float* z_row = t.depth.ptr<float>(v);
    const std::uint8_t* g_row = t.glass.ptr<std::uint8_t>(v);
    std::uint16_t* out = depth.ptr<std::uint16_t>(v);
    for (int u = 0; u < t.depth.cols; ++u) {
      double z = z_row[u];
      if (!validDepth(z, g_row[u] != 0, c)) {
        out[u] = 0;
        continue;
      }
      if (c.depth_noise) {
        const auto pixel = static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(t.depth.cols) +
                           static_cast<std::uint64_t>(u);
        z += (c.sigma_constant + c.sigma_quadratic * z * z) * table[mix(noise_key + pixel) >> 48];
      }
      const double q = z * c.depth_scale + 0.5;  // round half up; q < 1 is invalid anyway
      out[u] = q >= 1 && q < 65535.5 ? static_cast<std::uint16_t>(q) : 0;
    }
  }
}

// Drops whole instances from f.mask with probability mask_dropout and gives the others their pane's
// confidence. Labels are pane indices + 1, so presence is a flag per pane.
void dropMasks(const SceneRaycaster& rc, const RgbdCameraConfig& c, std::uint64_t drop_key, RgbdFrame& f) {
  const std::size_t n_panes = rc.panes().size();
  std::vector<std::uint8_t> present(n_panes + 1, 0), dropped(n_panes + 1, 0);
  for (const cv::Mat* m : {&f.mask, &f.mask_overlap})
    for (int v = 0; v < m->rows; ++v) {
      const auto* row = m->ptr<std::uint16_t>(v);
      for (int u = 0; u < m->cols; ++u) present[row[u]] = 1;
    }
  bool any_dropped = false;
  for (std::size_t label = 1; label <= n_panes; ++label) {
    if (!present[label]) continue;
    if (c.mask_dropout > 0 && uniform01(mix(drop_key + label)) < c.mask_dropout) {
      dropped[label] = 1;
      any_dropped = true;
    } else {
      f.confidence[static_cast<int>(label)] = rc.panes()[label - 1].confidence;
    }
  }
  if (any_dropped) {
    for (cv::Mat* m : {&f.mask, &f.mask_overlap})
      for (int v = 0; v < m->rows; ++v) {
        auto* row = m->ptr<std::uint16_t>(v);
        for (int u = 0; u < m->cols; ++u)
          if (dropped[row[u]]) row[u] = 0;
      }
  }
}
}  // namespace

void RgbdCameraConfig::validate() const {
  intrinsics.validate();
  require(std::isfinite(min_range) && min_range >= 0, "RgbdCameraConfig.min_range", min_range,
          "must be finite and >= 0 m");
  require(std::isfinite(max_range) && max_range > min_range, "RgbdCameraConfig.max_range", max_range,
          "must be finite and > min_range m");
  require(std::isfinite(depth_scale) && depth_scale > 0, "RgbdCameraConfig.depth_scale", depth_scale,
          "must be finite and > 0 per metre");
  require(max_range * depth_scale <= 65535.0, "RgbdCameraConfig.max_range", max_range,
          "times depth_scale must fit 16 bits (<= 65535)");
  require(std::isfinite(sigma_constant) && sigma_constant >= 0, "RgbdCameraConfig.sigma_constant",
          sigma_constant, "must be finite and >= 0 m");
  require(std::isfinite(sigma_quadratic) && sigma_quadratic >= 0, "RgbdCameraConfig.sigma_quadratic",
          sigma_quadratic, "must be finite and >= 0 1/m");
  require(glass_tint >= 0 && glass_tint <= 1, "RgbdCameraConfig.glass_tint", glass_tint, "must be in [0, 1]");
  require(mask_dropout >= 0 && mask_dropout <= 1, "RgbdCameraConfig.mask_dropout", mask_dropout,
          "must be in [0, 1]");
  require(std::isfinite(mask_edge_noise) && mask_edge_noise >= 0 && mask_edge_noise <= 64,
          "RgbdCameraConfig.mask_edge_noise", mask_edge_noise, "must be in [0, 64] px");
}

RgbdCamera::RgbdCamera(const Scene& scene, RgbdCameraConfig config)
    : config_((config.validate(), std::move(config))), raycaster_(scene) {
  normalTable();  // build once, outside the first timed render
}

RgbdFrame RgbdCamera::render(const Eigen::Isometry3d& T_world_camera, std::uint64_t frame_index) const {
  RgbdFrame f;
  render(T_world_camera, frame_index, f);
  return f;
}

void RgbdCamera::render(const Eigen::Isometry3d& T_world_camera, std::uint64_t frame_index,
                        RgbdFrame& f) const {
  if (!T_world_camera.matrix().allFinite()) fail("RgbdCamera::render: T_world_camera is not finite");
  makeOwn(f.rgb);
  makeOwn(f.depth);
  makeOwn(f.mask);
  makeOwn(f.mask_overlap);
  sim_detail::TraceStyle style;
  style.glass_tint = config_.glass_tint;
  style.shade = config_.render_rgb;
  // Scratch images stay allocated per thread: fresh pages for every frame cost more than tracing.
  static thread_local sim_detail::TraceOutput t;
  const bool edge_noise = config_.mask_edge_noise > 0;
  t.rgb = f.rgb;
  if (!edge_noise) t.labels = f.mask, t.behind = f.mask_overlap;
  sim_detail::traceScene(raycaster_, config_.intrinsics, T_world_camera, style, t);
  f.rgb = t.rgb;
  t.rgb.release();
  if (!edge_noise) {
    f.mask = t.labels;
    f.mask_overlap = t.behind;
    t.labels.release();
    t.behind.release();
  } else {  // one displacement field for both layers: the same segmenter's outlines
    const std::uint64_t key = streamKey(config_.seed, frame_index, kEdgeField);
    perturbEdges(t.labels, config_.mask_edge_noise, key, f.mask);
    perturbEdges(t.behind, config_.mask_edge_noise, key, f.mask_overlap);
  }
  f.timestamp = 0.0;
  f.rgb_file.clear();
  f.confidence.clear();
  f.depth_scale = config_.depth_scale;
  f.T_world_camera = T_world_camera;
  quantiseDepth(t, config_, streamKey(config_.seed, frame_index, kDepthNoise), f.depth);
  dropMasks(raycaster_, config_, streamKey(config_.seed, frame_index, kDropout), f);
}

cv::Mat RgbdCamera::renderTrueDepth(const Eigen::Isometry3d& T_world_camera) const {
  if (!T_world_camera.matrix().allFinite()) fail("RgbdCamera::renderTrueDepth: T_world_camera is not finite");
  static thread_local sim_detail::TraceOutput t;  // rgb, labels, glass: scratch, as in render()
  t.depth = cv::Mat();                            // the returned image is the caller's alone
  sim_detail::traceScene(raycaster_, config_.intrinsics, T_world_camera, sim_detail::TraceStyle{}, t);
  for (int v = 0; v < t.depth.rows; ++v) {
    float* z = t.depth.ptr<float>(v);
    const std::uint8_t* g = t.glass.ptr<std::uint8_t>(v);
    for (int u = 0; u < t.depth.cols; ++u)
      if (!validDepth(z[u], g[u] != 0, config_)) z[u] = 0.0f;
  }
  cv::Mat out = t.depth;
  t.depth.release();
  return out;
}

}  // namespace glassnav
