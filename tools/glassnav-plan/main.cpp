// glassnav-plan: WAYPOINTS.json → minimum-snap TRAJ.json (and a samples CSV). With --map the path
// between consecutive waypoints is searched in the map and the trajectory made collision-free.
// Formats: include/glassnav/planning/waypoints_io.hpp and docs/PLANNING.md.
#include "glassnav/error.hpp"
#include "glassnav/map/volumetric_map.hpp"
#include "glassnav/planning/replanner.hpp"
#include "glassnav/planning/vehicle_geometry.hpp"
#include "glassnav/planning/waypoints_io.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

namespace {

struct Args {
  std::string waypoints, map, out, samples;
  double interval = 0.01;
  double radius = 0.25;
  double search_resolution = 0.1;
  std::vector<double> bounds;
  bool quiet = false;
};

constexpr int kPlanningFailed = 3;

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) glassnav::fail(path, ": cannot open for writing");
  out << text << "\n";
  if (!out) glassnav::fail(path, ": write error");
}

// One owner for the radius: the body sphere of the safety check, which the --map keeps clear as well
// (no extra clearance); the map's resolution is the file's.
glassnav::PlanningConfig planningConfig(const Args& a, const glassnav::WaypointsRequest& req,
                                        const glassnav::VehicleGeometry& geometry) {
  glassnav::PlanningConfig config;
  config.limits.max_velocity = req.v_max;
  config.limits.max_acceleration = req.a_max;
  config.touch.touch_velocity = std::min(config.touch.touch_velocity, req.v_max);
  config.vehicle_radius = geometry.body_radius;
  config.search.resolution = a.search_resolution;
  config.validate();
  return config;
}

// A planned trajectory and its summary; nullopt when planning failed (reported on stderr).
struct Planned {
  glassnav::MinSnapTrajectory trajectory;
  std::string note;
};

std::optional<Planned> reportFailure(glassnav::PlanStatus status, const std::string& message) {
  std::cerr << "glassnav-plan: planning failed (" << glassnav::toString(status) << "): " << message << "\n";
  return std::nullopt;
}

Planned planFixed(const Args& a, const glassnav::WaypointsRequest& req,
                  const glassnav::PlanningConfig& config, const glassnav::EndpointDerivatives& start,
                  const glassnav::EndpointDerivatives& end) {
  using namespace glassnav;
  if (!a.map.empty())
    fail(a.waypoints,
         ": /durations: fixed durations cannot be combined with --map (the search changes the waypoints)");
  const TrajectoryResult r =
      solveWithDurations(req.waypoints, *req.durations, start, end, config.limits, a.interval);
  return {r.trajectory,
          r.within_limits ? "within limits" : "EXCEEDS the limits (fixed durations are not scaled)"};
}

std::optional<Planned> planInMap(const Args& a, const glassnav::WaypointsRequest& req,
                                 const glassnav::PlanningConfig& config,
                                 const glassnav::VehicleGeometry& geometry, double start_yaw) {
  using namespace glassnav;
  VolumetricMapConfig mc;
  mc.collision_radius = geometry.collisionRadius();
  if (!a.bounds.empty())
    mc.bounds = AxisAlignedBox{Eigen::Vector3d(a.bounds[0], a.bounds[1], a.bounds[2]),
                               Eigen::Vector3d(a.bounds[3], a.bounds[4], a.bounds[5])};
  const VolumetricMap map = VolumetricMap::load(a.map, mc);
  Replanner planner(map, config);
  VehicleState s;
  s.position = req.waypoints.front();
  s.velocity = req.start_velocity;
  s.yaw = start_yaw;
  GoalOptions goal;
  goal.velocity = req.end_velocity;
  const ReplanResult r = planner.planThrough(
      s, std::vector<Eigen::Vector3d>(req.waypoints.begin() + 1, req.waypoints.end()), goal);
  if (!r.ok()) return reportFailure(r.status, r.message);
  return Planned{r.trajectory, detail::concat("collision-free in ", a.map, " (", r.expansions,
                                              " A* expansions, ", r.insertions, " waypoints inserted)")};
}

std::optional<Planned> planFree(const glassnav::WaypointsRequest& req, const glassnav::PlanningConfig& config,
                                const glassnav::EndpointDerivatives& start,
                                const glassnav::EndpointDerivatives& end, double start_yaw) {
  using namespace glassnav;
  const TrajectoryResult r =
      generateTrajectory(req.waypoints, start, end, config.limits, config.time_allocation);
  if (!r.ok()) return reportFailure(r.status, r.message);
  Planned p{r.trajectory, detail::concat("within limits (", r.evaluations, " NLopt evaluations)")};
  p.trajectory.setYaw(planYaw(p.trajectory, start_yaw, 0.0, std::nullopt, config));
  return p;
}

void writeOutputs(const Args& a, const Planned& p) {
  using namespace glassnav;
  writeFile(a.out, trajectoryToJson(p.trajectory, a.interval));
  if (!a.samples.empty()) {
    std::ofstream csv(a.samples, std::ios::binary);
    if (!csv) fail(a.samples, ": cannot open for writing");
    writeSamplesCsv(csv, p.trajectory, a.interval);
    if (!csv) fail(a.samples, ": write error");
  }
  if (!a.quiet)
    std::cout << p.trajectory.segments().size() << " segments, " << p.trajectory.duration() << " s, "
              << p.trajectory.length() << " m, max " << p.trajectory.maxVelocity(a.interval) << " m/s, "
              << p.trajectory.maxAcceleration(a.interval) << " m/s^2: " << p.note << "\n";
}

int run(const Args& a) {
  using namespace glassnav;
  const WaypointsRequest req = readWaypointsFile(a.waypoints);
  VehicleGeometry geometry;
  geometry.body_radius = a.radius;
  geometry.validate();
  const PlanningConfig config = planningConfig(a, req, geometry);
  const EndpointDerivatives start{req.start_velocity, Eigen::Vector3d::Zero()};
  const EndpointDerivatives end{req.end_velocity, Eigen::Vector3d::Zero()};
  const Eigen::Vector3d first_leg = req.waypoints[1] - req.waypoints[0];
  const double start_yaw = std::atan2(first_leg.y(), first_leg.x());
  std::optional<Planned> planned;
  if (req.durations)
    planned = planFixed(a, req, config, start, end);
  else if (!a.map.empty())
    planned = planInMap(a, req, config, geometry, start_yaw);
  else
    planned = planFree(req, config, start, end, start_yaw);
  if (!planned) return kPlanningFailed;
  writeOutputs(a, *planned);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "glassnav-plan: minimum-snap trajectory through waypoints (optionally collision-free in a map)"};
  Args a;
  app.add_option("waypoints", a.waypoints,
                 "WAYPOINTS.json: {\"waypoints\": [[x,y,z],...], \"v_max\", \"a_max\", "
                 "optional \"durations\", \"start_velocity\", \"end_velocity\"}")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--map", a.map, "OctoMap .bt map: search the path and make the trajectory collision-free")
      ->check(CLI::ExistingFile);
  app.add_option("--out", a.out, "Output TRAJ.json")->required();
  app.add_option("--samples", a.samples, "Output CSV: t,x,y,z,vx,vy,vz,ax,ay,az,yaw");
  app.add_option("--sample-interval", a.interval, "CSV sampling and limit check interval [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--radius", a.radius, "Vehicle safety sphere radius for --map [m]")->capture_default_str();
  app.add_option("--search-resolution", a.search_resolution, "A* grid cell size for --map [m]")
      ->capture_default_str();
  app.add_option("--bounds", a.bounds, "Scene bounds for --map: XMIN YMIN ZMIN XMAX YMAX ZMAX [m]")
      ->expected(6);
  app.add_flag("--quiet", a.quiet, "No summary line");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a);
  } catch (const glassnav::Error& e) {
    std::cerr << "glassnav-plan: " << e.what() << "\n";
    return 1;
  }
}
