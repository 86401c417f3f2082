#pragma once
/// @file
/// Safety check of subsec:navigation: sample the trajectory and report the first crossing of a
/// *potential* (or *unresolved*) glass surface, i.e. a step between samples that crosses the surface's
/// plane at a point inside its polygon grown by the vehicle radius. Confirmed surfaces are already in
/// the map's glass layer; invalidated ones are openings and are ignored.

#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/planning/min_snap.hpp"
#include "glassnav/planning/planning_config.hpp"

#include <optional>
#include <vector>

namespace glassnav {

/// Where a trajectory first crosses a glass surface.
struct GlassCrossing {
  int surface_id = -1;                              ///< GlassSurface::id of the crossed surface
  size_t surface_index = 0;                         ///< its index in the list that was checked
  double time = 0.0;                                ///< trajectory time of the crossing [s]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< crossing point on the plane [m]
};

/// True for the states the safety check treats as obstacles: Potential and Unresolved.
bool blocksTrajectory(SurfaceState state);

/// The first crossing after `t_begin` [s] of a blocking surface's polygon grown by
/// `config.vehicle_radius`, sampling every `config.safety_sample_interval` and refining the crossing
/// time by bisection on the polynomial; nothing when the trajectory is safe.
std::optional<GlassCrossing> findFirstGlassCrossing(const MinSnapTrajectory& trajectory,
                                                    const std::vector<GlassSurface>& surfaces,
                                                    const PlanningConfig& config = {}, double t_begin = 0.0);

}  // namespace glassnav
