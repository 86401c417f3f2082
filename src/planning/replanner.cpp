#include "glassnav/planning/replanner.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

// A waypoint of the min-snap problem and where it lies on the A* path (fractional between nodes).
struct Anchor {
  Eigen::Vector3d point;
  double path_index;
};

// Throws glassnav::Error naming the first non-finite input.
void checkFinite(const VehicleState& start, const std::vector<Eigen::Vector3d>& goals,
                 const GoalOptions& options) {
  if (goals.empty()) fail("Replanner::planThrough: needs at least one goal");
  if (!start.position.allFinite() || !start.velocity.allFinite() || !start.acceleration.allFinite() ||
      !std::isfinite(start.yaw) || !std::isfinite(start.yaw_rate))
    fail("Replanner: start state must be finite");
  for (size_t i = 0; i < goals.size(); ++i)
    if (!goals[i].allFinite()) fail("Replanner: goal ", i, " is not finite");
  if (!options.velocity.allFinite() || (options.yaw && !std::isfinite(*options.yaw)))
    fail("Replanner: goal velocity and yaw must be finite");
}

// A* from the start through every goal in turn: appends each leg to r.path and its line-of-sight
// anchors to `anchors`. False (r.status and r.message set) where a leg has no path.
bool searchLegs(PathSearch& search, const CollisionChecker& checker, double step,
                const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& goals, ReplanResult& r,
                std::vector<Anchor>& anchors) {
  Eigen::Vector3d from = start;
  for (size_t i = 0; i < goals.size(); ++i) {
    const PathSearchResult s = search.search(checker, from, goals[i]);
    r.expansions += s.expansions;
    if (!s.ok()) {
      // A blocked start of a later leg is the previous goal.
      r.status = (i > 0 && s.status == PlanStatus::StartBlocked) ? PlanStatus::GoalBlocked : s.status;
      r.message = goals.size() > 1 ? detail::concat("leg ", i, ": ", s.message) : s.message;
      return false;
    }
    const size_t offset = r.path.empty() ? 0 : r.path.size() - 1;
    r.path.insert(r.path.end(), s.path.begin() + (r.path.empty() ? 0 : 1), s.path.end());
    for (size_t k : prunePath(checker, s.path, step))
      if (anchors.empty() || k > 0) anchors.push_back({s.path[k], static_cast<double>(offset + k)});
    from = goals[i];
  }
  return true;
}

std::vector<Eigen::Vector3d> anchorPoints(const std::vector<Anchor>& anchors) {
  std::vector<Eigen::Vector3d> points;
  for (const auto& a : anchors) points.push_back(a.point);
  return points;
}

// The anchor inserted between a and b when their leg collides: the A* node halfway along the path
// between them, or the chord's midpoint where they are adjacent nodes.
Anchor midAnchor(const Anchor& a, const Anchor& b, const std::vector<Eigen::Vector3d>& path) {
  if (b.path_index - a.path_index >= 2.0) {
    const auto k = static_cast<size_t>(std::lround(0.5 * (a.path_index + b.path_index)));
    return {path[k], static_cast<double>(k)};
  }
  return {0.5 * (a.point + b.point), 0.5 * (a.path_index + b.path_index)};
}

}  // namespace

Replanner::Replanner(const CollisionChecker& checker, PlanningConfig config)
    : checker_(checker), config_(std::move(config)), search_((config_.validate(), config_.search)) {}

ReplanResult Replanner::plan(const VehicleState& start, const Eigen::Vector3d& goal,
                             const GoalOptions& options) {
  return planThrough(start, {goal}, options);
}

std::optional<double> Replanner::firstCollision(const MinSnapTrajectory& trajectory, double t_begin) const {
  if (trajectory.empty()) return std::nullopt;
  const double dt = config_.search.check_step / config_.limits.max_velocity;
  const double end = trajectory.duration();
  for (double t = std::max(0.0, t_begin);; t += dt) {
    const double ts = std::min(t, end);
    if (!checker_.isFree(trajectory.position(ts))) return ts;
    if (ts >= end) return std::nullopt;
  }
}

std::optional<TrajectoryResult> Replanner::stopAndGo(const std::vector<Eigen::Vector3d>& points,
                                                    const EndpointDerivatives& begin,
                                                    const EndpointDerivatives& finish, int& evaluations) const {
  // Coming to rest at every waypoint keeps each leg on its straight, collision-free A* chord (a
  // rest-to-rest minimum-snap leg is a monotone motion along it); only the first leg, which starts with
  // the vehicle's velocity, and the last, which ends with the goal velocity, can leave it: they are
  // checked like any trajectory.
  std::vector<PolynomialSegment> segments;
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    if ((points[i + 1] - points[i]).norm() < 1e-6) continue;
    const EndpointDerivatives from = segments.empty() ? begin : EndpointDerivatives{};
    const EndpointDerivatives to = i + 2 == points.size() ? finish : EndpointDerivatives{};
    const TrajectoryResult leg =
        generateTrajectory({points[i], points[i + 1]}, from, to, config_.limits, config_.time_allocation);
    evaluations += leg.evaluations;
    if (!leg.ok()) return std::nullopt;
    segments.insert(segments.end(), leg.trajectory.segments().begin(), leg.trajectory.segments().end());
  }
  if (segments.empty()) return std::nullopt;
  TrajectoryResult out;
  out.status = PlanStatus::Ok;
  out.trajectory = MinSnapTrajectory(std::move(segments));
  if (firstCollision(out.trajectory)) return std::nullopt;
  return out;
}

ReplanResult Replanner::planThrough(const VehicleState& start, const std::vector<Eigen::Vector3d>& goals,
                                    const GoalOptions& options) {
  checkFinite(start, goals, options);
  ReplanResult r;
  std::vector<Anchor> anchors;
  if (!searchLegs(search_, checker_, config_.search.check_step, start.position, goals, r, anchors)) return r;

  const EndpointDerivatives begin{start.velocity, start.acceleration};
  const EndpointDerivatives finish{options.velocity, Eigen::Vector3d::Zero()};
  for (int attempt = 0;; ++attempt) {
    const std::vector<Eigen::Vector3d> points = anchorPoints(anchors);
    const TrajectoryResult tr =
        generateTrajectory(points, begin, finish, config_.limits, config_.time_allocation);
    r.evaluations += tr.evaluations;
    if (!tr.ok()) {
      r.status = PlanStatus::Infeasible;
      r.message = tr.message;
      return r;
    }
    r.trajectory = tr.trajectory;
    r.waypoints = tr.waypoints;
    r.max_velocity = tr.max_velocity;
    r.max_acceleration = tr.max_acceleration;
    const auto hit = firstCollision(tr.trajectory);
    if (!hit) {
      r.status = PlanStatus::Ok;
      break;
    }
    if (attempt >= config_.search.max_insertions) {
      std::vector<Eigen::Vector3d> stops = anchorPoints(anchors);
      if (auto fallback = config_.search.stop_and_go ? stopAndGo(stops, begin, finish, r.evaluations)
                                                     : std::nullopt) {
        r.trajectory = std::move(fallback->trajectory);
        r.waypoints = std::move(stops);
        r.max_velocity = r.trajectory.maxVelocity();
        r.max_acceleration = r.trajectory.maxAcceleration();
        r.stop_and_go = true;
        r.status = PlanStatus::Ok;
        break;
      }
      r.status = PlanStatus::InCollision;
      r.collision_time = hit;
      r.message = detail::concat("trajectory still collides at t = ", *hit, " s after ", r.insertions,
                                 " waypoint insertions (and stopping at every waypoint)");
      break;
    }
    const size_t leg = static_cast<size_t>(tr.leg_of_segment.at(tr.trajectory.locate(*hit).first));
    anchors.insert(anchors.begin() + static_cast<long>(leg) + 1,
                   midAnchor(anchors[leg], anchors[leg + 1], r.path));
    ++r.insertions;
  }
  r.trajectory.setYaw(planYaw(r.trajectory, start.yaw, start.yaw_rate, options.yaw, config_));
  return r;
}

}  // namespace glassnav
