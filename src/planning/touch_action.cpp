#include "glassnav/planning/touch_action.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

bool insideWithMargin(const Polygon2& polygon, const Eigen::Vector2d& q, double margin) {
  return contains(polygon, q) && distanceToBoundary(polygon, q) >= margin;
}

// The point nearest `q` on the segment q → centroid that lies inside with the margin (bisection; the
// set of such points along the segment is an interval ending at the centroid for convex polygons).
Eigen::Vector2d clampInside(const Polygon2& polygon, const Eigen::Vector2d& q, double margin) {
  const Eigen::Vector2d c = areaCentroid(polygon);
  if (insideWithMargin(polygon, q, margin)) return q;
  if (!insideWithMargin(polygon, c, margin)) return c;
  double lo = 0.0, hi = 1.0;  // fraction toward the centroid: lo fails, hi succeeds
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (insideWithMargin(polygon, q + mid * (c - q), margin))
      hi = mid;
    else
      lo = mid;
  }
  return q + hi * (c - q);
}

}  // namespace

TouchActionPlanner::TouchActionPlanner(PlanningConfig config) : config_(std::move(config)) {
  config_.validate();
}

Eigen::Isometry3d TouchActionPlanner::bodyPose(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = position;
  return t;
}

TouchAction TouchActionPlanner::prepare(const GlassSurface& surface, const Eigen::Vector3d& vehicle_position,
                                        const std::optional<Eigen::Vector3d>& crossing) const {
  if (!vehicle_position.allFinite()) fail("TouchActionPlanner::prepare: vehicle position must be finite");
  if (!surface.centroid.allFinite() || !surface.normal.allFinite() || surface.normal.norm() < 1e-9)
    fail("TouchActionPlanner::prepare: surface ", surface.id, " has a non-finite centroid or normal");
  if (isDegenerate(surface.polygon))
    fail("TouchActionPlanner::prepare: surface ", surface.id, " has a degenerate polygon (",
         surface.polygon.size(), " vertices)");
  if (crossing && !crossing->allFinite()) fail("TouchActionPlanner::prepare: crossing point must be finite");
  const TouchActionConfig& tc = config_.touch;
  TouchAction a;
  a.surface_id = surface.id;
  a.normal = surface.normalToward(vehicle_position).normalized();
  a.target = surface.centroid;
  if (tc.target == TouchTarget::Crossing && crossing) {
    const Eigen::Vector2d q = clampInside(surface.polygon, surface.frame.to2d(*crossing), tc.crossing_margin);
    a.target = surface.frame.to3d(q);
  }
  const Eigen::Vector2d facing(-a.normal.x(), -a.normal.y());
  const Eigen::Vector2d bearing = (a.target - vehicle_position).head<2>();
  a.yaw = facing.norm() > 1e-6    ? std::atan2(facing.y(), facing.x())
          : bearing.norm() > 1e-6 ? std::atan2(bearing.y(), bearing.x())
                                  : 0.0;
  place(a);
  return a;
}

TouchAction TouchActionPlanner::aimedAt(const TouchAction& action, const Eigen::Vector3d& target) const {
  if (!target.allFinite()) fail("TouchActionPlanner::aimedAt: target must be finite");
  TouchAction a = action;
  a.target = target - (target - action.target).dot(action.normal) * action.normal;
  place(a);
  return a;
}

void TouchActionPlanner::place(TouchAction& a) const {
  const TouchActionConfig& tc = config_.touch;
  a.ready_position = a.target + tc.start_distance * a.normal;
  a.end_position = a.target - tc.end_distance * a.normal;
  a.touch_velocity = -tc.touch_velocity * a.normal;
  a.T_world_body_ready = bodyPose(a.ready_position, a.yaw);
  a.T_world_camera_ready = a.T_world_body_ready * tc.T_body_camera;
}

ReplanResult TouchActionPlanner::planApproach(const TouchAction& action, const VehicleState& current,
                                              Replanner& replanner) const {
  GoalOptions goal;
  goal.velocity = config_.touch.arrive_at_rest ? Eigen::Vector3d::Zero() : action.touch_velocity;
  goal.yaw = action.yaw;
  return replanner.plan(current, action.ready_position, goal);
}

MinSnapTrajectory TouchActionPlanner::planTouch(const TouchAction& action) const {
  const TouchActionConfig& tc = config_.touch;
  // To the action's end: δ_s + δ_e, or less where the navigator ended the segment short (the body may
  // not follow the tips past the plane there).
  const double distance = std::min(tc.start_distance + tc.end_distance,
                                   (action.end_position - action.ready_position).norm() + 1e-9);
  const Eigen::Vector3d direction = -action.normal;
  std::vector<PolynomialSegment> segments;
  Eigen::Vector3d from = action.ready_position;
  double remaining = distance;
  if (tc.arrive_at_rest) {
    // Ramp from rest to v_touch over T_r at half the touch speed on average: a gentle 7th-order blend
    // (TouchActionConfig::ramp_min_duration, ramp_time_factor).
    const double t_ramp = std::max(tc.ramp_min_duration,
                                   tc.ramp_time_factor * tc.touch_velocity / config_.limits.max_acceleration);
    const double d_ramp = std::min(0.5 * tc.touch_velocity * t_ramp, 0.5 * distance);
    EndpointDerivatives end;
    end.velocity = action.touch_velocity;
    const auto ramp = MinSnapTrajectory::solve({from, from + d_ramp * direction},
                                               {2.0 * d_ramp / tc.touch_velocity}, {}, end);
    segments.push_back(ramp.segments().front());
    from += d_ramp * direction;
    remaining -= d_ramp;
  }
  const auto cruise =
      MinSnapTrajectory::constantVelocity(from, action.touch_velocity, remaining / tc.touch_velocity);
  segments.push_back(cruise.segments().front());
  MinSnapTrajectory touch(std::move(segments));
  touch.setYaw(YawProfile::constant(action.yaw, touch.duration()));
  return touch;
}

TrajectoryResult TouchActionPlanner::planReturn(const TouchAction& action,
                                                const VehicleState& stopped) const {
  TrajectoryResult r =
      generateTrajectory({stopped.position, action.ready_position}, {stopped.velocity, stopped.acceleration},
                         {}, config_.limits, config_.time_allocation);
  if (r.ok()) r.trajectory.setYaw(YawProfile::constant(action.yaw, r.trajectory.duration()));
  return r;
}

}  // namespace glassnav
