#pragma once
/// @file
/// One owner for the geometry that several parts share: the vehicle's body sphere, the clearance the
/// volumetric map keeps beyond it, and the map resolution. Each part keeps its own field (users' code
/// reads and writes them): PlanningConfig::vehicle_radius, VolumetricMapConfig::collision_radius and
/// resolution, PathSearchConfig::resolution, GlassSurfaceMapConfig::resolution,
/// GlassDetectorConfig::cloud_resolution. FlightConfig::setGeometry and NavigatorConfig::withGeometry
/// write them all from one VehicleGeometry (the simulator and glassnav-replay set it once, through
/// them); the configs' validate() checks the copies against each other (docs/NAVIGATION.md, "One owner
/// per shared quantity"). Header-only (glassnav::core's error.hpp).

#include "glassnav/error.hpp"

#include <cmath>
#include <string>

namespace glassnav {

/// The vehicle's and the map's shared geometry.
struct VehicleGeometry {
  /// Radius of the vehicle's body sphere: glass polygons are grown by it in the safety check, the
  /// committed-safe rule sweeps it, stepping out of the map's clearance keeps it clear of mapped voxels,
  /// and the simulator's ground-truth collision sphere is it (PlanningConfig::vehicle_radius,
  /// SimulatorConfig::safety_radius) [m].
  double body_radius = 0.25;
  /// The volumetric map keeps the vehicle centre body_radius + this from occupied voxel centres
  /// (VolumetricMapConfig::collision_radius, collisionRadius()): the tracking error the navigator may
  /// assume, and slack for the voxel discretisation. 0 plans with the body sphere itself (the library
  /// default); the simulator uses 0.05 m (simulatorGeometry(): with 0 the 0.25 m sphere grazed furniture
  /// corners) [m].
  double map_clearance = 0.0;
  /// Voxel edge of the volumetric map, and the A* lattice, the spacing of glass clouds and the
  /// simplification tolerance of glass outlines, which are all "the map resolution" [m].
  double resolution = 0.1;

  /// body_radius + map_clearance: the map's collision sphere [m].
  double collisionRadius() const { return body_radius + map_clearance; }
  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const {
    require(std::isfinite(body_radius) && body_radius >= 0, "VehicleGeometry.body_radius", body_radius,
            "must be finite and >= 0 m");
    require(std::isfinite(map_clearance) && map_clearance >= 0, "VehicleGeometry.map_clearance",
            map_clearance, "must be finite and >= 0 m");
    // The volumetric map's range (VolumetricMapConfig::validate).
    require(std::isfinite(resolution) && resolution >= 0.01 && resolution <= 10.0,
            "VehicleGeometry.resolution", resolution, "must be in [0.01, 10] m");
  }
};

/// Cross-field validation: throws glassnav::Error unless `ok`, naming both fields with their values and
/// the reason, e.g. "NavigatorConfig.volumetric.collision_radius (0.2) must be >=
/// NavigatorConfig.planning.vehicle_radius (0.25): <reason>".
inline void requireRelation(bool ok, const std::string& field, double value, const char* relation,
                            const std::string& other, double other_value, const char* reason) {
  if (!ok) fail(field, " (", value, ") must be ", relation, " ", other, " (", other_value, "): ", reason);
}

}  // namespace glassnav
