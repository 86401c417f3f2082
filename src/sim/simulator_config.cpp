// Names, defaults and validation of the simulator's configuration.
#include "glassnav/error.hpp"
#include "glassnav/sim/simulator.hpp"

#include <cmath>
#include <set>

namespace glassnav {

const char* toString(SimMethod method) {
  switch (method) {
    case SimMethod::Proposed:
      return "proposed";
    case SimMethod::NonContact:
      return "non-contact";
    case SimMethod::ContactBased:
      return "contact-based";
    case SimMethod::Oracle:
      return "oracle";
  }
  return "proposed";
}

SimMethod simMethodFromString(const std::string& text) {
  for (SimMethod m : {SimMethod::Proposed, SimMethod::NonContact, SimMethod::ContactBased, SimMethod::Oracle})
    if (text == toString(m)) return m;
  fail("unknown method '", text, "' (expected proposed, non-contact, contact-based or oracle)");
}

const char* toString(GoalStatus status) {
  switch (status) {
    case GoalStatus::Reached:
      return "reached";
    case GoalStatus::NoPath:
      return "no_path";
    case GoalStatus::Timeout:
      return "timeout";
    case GoalStatus::Collision:
      return "collision";
  }
  return "timeout";
}

RgbdCameraConfig simulatorCameraDefaults() {
  RgbdCameraConfig c;
  c.intrinsics.width = 320;
  c.intrinsics.height = 240;
  c.intrinsics.cx = 159.5;
  c.intrinsics.cy = 119.5;
  // 87° horizontal field of view, the depth camera of a RealSense D435 (the paper's camera).
  c.intrinsics.fx = c.intrinsics.fy = 160.0 / std::tan(87.0 / 2 * M_PI / 180.0);
  c.max_range = 8.0;
  c.depth_noise = true;
  c.render_rgb = false;  // the simulated segmenter reads the labels; nothing in the loop reads colour
  return c;
}

VehicleGeometry simulatorGeometry() {
  VehicleGeometry g;
  g.body_radius = 0.25;
  // The map tests the sphere at the centre of the vehicle's voxel against occupied voxel centres, so at an
  // obstacle's corner the true clearance can fall a few centimetres below the radius (grazing collisions
  // of the 0.25 m safety sphere were seen at furniture corners). Plan with a 5 cm margin over it.
  g.map_clearance = 0.05;
  g.resolution = 0.1;
  return g;
}

NavigatorConfig simulatorNavigatorDefaults() {
  NavigatorConfig n = NavigatorConfig{}.withGeometry(simulatorGeometry());
  // Every second pixel in u and v: 19 200 rays per 320×240 frame still cover each 0.1 m voxel several
  // times within the 5 m range, at a quarter of the cost.
  n.volumetric.pixel_stride = 2;
  // A smart touch of an opening flies through it at the aim point, which is kept crossing_margin inside
  // the *detected* polygon; detected polygons overlap the frame by up to ~0.15 m, so 0.3 m let the
  // safety sphere clip the frame (seen on benchmark.json). Keep the aim point a sphere radius further in.
  n.planning.touch.crossing_margin = 0.45;
  // A pane seen once at a grazing angle, cut by the image border, can fit a plane tens of degrees off
  // (spurious surfaces in front of an opening on benchmark.json made it unreachable); a real pane in
  // view is seen again in the next frame, 0.2 s later.
  n.min_observations = 2;
  return n;
}

int RunResult::touchedSurfaces() const {
  std::set<int> ids;
  for (const auto& t : touches) ids.insert(t.surface_id);
  return static_cast<int>(ids.size());
}

void SimulatorConfig::validate() const {
  require(!hasPolicy(method) || policy == TouchPolicy::Paper || policy == TouchPolicy::Smart,
          "SimulatorConfig.policy", toString(policy), "must be paper or smart for the proposed method");
  require(std::isfinite(time_step) && time_step > 0 && time_step <= 0.1, "SimulatorConfig.time_step",
          time_step, "must be in (0, 0.1] s");
  require(std::isfinite(camera_rate) && camera_rate > 0 && camera_rate <= 1.0 / time_step,
          "SimulatorConfig.camera_rate", camera_rate, "must be in (0, 1/time_step] Hz");
  require(std::isfinite(calibration_time) && calibration_time >= 0, "SimulatorConfig.calibration_time",
          calibration_time, "must be finite and >= 0 s");
  require(std::isfinite(goal_timeout) && goal_timeout > 0, "SimulatorConfig.goal_timeout", goal_timeout,
          "must be finite and > 0 s");
  require(std::isfinite(no_path_hover_time) && no_path_hover_time > 0, "SimulatorConfig.no_path_hover_time",
          no_path_hover_time, "must be finite and > 0 s");
  require(std::isfinite(safety_radius) && safety_radius > 0, "SimulatorConfig.safety_radius", safety_radius,
          "must be finite and > 0 m");
  require(std::isfinite(impact_speed_factor) && impact_speed_factor > 0,
          "SimulatorConfig.impact_speed_factor", impact_speed_factor, "must be finite and > 0");
  require(std::isfinite(contact_merge_gap) && contact_merge_gap >= 0, "SimulatorConfig.contact_merge_gap",
          contact_merge_gap, "must be finite and >= 0 s");
  require(std::isfinite(record_interval) && record_interval > 0, "SimulatorConfig.record_interval",
          record_interval, "must be finite and > 0 s");
  camera.validate();
  segmenter_noise.validate();
  flex.validate();
  flex_detector.validate();
  navigator.validate();
  contactBased(navigator).validate();  // the baseline as it flies: with the navigator's block
  requireRelation(
      safety_radius <= navigator.planning.vehicle_radius, "SimulatorConfig.safety_radius", safety_radius,
      "<=", "SimulatorConfig.navigator.planning.vehicle_radius", navigator.planning.vehicle_radius,
      "the navigator keeps only its body sphere off glass; a larger truth sphere counts collisions "
      "it was never asked to avoid");
  // With ContactBasedConfig's bumper_radius > planning.vehicle_radius this keeps the bumper larger than
  // the truth's sphere too: it stops the vehicle before the truth counts a collision.
}

ContactBasedConfig SimulatorConfig::contactBased(const FlightConfig& flight) const {
  ContactBasedConfig c = contact_based;
  static_cast<FlightConfig&>(c) = flight;  // the navigator's block: the baseline plans as the navigator
  return c;
}

}  // namespace glassnav
