#pragma once
/// @file
/// The file formats of glassnav-plan. Input, WAYPOINTS.json:
/// `{"waypoints": [[x, y, z], …], "v_max": 1.0, "a_max": 1.0, "durations": [s, …],
///   "start_velocity": [vx, vy, vz], "end_velocity": [vx, vy, vz]}` (durations and velocities optional;
/// unknown keys are rejected so that a typo cannot silently fall back to a default). Output, TRAJ.json:
/// `{"segments": [{"duration": T, "coefficients": [[c0..c7] x, [..] y, [..] z]}], "total_duration",
///   "length", "max_velocity", "max_acceleration", "snap_cost"}` with p(t) = Σ c_k t^k in each segment's
/// local time t ∈ [0, T]. Samples CSV: t,x,y,z,vx,vy,vz,ax,ay,az,yaw.
/// JSON is parsed inside the library (nlohmann_json stays out of this header), so fuzz targets and
/// other tools can call the parser directly.

#include "glassnav/planning/min_snap.hpp"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// A parsed WAYPOINTS.json.
struct WaypointsRequest {
  std::vector<Eigen::Vector3d> waypoints;                    ///< at least 2 [m]
  double v_max = 1.0;                                        ///< v_m [m/s]
  double a_max = 1.0;                                        ///< a_m [m/s²]
  std::optional<std::vector<double>> durations;              ///< fixed segment durations, one per leg [s]
  Eigen::Vector3d start_velocity = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Vector3d end_velocity = Eigen::Vector3d::Zero();    ///< [m/s]
};

/// Parses the text of a waypoints file; `source` names it in messages. Throws glassnav::Error naming
/// the source, the JSON path (e.g. `/waypoints/2/1`) and the offending value, or the line and column
/// of a syntax error.
WaypointsRequest parseWaypointsRequest(const std::string& text, const std::string& source = "<input>");

/// Reads and parses a waypoints file (Error when it cannot be read).
WaypointsRequest readWaypointsFile(const std::string& path);

/// The TRAJ.json document of `trajectory`, limits sampled every `interval` [s].
std::string trajectoryToJson(const MinSnapTrajectory& trajectory, double interval = 0.01);

/// Writes the samples CSV (header included) every `interval` [s] and at the final time.
void writeSamplesCsv(std::ostream& out, const MinSnapTrajectory& trajectory, double interval = 0.01);

}  // namespace glassnav
