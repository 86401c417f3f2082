#include "glassnav/navigation/committed_safety.hpp"

#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"
#include "glassnav/planning/yaw.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace glassnav {

void CommittedSafetyConfig::validate() const {
  require(std::isfinite(latency) && latency >= 0 && latency <= 5.0, "CommittedSafetyConfig.latency", latency,
          "must be in [0, 5] s");
  require(std::isfinite(sample_step) && sample_step > 0 && sample_step <= 0.5, "CommittedSafetyConfig.sample_step",
          sample_step, "must be in (0, 0.5] m");
  require(std::isfinite(surface_margin) && surface_margin >= 0 && surface_margin <= 0.5,
          "CommittedSafetyConfig.surface_margin", surface_margin, "must be in [0, 0.5] m");
  for (const double s : slowdown_scales)
    require(std::isfinite(s) && s > 1.0 && s <= 20.0, "CommittedSafetyConfig.slowdown_scales", s,
            "must each be in (1, 20]");
  require(std::isfinite(initial_free_radius) && initial_free_radius >= 0 && initial_free_radius <= 5.0,
          "CommittedSafetyConfig.initial_free_radius", initial_free_radius, "must be in [0, 5] m");
  require(std::isfinite(initial_free_half_height) && initial_free_half_height >= 0 && initial_free_half_height <= 5.0,
          "CommittedSafetyConfig.initial_free_half_height", initial_free_half_height, "must be in [0, 5] m");
  require(std::isfinite(look_around_spacing) && look_around_spacing > 0 && look_around_spacing <= 10.0,
          "CommittedSafetyConfig.look_around_spacing", look_around_spacing, "must be in (0, 10] m");
  require(std::isfinite(max_heading_error) && max_heading_error >= 0 && max_heading_error <= M_PI,
          "CommittedSafetyConfig.max_heading_error", max_heading_error, "must be in [0, pi] rad");
  require(std::isfinite(heading_min_distance) && heading_min_distance > 0,
          "CommittedSafetyConfig.heading_min_distance", heading_min_distance, "must be finite and > 0 m");
  require(std::isfinite(heading_sample_interval) && heading_sample_interval > 0,
          "CommittedSafetyConfig.heading_sample_interval", heading_sample_interval, "must be finite and > 0 s");
  require(std::isfinite(view_fraction) && view_fraction > 0 && view_fraction <= 1,
          "CommittedSafetyConfig.view_fraction", view_fraction, "must be in (0, 1]");
  require(std::isfinite(look_back_step) && look_back_step > 0 && look_back_step <= 1.0,
          "CommittedSafetyConfig.look_back_step", look_back_step, "must be in (0, 1] m");
  require(std::isfinite(look_back_min) && look_back_min > 0, "CommittedSafetyConfig.look_back_min",
          look_back_min, "must be finite and > 0 m");
  require(std::isfinite(look_back_max) && look_back_max >= look_back_min && look_back_max <= 20.0,
          "CommittedSafetyConfig.look_back_max", look_back_max, "must be in [look_back_min, 20] m");
  require(std::isfinite(trail_spacing) && trail_spacing > 0 && trail_spacing <= 1.0,
          "CommittedSafetyConfig.trail_spacing", trail_spacing, "must be in (0, 1] m");
  require(trail_length >= 1 && trail_length <= 100000, "CommittedSafetyConfig.trail_length", trail_length,
          "must be in [1, 100000]");
  require(std::isfinite(trail_min_move) && trail_min_move >= 0, "CommittedSafetyConfig.trail_min_move",
          trail_min_move, "must be finite and >= 0 m");
  require(unresolved_pixel_stride >= 1 && unresolved_pixel_stride <= 64,
          "CommittedSafetyConfig.unresolved_pixel_stride", unresolved_pixel_stride, "must be in [1, 64] px");
  require(std::isfinite(unresolved_near_fraction) && unresolved_near_fraction >= 0 &&
              unresolved_near_fraction <= 1,
          "CommittedSafetyConfig.unresolved_near_fraction", unresolved_near_fraction, "must be in [0, 1]");
  require(std::isfinite(glass_look_back) && glass_look_back >= 0 && glass_look_back <= 20.0,
          "CommittedSafetyConfig.glass_look_back", glass_look_back, "must be in [0, 20] m");
}

namespace {

constexpr long kBias = 1L << 20;

std::uint64_t pack(long x, long y, long z) {
  return (static_cast<std::uint64_t>(x + kBias) << 42) | (static_cast<std::uint64_t>(y + kBias) << 21) |
         static_cast<std::uint64_t>(z + kBias);
}

// The packed key of the voxel (of size `res`) that holds `p`, and the centre of a packed key's voxel.
std::uint64_t keyOf(const Eigen::Vector3d& p, double res) {
  return pack(static_cast<long>(std::floor(p.x() / res)), static_cast<long>(std::floor(p.y() / res)),
              static_cast<long>(std::floor(p.z() / res)));
}
Eigen::Vector3d centreOf(std::uint64_t key, double res) {
  constexpr std::uint64_t kMask = (1UL << 21) - 1;
  const long x = static_cast<long>(key >> 42) - kBias;
  const long y = static_cast<long>((key >> 21) & kMask) - kBias;
  const long z = static_cast<long>(key & kMask) - kBias;
  return {(x + 0.5) * res, (y + 0.5) * res, (z + 0.5) * res};
}

}  // namespace

// The rule as a CollisionChecker, so that planStop picks the first braking candidate it verifies.
class RuleChecker final : public CollisionChecker {
 public:
  RuleChecker(const CommittedSafety& rule, const std::vector<GlassSurface>& surfaces,
              std::optional<CommittedSafety::Origin> origin, int exempt, AxisAlignedBox bounds)
      : rule_(rule), surfaces_(surfaces), origin_(std::move(origin)), exempt_(exempt), bounds_(bounds) {}
  // Keeps the first failure (for logs); later ones are only counted as not free.
  bool isFree(const Eigen::Vector3d& p) const override {
    const bool first = problem.empty();
    Eigen::Vector3d voxel;
    const CommittedSafety::Origin* start = origin_ ? &*origin_ : nullptr;
    if (rule_.safeAt(p, surfaces_, start, exempt_, first ? &problem : nullptr, first ? &voxel : nullptr)) return true;
    if (first) {
      where = p;
      if (problem.rfind("unobserved", 0) == 0) unobserved = voxel;
    }
    return false;
  }
  AxisAlignedBox bounds() const override { return bounds_; }
  mutable std::string problem;
  mutable Eigen::Vector3d where = Eigen::Vector3d::Zero();
  mutable std::optional<Eigen::Vector3d> unobserved;

 private:
  const CommittedSafety& rule_;
  const std::vector<GlassSurface>& surfaces_;
  std::optional<CommittedSafety::Origin> origin_;  // strict_glass only
  int exempt_;
  AxisAlignedBox bounds_;
};

CommittedSafety::CommittedSafety(const VolumetricMap& map, const PlanningConfig& planning,
                                 CommittedSafetyConfig config, double rest_speed)
    : map_(map), planning_(planning), config_(std::move(config)), rest_speed_(rest_speed) {
  config_.validate();
  planning_.validate();
  require(std::isfinite(rest_speed) && rest_speed >= 0, "CommittedSafety rest_speed", rest_speed,
          "must be finite and >= 0 m/s");
  radius_ = planning_.vehicle_radius;
  observed_radius_ = std::max(radius_, map_.config().collision_radius);
  res_ = map_.config().resolution;
}

// Voxels are judged by their centres, as the map's own sphere check does: every voxel whose centre lies
// within radius + res/2 of the point itself (not of its voxel's centre, so that a path along a voxel face
// does not jump by a voxel from sample to sample).
template <typename F>
void CommittedSafety::forSphere(const Eigen::Vector3d& p, double radius, F&& visit) const {
  const double reach = radius + 0.5 * res_;
  const double r2 = reach * reach + 1e-12;
  long lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<long>(std::floor((p[a] - reach) / res_ - 0.5)) + 1;
    hi[a] = static_cast<long>(std::floor((p[a] + reach) / res_ - 0.5));
  }
  for (long x = lo[0]; x <= hi[0]; ++x) {
    const double dx = (x + 0.5) * res_ - p.x();
    for (long y = lo[1]; y <= hi[1]; ++y) {
      const double dy = (y + 0.5) * res_ - p.y();
      for (long z = lo[2]; z <= hi[2]; ++z) {
        const double dz = (z + 0.5) * res_ - p.z();
        if (dx * dx + dy * dy + dz * dz <= r2 && !visit(x, y, z)) return;
      }
    }
  }
}

void CommittedSafety::markSwept(const Eigen::Vector3d& position) {
  markFree(position, radius_);
}

void CommittedSafety::markFree(const Eigen::Vector3d& position, double radius) {
  if (!position.allFinite() || !std::isfinite(radius) || radius < 0)
    fail("CommittedSafety::markFree: position and radius must be finite, radius >= 0 (got ", radius, ")");
  forSphere(position, radius, [&](long x, long y, long z) {
    swept_.insert(pack(x, y, z));
    return true;
  });
}

void CommittedSafety::markTakeOff(const Eigen::Vector3d& position) {
  if (!position.allFinite()) fail("CommittedSafety::markTakeOff: position must be finite");
  // The half height covers the observed sphere (not only the body's) plus a voxel, as the default does
  // for the body: otherwise no first move up or down could ever be verified (0 still assumes nothing).
  const double r = config_.initial_free_radius;
  const double h = config_.initial_free_half_height > 0
                       ? std::max(config_.initial_free_half_height, observed_radius_ + res_)
                       : 0.0;
  const double r2 = r * r + 1e-12;
  long lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double reach = a < 2 ? r : h;
    lo[a] = static_cast<long>(std::ceil((position[a] - reach) / res_ - 0.5 - 1e-9));
    hi[a] = static_cast<long>(std::floor((position[a] + reach) / res_ - 0.5 + 1e-9));
  }
  for (long x = lo[0]; x <= hi[0]; ++x) {
    const double dx = (x + 0.5) * res_ - position.x();
    for (long y = lo[1]; y <= hi[1]; ++y) {
      const double dy = (y + 0.5) * res_ - position.y();
      if (dx * dx + dy * dy > r2) continue;
      for (long z = lo[2]; z <= hi[2]; ++z) swept_.insert(pack(x, y, z));
    }
  }
  memo_.clear();
}

void CommittedSafety::clearSwept() {
  swept_.clear();
  memo_.clear();
}

void CommittedSafety::observeUnresolved(const DepthImageView& depth, const float* support,
                                        const PinholeIntrinsics& k, const Eigen::Isometry3d& T_world_camera,
                                        const std::vector<GlassSurface>& known) {
  if (!T_world_camera.matrix().allFinite()) fail("CommittedSafety::observeUnresolved: the pose is not finite");
  if (depth.width != k.width || depth.height != k.height || (!depth.data16 && !depth.data32f))
    fail("CommittedSafety::observeUnresolved: depth is ", depth.width, "x", depth.height,
         " px, the intrinsics ", k.width, "x", k.height, " px (or it has no data)");
  const long stride = depth.row_stride == 0 ? depth.width : depth.row_stride;
  const double inv_scale = depth.data16 ? 1.0 / depth.depth_scale : 1.0;
  // Depth along the optical axis at (u, v) [m], 0 where invalid.
  auto depthAt = [&](int u, int v) {
    const long i = static_cast<long>(v) * stride + u;
    const double d = depth.data16 ? depth.data16[i] * inv_scale : static_cast<double>(depth.data32f[i]);
    return std::isfinite(d) && d > 0 ? d : 0.0;
  };
  auto supportAt = [&](int u, int v) {
    return support ? static_cast<double>(support[static_cast<size_t>(v) * depth.width + u]) : 0.0;
  };
  auto flagged = [&](int u, int v) { return supportAt(u, v) > 0; };
  // Where the ray from the camera along `dir` meets the polygon of `g` (within a voxel) before `length`.
  auto crossing = [&](const GlassSurface& g, const Eigen::Vector3d& from, const Eigen::Vector3d& dir,
                      double length) -> std::optional<double> {
    const double along = g.frame.normal.dot(dir);
    if (std::abs(along) < 1e-9) return std::nullopt;
    const double at = g.frame.normal.dot(g.frame.origin - from) / along;
    if (!(at > 0 && at <= length) || distanceToPolygon(g.polygon, g.frame.to2d(from + at * dir)) > res_)
      return std::nullopt;
    return at;
  };
  const Eigen::Vector3d eye = T_world_camera.translation();
  // A voxel (camera frame `c`) seen through a known opening: what a touch found free.
  auto throughOpening = [&](const Eigen::Vector3d& c) {
    const Eigen::Vector3d w = T_world_camera * c;
    const double length = (w - eye).norm();
    if (length <= 0) return false;
    const Eigen::Vector3d dir = (w - eye) / length;
    return std::any_of(known.begin(), known.end(), [&](const GlassSurface& g) {
      return g.state == SurfaceState::Invalidated && crossing(g, eye, dir, length);
    });
  };
  if (!unresolved_.empty()) {
    const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
    for (auto it = unresolved_.begin(); it != unresolved_.end();) {
      const Eigen::Vector3d c = T_camera_world * centreOf(*it, res_);
      bool release = false;
      if (c.z() > map_.config().min_range) {
        // Pixel centres at integer coordinates (PinholeIntrinsics::backProject).
        const int iu = static_cast<int>(std::floor(k.fx * c.x() / c.z() + k.cx + 0.5));
        const int iv = static_cast<int>(std::floor(k.fy * c.y() / c.z() + k.cy + 0.5));
        if (iu >= 0 && iv >= 0 && iu < k.width && iv < k.height) {
          const double d = depthAt(iu, iv);
          release = d > 0 && c.z() < d - res_ && (!flagged(iu, iv) || throughOpening(c));
        }
      }
      it = release ? unresolved_.erase(it) : std::next(it);
    }
  }
  if (support) {
    const Eigen::Vector3d& origin = eye;
    const Eigen::Matrix3d R = T_world_camera.linear();
    const double max_range = map_.config().max_range;
    const int step = config_.unresolved_pixel_stride;
    for (int v = step / 2; v < k.height; v += step)
      for (int u = step / 2; u < k.width; u += step) {
        if (!flagged(u, v)) continue;
        const Eigen::Vector3d ray_c((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const double d = depthAt(u, v);
        const double length = std::min(max_range, (d > 0 ? d : max_range) * ray_c.norm());
        const Eigen::Vector3d dir = R * ray_c.normalized();
        // A known surface on the way: through an opening (invalidated) the ray shows plain space; any
        // other known glass is itself kept clear of, and only what lies beyond it may be more glass.
        double beyond = 0.0;
        bool opening = false;
        for (const GlassSurface& g : known) {
          const std::optional<double> at = crossing(g, origin, dir, length);
          if (!at) continue;
          if (g.state == SurfaceState::Invalidated) opening = true;
          else beyond = std::max(beyond, *at + res_);
        }
        if (opening) continue;
        const double frame = supportAt(u, v);  // +inf: no frame in view, nothing bounds it
        const double bound = std::isfinite(frame) ? config_.unresolved_near_fraction * frame : 0.0;
        const double near = std::max({beyond, radius_, bound});
        for (double r = near; r <= length; r += 0.5 * res_) {
          const std::uint64_t key = keyOf(origin + r * dir, res_);
          if (!swept_.count(key)) unresolved_.insert(key);
        }
      }
  }
}

bool CommittedSafety::isUnresolved(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return false;
  const std::uint64_t key = keyOf(p, res_);
  return unresolved_.count(key) && !swept_.count(key);
}

bool CommittedSafety::observedFree(long x, long y, long z) const {
  const std::uint64_t key = pack(x, y, z);
  if (swept_.count(key)) return true;
  if (unresolved_.count(key)) return false;
  const auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  const Eigen::Vector3d centre((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
  const bool free = map_.state(centre) == VoxelState::Free;
  memo_.emplace(key, free);
  return free;
}

CommittedSafety::Origin CommittedSafety::origin(const std::vector<GlassSurface>& surfaces,
                                                const Eigen::Vector3d& from) const {
  if (!from.allFinite()) fail("CommittedSafety: the start of a check must be finite");
  Origin o{from, {}};
  o.clearance.reserve(surfaces.size());
  for (const GlassSurface& s : surfaces) {
    // Nearer already: not nearer than now (a hair less, so that the first sample itself passes).
    const double d = distanceToSurfacePolygon(s.frame, s.polygon, from);
    o.clearance.push_back(std::min(surfaceClearance(), d - 1e-9));
  }
  return o;
}

bool CommittedSafety::isSafe(const Eigen::Vector3d& p, const std::vector<GlassSurface>& surfaces, int exempt,
                             std::string* problem, Eigen::Vector3d* unobserved) const {
  return safeAt(p, surfaces, nullptr, exempt, problem, unobserved);
}

bool CommittedSafety::safeAt(const Eigen::Vector3d& p, const std::vector<GlassSurface>& surfaces,
                             const Origin* origin, int exempt, std::string* problem,
                             Eigen::Vector3d* unobserved) const {
  if (!p.allFinite()) {
    if (problem) *problem = "a non-finite position";
    return false;
  }
  if (!map_.isFree(p)) {
    if (problem) *problem = detail::concat("mapped obstacle or bounds at (", p.transpose(), ")");
    return false;
  }
  bool observed = true;
  forSphere(p, observed_radius_, [&](long x, long y, long z) {
    if (observedFree(x, y, z)) return true;
    if (origin) {
      // An unobserved voxel beside the start: the vehicle is there already; it may not come nearer.
      const Eigen::Vector3d c((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
      if ((c - p).squaredNorm() >= (c - origin->position).squaredNorm() - 1e-12) return true;
    }
    observed = false;
    if (unobserved) *unobserved = Eigen::Vector3d((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
    if (problem)
      *problem = detail::concat(unresolved_.count(pack(x, y, z)) ? "unobserved space (unresolved glass) at ("
                                                                 : "unobserved space at (",
                                (x + 0.5) * res_, ", ", (y + 0.5) * res_, ", ", (z + 0.5) * res_, ")");
    return false;
  });
  if (!observed) return false;
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const GlassSurface& s = surfaces[i];
    if (s.id == exempt) continue;
    const double clearance = origin ? origin->clearance[i] : surfaceClearance();
    if (distanceToSurfacePolygon(s.frame, s.polygon, p) < clearance) {
      if (problem)
        *problem = config_.strict_glass
                       ? detail::concat("surface ", s.id, " within ", clearance, " m at (", p.transpose(), ")")
                       : detail::concat("surface ", s.id, " within the vehicle radius at (", p.transpose(), ")");
      return false;
    }
  }
  return true;
}

BackupVerdict CommittedSafety::check(const MinSnapTrajectory& trajectory, double tau_now, double horizon,
                                     const std::vector<GlassSurface>& surfaces, int exempt) const {
  if (trajectory.empty()) fail("CommittedSafety::check: the trajectory is empty");
  if (!std::isfinite(tau_now) || !std::isfinite(horizon) || horizon < 0)
    fail("CommittedSafety::check: tau_now and horizon must be finite, horizon >= 0 (got ", tau_now, ", ",
         horizon, ")");
  memo_.clear();
  BackupVerdict v;
  const double t0 = std::clamp(tau_now, 0.0, trajectory.duration());
  v.commit_time = std::min(trajectory.duration(), t0 + horizon);
  const double dt = config_.sample_step / planning_.limits.max_velocity;
  // Strict only: the default rule checks the start like any sample (and pays nothing for it).
  const std::optional<Origin> from =
      config_.strict_glass ? std::optional<Origin>(origin(surfaces, trajectory.position(t0))) : std::nullopt;
  const Origin* start = from ? &*from : nullptr;
  for (double tau = t0;; tau += dt) {
    const double ts = std::min(tau, v.commit_time);
    const Eigen::Vector3d p = trajectory.position(ts);
    Eigen::Vector3d voxel(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    if (!safeAt(p, surfaces, start, exempt, &v.problem, &voxel)) {
      v.where = p;
      if (voxel.allFinite()) v.unobserved = voxel;
      v.problem = detail::concat("committed piece at t + ", ts - t0, " s: ", v.problem);
      return v;
    }
    if (ts >= v.commit_time) break;
  }
  VehicleState s;
  s.position = trajectory.position(v.commit_time);
  s.velocity = trajectory.velocity(v.commit_time);
  s.acceleration = trajectory.acceleration(v.commit_time);
  s.yaw = trajectory.yaw(v.commit_time);
  const RuleChecker checker(*this, surfaces, from, exempt, map_.bounds());
  StopPlan stop = planStop(s, planning_, &checker, rest_speed_, config_.sample_step);
  v.backup = std::move(stop.trajectory);
  v.safe = stop.verified_free;
  if (!v.safe) {
    v.where = checker.where;
    v.unobserved = checker.unobserved;
    v.problem = "backup from t + " + detail::concat(v.commit_time - t0) + " s: " +
                (checker.problem.empty() ? stop.message : checker.problem);
  }
  return v;
}

StopPlan CommittedSafety::safeStop(const VehicleState& state, const std::vector<GlassSurface>& surfaces,
                                   int exempt) const {
  memo_.clear();
  const RuleChecker checker(*this, surfaces,
                            config_.strict_glass ? std::optional<Origin>(origin(surfaces, state.position))
                                                 : std::nullopt,
                            exempt, map_.bounds());
  return planStop(state, planning_, &checker, rest_speed_, config_.sample_step);
}

// ---------------------------------------------------------------------------------------------------

namespace {

// Coefficients of p(a + s) in s, from those of p(t) (Taylor shift of a degree-7 polynomial).
Eigen::Matrix<double, 3, 8> shifted(const Eigen::Matrix<double, 3, 8>& c, double a) {
  Eigen::Matrix<double, 3, 8> out = Eigen::Matrix<double, 3, 8>::Zero();
  double binom[8][8] = {};
  for (int n = 0; n < 8; ++n) {
    binom[n][0] = 1.0;
    for (int k = 1; k <= n; ++k) binom[n][k] = binom[n - 1][k - 1] + (k < n ? binom[n - 1][k] : 0.0);
  }
  for (int j = 0; j < 8; ++j)
    for (int k = j; k < 8; ++k) out.col(j) += binom[k][j] * std::pow(a, k - j) * c.col(k);
  return out;
}

// `out` gets a yaw profile sampled every ~`interval` from `yaw_at(t)`, unwrapped so that it interpolates
// the short way between samples.
template <typename F>
void sampleYaw(MinSnapTrajectory& out, double interval, F&& yaw_at) {
  const int n = std::max(1, static_cast<int>(std::ceil(out.duration() / interval)));
  const double dt = out.duration() / n;
  std::vector<double> yaw;
  yaw.reserve(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double y = yaw_at(k * dt);
    yaw.push_back(yaw.empty() ? y : yaw.back() + wrapAngle(y - wrapAngle(yaw.back())));
  }
  out.setYaw(YawProfile(dt, std::move(yaw)));
}

}  // namespace

MinSnapTrajectory spliceTrajectory(const MinSnapTrajectory& trajectory, double tau0, double tau1,
                                   const MinSnapTrajectory& tail, double yaw_interval) {
  if (trajectory.empty() || tail.empty()) fail("spliceTrajectory: empty trajectory");
  tau0 = std::clamp(tau0, 0.0, trajectory.duration());
  tau1 = std::clamp(tau1, tau0, trajectory.duration());
  std::vector<PolynomialSegment> pieces;
  constexpr double kMin = 1e-6;  // [s] shorter remnants are dropped (the tail starts there anyway)
  for (size_t i = 0; i < trajectory.segments().size(); ++i) {
    const double s0 = trajectory.segmentStart(i), s1 = s0 + trajectory.segments()[i].duration;
    const double a = std::max(tau0, s0), b = std::min(tau1, s1);
    if (b - a < kMin) continue;
    PolynomialSegment p;
    p.duration = b - a;
    p.coefficients = shifted(trajectory.segments()[i].coefficients, a - s0);
    pieces.push_back(p);
  }
  const double head = tau1 - tau0;
  for (const PolynomialSegment& p : tail.segments()) pieces.push_back(p);
  MinSnapTrajectory out(std::move(pieces));
  sampleYaw(out, yaw_interval, [&](double t) { return t < head ? trajectory.yaw(tau0 + t) : tail.yaw(t - head); });
  return out;
}

namespace {

// Time-optimal rest-to-rest turn by `angle` [rad] (signed, not wrapped) within the yaw limits: a triangle
// or trapezoid rate profile. Returns its duration and the angle turned at t.
struct TurnProfile {
  double duration = 0.0;
  double abs_angle, sign, rate_limit, acc;
  bool triangle;
  TurnProfile(double angle, const DynamicLimits& limits)
      : abs_angle(std::abs(angle)), sign(angle < 0 ? -1.0 : 1.0), rate_limit(limits.max_yaw_rate),
        acc(limits.max_yaw_acceleration) {
    triangle = abs_angle <= rate_limit * rate_limit / acc;
    duration = triangle ? 2.0 * std::sqrt(abs_angle / acc) : abs_angle / rate_limit + rate_limit / acc;
  }
  double operator()(double t) const {
    const double peak = triangle ? std::sqrt(abs_angle * acc) : rate_limit;
    const double ta = peak / acc;
    double d;
    if (t <= ta) {
      d = 0.5 * acc * t * t;
    } else if (t <= duration - ta) {
      d = 0.5 * acc * ta * ta + peak * (t - ta);
    } else {
      const double r = duration - t;
      d = abs_angle - 0.5 * acc * r * r;
    }
    return sign * std::clamp(d, 0.0, abs_angle);
  }
};

PolynomialSegment holdSegment(const Eigen::Vector3d& position, double duration) {
  PolynomialSegment hold;
  hold.duration = duration;
  hold.coefficients.col(0) = position;
  return hold;
}

}  // namespace

MinSnapTrajectory turnFirst(const MinSnapTrajectory& trajectory, double start_yaw, const DynamicLimits& limits,
                            double yaw_interval) {
  if (trajectory.empty()) fail("turnFirst: empty trajectory");
  const TurnProfile turn(wrapAngle(trajectory.yaw(0.0) - start_yaw), limits);
  if (turn.duration < 1e-6) return trajectory;
  std::vector<PolynomialSegment> pieces{holdSegment(trajectory.position(0.0), turn.duration)};
  for (const PolynomialSegment& p : trajectory.segments()) pieces.push_back(p);
  MinSnapTrajectory out(std::move(pieces));
  sampleYaw(out, yaw_interval,
            [&](double t) { return t < turn.duration ? start_yaw + turn(t) : trajectory.yaw(t - turn.duration); });
  return out;
}

MinSnapTrajectory turnOnSpot(const Eigen::Vector3d& position, double start_yaw, double angle,
                             const DynamicLimits& limits, double yaw_interval) {
  if (!position.allFinite() || !std::isfinite(start_yaw) || !std::isfinite(angle))
    fail("turnOnSpot: position, start yaw and angle must be finite (got angle ", angle, " rad)");
  const TurnProfile turn(angle, limits);
  MinSnapTrajectory out({holdSegment(position, std::max(turn.duration, 1e-3))});
  // Sampled finely enough that the unwrapped profile never skips the way round: at most a quarter turn
  // between samples at the largest yaw rate.
  sampleYaw(out, std::min(yaw_interval, 0.5 * M_PI / limits.max_yaw_rate), [&](double t) { return start_yaw + turn(std::min(t, turn.duration)); });
  return out;
}

std::optional<double> firstHeading(const MinSnapTrajectory& trajectory, double min_distance,
                                   double sample_interval) {
  if (!(std::isfinite(min_distance) && min_distance > 0 && std::isfinite(sample_interval) && sample_interval > 0))
    fail("firstHeading: min_distance (", min_distance, " m) and sample_interval (", sample_interval,
         " s) must be finite and > 0");
  if (trajectory.empty()) return std::nullopt;
  const Eigen::Vector3d p0 = trajectory.position(0.0);
  const double dt = sample_interval;
  for (double t = dt;; t += dt) {
    const double ts = std::min(t, trajectory.duration());
    const Eigen::Vector3d d = trajectory.position(ts) - p0;
    if (std::hypot(d.x(), d.y()) >= min_distance) return std::atan2(d.y(), d.x());
    if (ts >= trajectory.duration()) return std::nullopt;
  }
}

}  // namespace glassnav
