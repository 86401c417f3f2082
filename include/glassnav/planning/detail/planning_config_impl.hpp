#pragma once
// Definitions of planning_config.hpp, included at its end (header-only: glassnav::min_snap).

#include "glassnav/planning/planning_config.hpp"

#include "glassnav/error.hpp"

#include <cmath>

namespace glassnav {

namespace detail {
inline bool positive(double v) {
  return std::isfinite(v) && v > 0;
}
}  // namespace detail

inline const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::Ok:
      return "ok";
    case PlanStatus::NoPath:
      return "no_path";
    case PlanStatus::StartBlocked:
      return "start_blocked";
    case PlanStatus::GoalBlocked:
      return "goal_blocked";
    case PlanStatus::OutOfBounds:
      return "out_of_bounds";
    case PlanStatus::Infeasible:
      return "infeasible";
    case PlanStatus::InCollision:
      return "in_collision";
  }
  return "unknown";
}

inline void DynamicLimits::validate() const {
  require(detail::positive(max_velocity), "DynamicLimits.max_velocity", max_velocity,
          "must be finite and > 0 m/s");
  require(detail::positive(max_acceleration), "DynamicLimits.max_acceleration", max_acceleration,
          "must be finite and > 0 m/s^2");
  require(detail::positive(max_yaw_rate), "DynamicLimits.max_yaw_rate", max_yaw_rate,
          "must be finite and > 0 rad/s");
  require(detail::positive(max_yaw_acceleration), "DynamicLimits.max_yaw_acceleration", max_yaw_acceleration,
          "must be finite and > 0 rad/s^2");
}

inline void TimeAllocationConfig::validate() const {
  require(detail::positive(max_segment_length), "TimeAllocationConfig.max_segment_length", max_segment_length,
          "must be finite and > 0 m");
  require(detail::positive(time_weight), "TimeAllocationConfig.time_weight", time_weight,
          "must be finite and > 0 m^2/s^8");
  require(std::isfinite(trapezoid_acceleration_fraction) && trapezoid_acceleration_fraction > 0 &&
              trapezoid_acceleration_fraction <= 1,
          "TimeAllocationConfig.trapezoid_acceleration_fraction", trapezoid_acceleration_fraction,
          "must be in (0, 1]");
  require(max_evaluations >= 1, "TimeAllocationConfig.max_evaluations", max_evaluations, "must be >= 1");
  require(detail::positive(relative_tolerance), "TimeAllocationConfig.relative_tolerance", relative_tolerance,
          "must be finite and > 0");
  require(refine_samples_per_segment >= 2, "TimeAllocationConfig.refine_samples_per_segment",
          refine_samples_per_segment, "must be >= 2");
  require(detail::positive(check_interval), "TimeAllocationConfig.check_interval", check_interval,
          "must be finite and > 0 s");
  require(detail::positive(min_segment_duration), "TimeAllocationConfig.min_segment_duration",
          min_segment_duration, "must be finite and > 0 s");
  require(max_scaling_iterations >= 1, "TimeAllocationConfig.max_scaling_iterations", max_scaling_iterations,
          "must be >= 1");
  require(std::isfinite(max_time_scale) && max_time_scale > 1, "TimeAllocationConfig.max_time_scale",
          max_time_scale, "must be finite and > 1");
  require(std::isfinite(corner_speed_fraction) && corner_speed_fraction > 0 && corner_speed_fraction <= 1,
          "TimeAllocationConfig.corner_speed_fraction", corner_speed_fraction, "must be in (0, 1]");
  require(detail::positive(refine_log_range), "TimeAllocationConfig.refine_log_range", refine_log_range,
          "must be finite and > 0");
  require(detail::positive(refine_initial_step) && refine_initial_step <= refine_log_range,
          "TimeAllocationConfig.refine_initial_step", refine_initial_step,
          "must be in (0, refine_log_range]");
}

inline void PathSearchConfig::validate() const {
  require(detail::positive(resolution), "PathSearchConfig.resolution", resolution,
          "must be finite and > 0 m");
  require(coarse_factor >= 1 && coarse_factor <= 16, "PathSearchConfig.coarse_factor", coarse_factor,
          "must be in [1, 16]");
  require(std::isfinite(heuristic_weight) && heuristic_weight >= 1.0, "PathSearchConfig.heuristic_weight",
          heuristic_weight, "must be finite and >= 1");
  require(max_expansions >= 1, "PathSearchConfig.max_expansions", max_expansions, "must be >= 1");
  // Cells are indexed with 32 bits (parents, the open list, coordinates).
  require(max_cells >= 8 && max_cells <= 2147483647L, "PathSearchConfig.max_cells", max_cells,
          "must be in [8, 2^31 - 1]");
  require(std::isfinite(region_margin) && region_margin >= 0, "PathSearchConfig.region_margin", region_margin,
          "must be finite and >= 0 m");
  require(detail::positive(check_step), "PathSearchConfig.check_step", check_step,
          "must be finite and > 0 m");
  require(max_insertions >= 0, "PathSearchConfig.max_insertions", max_insertions, "must be >= 0");
  require(max_step_repairs >= 0, "PathSearchConfig.max_step_repairs", max_step_repairs, "must be >= 0");
}

inline Eigen::Isometry3d TouchActionConfig::defaultBodyCamera() {
  Eigen::Matrix3d r;
  // Columns: the camera's x (right), y (down), z (optical axis) in body coordinates.
  r.col(0) = -Eigen::Vector3d::UnitY();
  r.col(1) = -Eigen::Vector3d::UnitZ();
  r.col(2) = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(0.1, 0.0, 0.0);
  return t;
}

inline void TouchActionConfig::validate() const {
  require(detail::positive(start_distance), "TouchActionConfig.start_distance", start_distance,
          "(delta_s) must be finite and > 0 m");
  require(detail::positive(end_distance), "TouchActionConfig.end_distance", end_distance,
          "(delta_e) must be finite and > 0 m");
  require(detail::positive(touch_velocity), "TouchActionConfig.touch_velocity", touch_velocity,
          "(v_touch) must be finite and > 0 m/s");
  require(std::isfinite(crossing_margin) && crossing_margin >= 0, "TouchActionConfig.crossing_margin",
          crossing_margin, "must be finite and >= 0 m");
  require(detail::positive(ramp_min_duration), "TouchActionConfig.ramp_min_duration", ramp_min_duration,
          "must be finite and > 0 s");
  require(detail::positive(ramp_time_factor), "TouchActionConfig.ramp_time_factor", ramp_time_factor,
          "must be finite and > 0");
  const Eigen::Matrix3d r = T_body_camera.linear();
  require(T_body_camera.matrix().allFinite() &&
              (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 && r.determinant() > 0,
          "TouchActionConfig.T_body_camera", "(matrix)", "must be a finite rigid transform");
}

inline void BrakingConfig::validate() const {
  for (const auto* list : {&distance_factors, &duration_stretches}) {
    const char* name =
        list == &distance_factors ? "BrakingConfig.distance_factors" : "BrakingConfig.duration_stretches";
    for (std::size_t i = 0; i < list->size(); ++i) {
      const double v = (*list)[i];
      require(std::isfinite(v) && v >= 1.0 && (i == 0 || v > (*list)[i - 1]), name, v,
              "must be finite, >= 1 and increasing");
    }
  }
  require(detail::positive(min_duration), "BrakingConfig.min_duration", min_duration,
          "must be finite and > 0 s");
}

inline void PlanningConfig::validate() const {
  limits.validate();
  time_allocation.validate();
  search.validate();
  touch.validate();
  braking.validate();
  require(std::isfinite(vehicle_radius) && vehicle_radius >= 0, "PlanningConfig.vehicle_radius",
          vehicle_radius, "must be finite and >= 0 m");
  require(detail::positive(safety_sample_interval), "PlanningConfig.safety_sample_interval",
          safety_sample_interval, "must be finite and > 0 s");
  require(detail::positive(yaw_sample_interval), "PlanningConfig.yaw_sample_interval", yaw_sample_interval,
          "must be finite and > 0 s");
  require(std::isfinite(heading_min_speed) && heading_min_speed >= 0, "PlanningConfig.heading_min_speed",
          heading_min_speed, "must be finite and >= 0 m/s");
  require(touch.touch_velocity <= limits.max_velocity, "TouchActionConfig.touch_velocity",
          touch.touch_velocity, "must not exceed DynamicLimits.max_velocity");
}

}  // namespace glassnav
