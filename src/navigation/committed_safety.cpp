#include "glassnav/navigation/committed_safety.hpp"

#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon.hpp"
#include "glassnav/navigation/surface_obstacles.hpp"
#include "voxel_keys.hpp"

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
  require(std::isfinite(touch_corridor_radius) && touch_corridor_radius >= 0 && touch_corridor_radius <= 2.0,
          "CommittedSafetyConfig.touch_corridor_radius", touch_corridor_radius, "must be in [0, 2] m");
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
  require(std::isfinite(seen_through_depth) && seen_through_depth >= 0 && seen_through_depth <= 10.0,
          "CommittedSafetyConfig.seen_through_depth", seen_through_depth, "must be in [0, 10] m");
  require(seen_through_max_voxels >= 0 && seen_through_max_voxels <= 10000000,
          "CommittedSafetyConfig.seen_through_max_voxels", seen_through_max_voxels, "must be in [0, 1e7]");
  require(std::isfinite(unresolved_near_fraction) && unresolved_near_fraction >= 0 &&
              unresolved_near_fraction <= 1,
          "CommittedSafetyConfig.unresolved_near_fraction", unresolved_near_fraction, "must be in [0, 1]");
  require(std::isfinite(tip_obstacle_clearance) && tip_obstacle_clearance >= 0 &&
              tip_obstacle_clearance <= 1.0,
          "CommittedSafetyConfig.tip_obstacle_clearance", tip_obstacle_clearance, "must be in [0, 1] m");
  require(std::isfinite(glass_look_back) && glass_look_back >= 0 && glass_look_back <= 20.0,
          "CommittedSafetyConfig.glass_look_back", glass_look_back, "must be in [0, 20] m");
  require(veer_angles.size() <= 8, "CommittedSafetyConfig.veer_angles", veer_angles.size(),
          "angles: at most 8 (each tries up to 16 braking candidates per side)");
  for (const double a : veer_angles)
    require(std::isfinite(a) && a > 0 && a <= M_PI / 2, "CommittedSafetyConfig.veer_angles", a,
            "must be in (0, pi/2] rad");
}

// The rule as a CollisionChecker, so that planStop picks the first braking candidate it verifies.
class RuleChecker final : public CollisionChecker {
 public:
  RuleChecker(const CommittedSafety& rule, const std::vector<GlassSurface>& surfaces,
              std::optional<CommittedSafety::Origin> origin, const Exemption& exempt, AxisAlignedBox bounds,
              std::optional<CommittedSafety::TipCheck> tips = std::nullopt)
      : rule_(rule),
        surfaces_(surfaces),
        origin_(std::move(origin)),
        tips_(std::move(tips)),
        exempt_(exempt),
        bounds_(bounds) {}
  // The rule for a stop from `state` (safeStop, veeringStop): its start, and the tips at its yaw.
  static RuleChecker forStop(const CommittedSafety& rule, const VehicleState& state,
                             const std::vector<GlassSurface>& surfaces, const Exemption& exempt) {
    rule.memo_.clear();
    return RuleChecker(
        rule, surfaces, rule.startOf(surfaces, state.position), exempt, rule.map_.bounds(),
        rule.tipsMatter(state.velocity) ? rule.tipStart(surfaces, state.position, state.yaw) : std::nullopt);
  }
  // Keeps the first failure (for logs); later ones are only counted as not free.
  bool isFree(const Eigen::Vector3d& p) const override {
    const bool first = problem.empty();
    Eigen::Vector3d voxel;
    const CommittedSafety::Origin* start = origin_ ? &*origin_ : nullptr;
    if (rule_.safeAt(p, surfaces_, start, exempt_, first ? &problem : nullptr, first ? &voxel : nullptr) &&
        (!tips_ || rule_.tipsSafe(p, tips_->yaw, surfaces_, *tips_, exempt_, first ? &problem : nullptr)))
      return true;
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
  std::optional<CommittedSafety::TipCheck> tips_;  // with tips, at the stop's fixed yaw
  Exemption exempt_;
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
  navigation_detail::forVoxelSphere(p, radius + 0.5 * res_, res_, std::forward<F>(visit));
}

void CommittedSafety::markSwept(const Eigen::Vector3d& position) {
  markFree(position, radius_);
}

void CommittedSafety::markFree(const Eigen::Vector3d& position, double radius) {
  if (!position.allFinite() || !std::isfinite(radius) || radius < 0)
    fail("CommittedSafety::markFree: position and radius must be finite, radius >= 0 (got ", radius, ")");
  forSphere(position, radius, [&](long x, long y, long z) {
    swept_.insert(navigation_detail::pack(x, y, z));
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
      for (long z = lo[2]; z <= hi[2]; ++z) swept_.insert(navigation_detail::pack(x, y, z));
    }
  }
  memo_.clear();
}

void CommittedSafety::markObserved(const std::unordered_set<std::uint64_t>& keys) {
  swept_.insert(keys.begin(), keys.end());
  memo_.clear();
}

void CommittedSafety::clearSwept() {
  swept_.clear();
  memo_.clear();
}

bool CommittedSafety::observedFree(long x, long y, long z) const {
  const std::uint64_t key = navigation_detail::pack(x, y, z);
  if (swept_.count(key)) return true;
  if (unresolved_.count(key)) return false;
  const auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  const Eigen::Vector3d centre((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
  const bool free = map_.state(centre) == VoxelState::Free;
  memo_.emplace(key, free);
  return free;
}

std::optional<CommittedSafety::Origin> CommittedSafety::startOf(const std::vector<GlassSurface>& surfaces,
                                                                const Eigen::Vector3d& from) const {
  // With glass_bounds_depth the space across a pane the vehicle has just touched (or stopped at) stays
  // unobserved, and the body's sphere there reaches into it: the vehicle may leave it, never come
  // nearer; the same holds for a surface it is already within surfaceClearance() of (it touched it, or
  // the surface grew or moved with new detections).
  if (keepsOrigin()) return origin(surfaces, from);
  return std::nullopt;  // the default rule checks the start like any sample (and pays nothing for it)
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

void CommittedSafety::setTips(std::vector<Eigen::Vector3d> tips_body) {
  for (const Eigen::Vector3d& t : tips_body)
    if (!t.allFinite()) fail("CommittedSafety::setTips: a tip is not finite (", t.transpose(), ")");
  tips_ = std::move(tips_body);
}

namespace {

Eigen::Vector3d tipAt(const Eigen::Vector3d& p, double yaw, const Eigen::Vector3d& tip) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return p + Eigen::Vector3d(c * tip.x() - s * tip.y(), s * tip.x() + c * tip.y(), tip.z());
}

}  // namespace

std::optional<CommittedSafety::TipCheck> CommittedSafety::tipStart(const std::vector<GlassSurface>& surfaces,
                                                                   const Eigen::Vector3d& from,
                                                                   double yaw) const {
  if (tips_.empty() || !std::isfinite(yaw) || !from.allFinite()) return std::nullopt;
  TipCheck t;
  t.yaw = yaw;
  t.clearance.reserve(surfaces.size());
  for (const GlassSurface& s : surfaces) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& tip : tips_)
      nearest = std::min(nearest, distanceToSurfacePolygon(s.frame, s.polygon, tipAt(from, yaw, tip)));
    t.clearance.push_back(std::min(config_.surface_margin, nearest - 1e-9));
  }
  const double keep = config_.tip_obstacle_clearance;
  for (const Eigen::Vector3d& tip : tips_)
    t.obstacle_clearance.push_back(
        keep > 0 ? std::min(keep, map_.nearestOccupied(tipAt(from, yaw, tip), keep) - 1e-9) : 0.0);
  return t;
}

bool CommittedSafety::tipsSafe(const Eigen::Vector3d& p, double yaw,
                               const std::vector<GlassSurface>& surfaces, const TipCheck& tips,
                               const Exemption& exempt, std::string* problem) const {
  for (size_t i = 0; i < surfaces.size() && i < tips.clearance.size(); ++i) {
    const GlassSurface& s = surfaces[i];
    if (exempts(exempt, s.id, p)) continue;
    for (const Eigen::Vector3d& tip : tips_) {
      const Eigen::Vector3d w = tipAt(p, yaw, tip);
      if (nearerThanSurfacePolygon(s.frame, s.polygon, w, tips.clearance[i])) {
        if (problem)
          *problem = detail::concat("a module tip within ", tips.clearance[i], " m of surface ", s.id,
                                    " at (", w.transpose(), ")");
        return false;
      }
    }
  }
  for (size_t k = 0; k < tips_.size() && k < tips.obstacle_clearance.size(); ++k) {
    const double keep = tips.obstacle_clearance[k];
    if (!(keep > 0)) continue;
    const Eigen::Vector3d w = tipAt(p, yaw, tips_[k]);
    if (map_.nearestOccupied(w, keep) < keep) {
      if (problem)
        *problem =
            detail::concat("a module tip within ", keep, " m of a mapped obstacle at (", w.transpose(), ")");
      return false;
    }
  }
  return true;
}

int CommittedSafety::exemptAt(const Exemption& exempt, const Eigen::Vector3d& p) const {
  if (exempt.id < 0 || !exempt.line) return exempt.id;
  // Distance from p to the segment from → to.
  const Eigen::Vector3d d = exempt.line->to - exempt.line->from;
  const double len2 = d.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - exempt.line->from).dot(d) / len2, 0.0, 1.0) : 0.0;
  const double r = config_.touch_corridor_radius;
  return (exempt.line->from + u * d - p).squaredNorm() <= r * r ? exempt.id : -1;
}

bool CommittedSafety::exempts(const Exemption& exempt, int id, const Eigen::Vector3d& p) const {
  return exempt.names(id) && exemptAt(exempt, p) >= 0;
}

bool CommittedSafety::isSafe(const Eigen::Vector3d& p, const std::vector<GlassSurface>& surfaces,
                             const Exemption& exempt,
                             std::string* problem, Eigen::Vector3d* unobserved) const {
  return safeAt(p, surfaces, nullptr, exempt, problem, unobserved);
}

bool CommittedSafety::safeAt(const Eigen::Vector3d& p, const std::vector<GlassSurface>& surfaces,
                             const Origin* origin, const Exemption& exemption, std::string* problem,
                             Eigen::Vector3d* unobserved) const {
  const int exempt = exemptAt(exemption, p);
  if (!p.allFinite()) {
    if (problem) *problem = "a non-finite position";
    return false;
  }
  if (!map_.isFree(p)) {
    if (problem) *problem = detail::concat("mapped obstacle or bounds at (", p.transpose(), ")");
    return false;
  }
  // Unobserved space across the exempt target's plane: unresolved glass (strict: "more glass may stand
  // behind it") and, with glass_bounds_depth, space seen only through the target. While the body's
  // centre is short of the plane, whatever stands behind the target is met by the touch's modules first,
  // as the target is (their tips lead the body along the touch), and a touch of an opening must reach
  // the plane to find it open. Once past the plane what lies ahead is not exempt.
  const GlassSurface* target = nullptr;
  double target_side = 0.0;
  if (exempt >= 0 && (!unresolved_.empty() || config_.glass_bounds_depth))
    for (const GlassSurface& s : surfaces)
      if (s.id == exempt) {
        const double d = s.frame.normal.dot(p - s.frame.origin);
        if (d != 0.0) target = &s, target_side = d;
      }
  const double straddle = config_.glass_bounds_depth ? 0.5 * std::sqrt(3.0) * res_ : 0.0;
  // What depth showed through the target: met only once the touch has found it open.
  const std::unordered_set<std::uint64_t>* through = nullptr;
  if (target && seen_through_)
    if (const auto it = seen_through_->find(exempt); it != seen_through_->end()) through = &it->second;
  bool observed = true;
  forSphere(p, observed_radius_, [&](long x, long y, long z) {
    if (observedFree(x, y, z)) return true;
    if (through && through->count(navigation_detail::pack(x, y, z))) return true;
    if (target && (config_.glass_bounds_depth || unresolved_.count(navigation_detail::pack(x, y, z)))) {
      const Eigen::Vector3d c((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
      // Across the plane, or holding it (the modules meet what stands there first).
      if (target->frame.normal.dot(c - target->frame.origin) * std::copysign(1.0, target_side) < straddle)
        return true;
    }
    if (origin) {
      // An unobserved voxel beside the start: the vehicle is there already; it may not come nearer.
      const Eigen::Vector3d c((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
      if ((c - p).squaredNorm() >= (c - origin->position).squaredNorm() - 1e-12) return true;
    }
    observed = false;
    if (unobserved) *unobserved = Eigen::Vector3d((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
    if (problem) {
      const bool glass = unresolved_.count(navigation_detail::pack(x, y, z)) > 0;
      *problem = detail::concat(glass ? "unobserved space (unresolved glass) at (" : "unobserved space at (",
                                (x + 0.5) * res_, ", ", (y + 0.5) * res_, ", ", (z + 0.5) * res_, ")");
    }
    return false;
  });
  if (!observed) return false;
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const GlassSurface& s = surfaces[i];
    if (exempt >= 0 && exemption.names(s.id)) continue;
    const double clearance = origin ? origin->clearance[i] : surfaceClearance();
    if (nearerThanSurfacePolygon(s.frame, s.polygon, p, clearance)) {
      if (problem) *problem = detail::concat("surface ", s.id, " within ", clearance, " m at (", p.transpose(), ")");
      return false;
    }
  }
  return true;
}

BackupVerdict CommittedSafety::check(const MinSnapTrajectory& trajectory, double tau_now, double horizon,
                                     const std::vector<GlassSurface>& surfaces,
                                     const Exemption& exempt) const {
  if (trajectory.empty()) fail("CommittedSafety::check: the trajectory is empty");
  if (!std::isfinite(tau_now) || !std::isfinite(horizon) || horizon < 0)
    fail("CommittedSafety::check: tau_now and horizon must be finite, horizon >= 0 (got ", tau_now, ", ",
         horizon, ")");
  memo_.clear();
  BackupVerdict v;
  const double t0 = std::clamp(tau_now, 0.0, trajectory.duration());
  v.commit_time = std::min(trajectory.duration(), t0 + horizon);
  const double dt = config_.sample_step / planning_.limits.max_velocity;
  const std::optional<Origin> from = startOf(surfaces, trajectory.position(t0));
  const Origin* start = from ? &*from : nullptr;
  // The tips only where the trajectory says where the body faces.
  const bool yawed = trajectory.yawProfile().has_value();
  const std::optional<TipCheck> tips =
      yawed ? tipStart(surfaces, trajectory.position(t0), trajectory.yaw(t0)) : std::nullopt;
  for (double tau = t0;; tau += dt) {
    const double ts = std::min(tau, v.commit_time);
    const Eigen::Vector3d p = trajectory.position(ts);
    Eigen::Vector3d voxel(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    if (!safeAt(p, surfaces, start, exempt, &v.problem, &voxel) ||
        (tips && tipsMatter(trajectory.velocity(ts)) &&
         !tipsSafe(p, trajectory.yaw(ts), surfaces, *tips, exempt, &v.problem))) {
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
  // planStop's checker sees positions only: the tips along the whole braking path, from above v_touch.
  std::optional<TipCheck> stop_tips = tipsMatter(s.velocity) ? tips : std::nullopt;
  if (stop_tips) stop_tips->yaw = s.yaw;
  const RuleChecker checker(*this, surfaces, from, exempt, map_.bounds(), stop_tips);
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
                                   const Exemption& exempt) const {
  const RuleChecker checker = RuleChecker::forStop(*this, state, surfaces, exempt);
  return planStop(state, planning_, &checker, rest_speed_, config_.sample_step);
}

std::optional<StopPlan> CommittedSafety::veeringStop(const VehicleState& state,
                                                    const std::vector<GlassSurface>& surfaces,
                                                    const Exemption& exempt) const {
  const RuleChecker checker = RuleChecker::forStop(*this, state, surfaces, exempt);
  return planVeeringStop(state, planning_, checker, config_.veer_angles, rest_speed_, config_.sample_step);
}

}  // namespace glassnav
