// Look before moving (docs/NAVIGATION.md, "Flight safety"): at rest with no verified plan because the
// space the plan needs has not been observed, back off until the camera sees it, or turn round on the
// spot once per place, or back along the way the vehicle came.
#include "glassnav/error.hpp"
#include "navigator_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

namespace {

// How much farther away horizontally than `from` the camera must be to see `p` [m] (≤ 0: in view), for
// a point in view within `view` [rad] of the horizontal and a voxel of `resolution` [m].
double backNeeded(const Eigen::Vector3d& p, const Eigen::Vector3d& from, double view, double resolution) {
  const Eigen::Vector3d d = p - from;
  return (std::abs(d.z()) + 0.5 * resolution) / std::tan(view) - std::hypot(d.x(), d.y());
}

// A straight move from `state` to `to` facing `face` [rad] (turning on the spot first), unchecked.
std::optional<MinSnapTrajectory> straightMove(const VehicleState& state, const Eigen::Vector3d& to, double face,
                                              const PlanningConfig& planning) {
  TrajectoryResult tr =
      generateTrajectory({state.position, to}, {}, {}, planning.limits, planning.time_allocation);
  if (!tr.ok()) return std::nullopt;
  tr.trajectory.setYaw(YawProfile::constant(face, tr.trajectory.duration()));
  if (std::abs(wrapAngle(face - state.yaw)) <= 1e-3) return std::move(tr.trajectory);
  return turnFirst(tr.trajectory, state.yaw, planning.limits, planning.yaw_sample_interval);
}

}  // namespace

Navigator::Impl::Vantage Navigator::Impl::findVantage(const VehicleState& state, const Eigen::Vector3d& look,
                                                      double back, double away_heading, double view, double res,
                                                      const std::vector<GlassSurface>& surfaces, double min_back) {
  // Straight away from it first (usually the way it came, swept), then turning off that line: the
  // nearest verified vantage point from which it is in view, else the verified one that sees most.
  const double step = config.safety.look_back_step;
  Vantage best;
  best.to = state.position;
  best.heading = state.yaw;
  // Crept up under unobserved space (stopping short of it each time), the body's sphere reaches into it
  // on any level move: for a look point above, lines a step and down to a body radius lower are tried.
  std::vector<double> drops{0.0};
  if (look.z() > state.position.z())
    for (double drop = step; drop < config.planning.vehicle_radius + step - 1e-9; drop += step)
      drops.push_back(drop);
  std::vector<std::pair<double, double>> lines;  // (turn off the away heading [rad], drop [m])
  for (const double turn : {0.0, M_PI / 4, -M_PI / 4, M_PI / 2, -M_PI / 2, 3 * M_PI / 4, -3 * M_PI / 4})
    for (const double drop : drops) lines.emplace_back(turn, drop);
  for (const auto& [turn, drop] : lines) {
    const Eigen::Vector3d away(std::cos(away_heading + turn), std::sin(away_heading + turn), 0.0);
    for (double s = step; s <= back + 1e-9; s += step) {
      const Eigen::Vector3d to = state.position + s * away - Eigen::Vector3d(0.0, 0.0, drop);
      // Nearer than min_back counts as not far enough back by what is missing.
      const double gap = std::max(backNeeded(look, to, view, res), min_back - s);
      if (gap >= best.gap) continue;
      if (!safety.isSafe(to, surfaces)) break;  // farther along this line crosses it
      const Eigen::Vector3d d = look - to;
      const double face = std::hypot(d.x(), d.y()) > 1e-3 ? std::atan2(d.y(), d.x()) : state.yaw;
      std::optional<MinSnapTrajectory> m = straightMove(state, to, face, config.planning);
      if (!m) continue;
      if (!safety.check(*m, 0.0, m->duration(), surfaces).safe) break;
      best = {std::move(m), s, drop, gap, to, face};
      if (gap <= 0) break;  // in view from here: the nearest such point on this line
    }
    if (best.gap <= 0) break;
  }
  return best;
}

std::optional<Eigen::Vector3d> Navigator::Impl::blindEntry(const MinSnapTrajectory& trajectory) const {
  // The whole plan as if committed (unobserved voxels beside the start fail only nearer to them), glass
  // left out: the first unobserved voxel it needs, and where.
  const BackupVerdict v = safety.check(trajectory, 0.0, trajectory.duration(), {});
  if (v.safe || !v.unobserved) return std::nullopt;
  const double view = config.safety.view_fraction * std::atan(0.5 * intrinsics.height / intrinsics.fy);
  const double res = vmap.config().resolution;
  const double step = config.safety.sample_step;
  const double dt = step / config.planning.limits.max_velocity;
  for (double tau = 0.0; tau <= trajectory.duration() + dt; tau += dt) {
    const Eigen::Vector3d q = trajectory.position(std::min(tau, trajectory.duration()));
    if (backNeeded(*v.unobserved, q, view, res) <= 0.0) return std::nullopt;  // in view on the way
    if ((q - v.where).norm() <= step) break;  // reached the sample that needs it
  }
  return v.unobserved;
}

bool Navigator::Impl::lookBack(double t, const VehicleState& state, const Eigen::Vector3d& where,
                               const std::optional<Eigen::Vector3d>& target, const std::string& why) {
  const CommittedSafetyConfig& sc = config.safety;
  if (!sc.enabled || state.velocity.norm() >= config.rest_speed) return false;
  const double view = sc.view_fraction * std::atan(0.5 * intrinsics.height / intrinsics.fy);
  const double res = vmap.config().resolution;
  // A climb or descent to a target out of view is seen whole from far enough back: otherwise each
  // look-back shows only the next voxels of the column, and the vehicle creeps up it.
  Eigen::Vector3d look = where;
  if (target && backNeeded(*target, state.position, view, res) > backNeeded(where, state.position, view, res))
    look = *target;
  // Unresolved glass is in view already, and so is glass that bounded the last reading toward `where`
  // short of it (its mask rejected: too little of its frame in view). What the detector lacks is the
  // frame, seen from farther back.
  const double min_back = safety.isUnresolved(where) || behindGlass(where) ? sc.glass_look_back : 0.0;
  const double back = std::clamp(std::max(backNeeded(look, state.position, view, res), min_back),
                                 sc.look_back_min, sc.look_back_max);
  const double away_heading = [&] {
    const Eigen::Vector3d d = state.position - look;
    return std::hypot(d.x(), d.y()) > 1e-3 ? std::atan2(d.y(), d.x()) : state.yaw + M_PI;
  }();
  const std::vector<GlassSurface> surfaces = ruleSurfaces(state.position);
  Vantage best = findVantage(state, look, back, away_heading, view, res, surfaces, min_back);
  // Not as far back as the camera needs, because nothing round the body has been seen (at take-off, or
  // after a climb): look round first, once per place. A turn on the spot sweeps no new space.
  const bool scanned = std::any_of(scanned_at.begin(), scanned_at.end(), [&](const Eigen::Vector3d& p) {
    return (p - state.position).norm() < sc.look_around_spacing;
  });
  if (best.gap > 0 && !scanned) {
    scanned_at.push_back(state.position);
    ++stats.look_arounds;
    setTrajectory(turnOnSpot(state.position, state.yaw, 2.0 * M_PI, config.planning.limits,
                             config.planning.yaw_sample_interval),
                  t, NavigatorMode::Following,
                  why + "; turning a full circle on the spot to observe the space round the body");
    backup = {flight.version(), flight.trajectory()->duration(), holdTrajectory(state.position, state.yaw)};
    return true;
  }
  if (!best.move) {
    // Nowhere to move beside it (e.g. sunk a little below the take-off space, with the unseen floor
    // under the body): back along the way it came, which the body swept, toward where it could move.
    for (auto it = came_from.rbegin(); it != came_from.rend() && !best.move; ++it) {
      if ((*it - state.position).norm() < sc.trail_min_move) continue;
      std::optional<MinSnapTrajectory> m = straightMove(state, *it, state.yaw, config.planning);
      if (!m || !safety.check(*m, 0.0, m->duration(), surfaces).safe) continue;
      best = {std::move(m), (*it - state.position).norm(), 0.0, best.gap, *it, state.yaw};
    }
  }
  if (!best.move) return false;
  ++stats.look_backs;
  setTrajectory(std::move(*best.move), t, NavigatorMode::Following,
                detail::concat(why, "; backing off ", best.moved,
                               best.drop > 0 ? detail::concat(" m and ", best.drop, " m down") : std::string(" m"),
                               " to look at the unobserved space at (", look.transpose(), ")"));
  backup = {flight.version(), flight.trajectory()->duration(), holdTrajectory(best.to, best.heading)};
  return true;
}

}  // namespace glassnav
