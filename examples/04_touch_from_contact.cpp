// Example 4: a touch action from a contact event (subsec:touch_action). A potential glass surface from
// vision lies 5 cm behind the real pane (depth is unreliable on glass). The vehicle flies to the ready
// pose c + δ_s·n arriving at v_touch, then along the touch segment toward c − δ_e·n. Two flex modules
// are sampled at 100 Hz (here an analytic bending model with seeded noise stands in for the ADC);
// FlexContactDetector turns the voltages into a Contact event; ContactGeometry gives the contact point
// from the body pose; GlassSurfaceMap::confirm shifts the surface onto it; the volumetric map takes it
// into its confirmed-glass layer; the vehicle returns to the ready pose.
//
//   04_touch_from_contact
#include <glassnav/contact/contact_geometry.hpp>
#include <glassnav/contact/flex_detector.hpp>
#include <glassnav/error.hpp>
#include <glassnav/map/glass_surface_map.hpp>
#include <glassnav/map/volumetric_map.hpp>
#include <glassnav/planning/touch_action.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>

using namespace glassnav;

namespace {

// Rectangle in the plane x = `x`, y ∈ [−w/2, w/2], z ∈ [z0, z1], as one detection from vision.
GlassSurface detection(double x, double w, double z0, double z1) {
  const std::vector<Eigen::Vector3d> corners{
      {x, -w / 2, z0}, {x, w / 2, z0}, {x, w / 2, z1}, {x, -w / 2, z1}};
  GlassSurface s;
  s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(corners[0], Eigen::Vector3d::UnitX()), corners[0]);
  s.normal = s.frame.normal;
  s.polygon = counterClockwise(s.frame.to2d(corners));
  s.centroid = s.frame.to3d(areaCentroid(s.polygon));
  s.cloud = samplePolygonCloud(s.frame, s.polygon, 0.1);
  s.confidence = 0.9;
  return s;
}

// Flex module voltage: the strip (length L) bends once its tip is pressed `penetration` past the pane.
double flexVoltage(double penetration, double rest, std::mt19937& rng) {
  const double bend = std::asin(std::clamp(std::max(0.0, penetration) / 0.114, 0.0, 1.0));
  return rest + 2.0 * std::min(bend, 1.0) + std::normal_distribution<double>(0.0, 0.004)(rng);
}

// The touch action planned from the start: the approach to the ready pose, then the touch segment.
struct TouchFlight {
  TouchAction action;
  ReplanResult approach;
  MinSnapTrajectory touch;
};

TouchFlight planFlight(const GlassSurface& surface, const VehicleState& state, const PlanningConfig& planning,
                       TouchActionPlanner& planner, Replanner& replanner) {
  const TouchAction action = planner.prepare(surface, state.position);
  const ReplanResult approach = planner.planApproach(action, state, replanner);
  if (!approach.ok()) fail("approach: ", toString(approach.status), " ", approach.message);
  const MinSnapTrajectory touch = planner.planTouch(action);
  std::printf(
      "ready pose (%.2f %.2f %.2f) yaw %.2f rad; approach %.2f s arriving at %.2f m/s; touch segment "
      "%.1f s at v_touch = %.2f m/s\n",
      action.ready_position.x(), action.ready_position.y(), action.ready_position.z(), action.yaw,
      approach.trajectory.duration(), approach.trajectory.velocity(approach.trajectory.duration()).norm(),
      touch.duration(), planning.touch.touch_velocity);
  return {action, approach, touch};
}

// Where the first contact event happened.
struct Contact {
  ContactEvent event;
  double t;        // time since the start of the loop [s]
  double t_touch;  // start of the touch segment [s]
  Eigen::Isometry3d T_world_body;
  double yaw;  // the vehicle's yaw then [rad]
};

// The control loop at the flex sample rate: 1 s at rest to calibrate, the approach, the touch. Stops at
// the first contact (nullopt: none up to the end position).
std::optional<Contact> flyUntilContact(const TouchFlight& f, const ContactGeometry& geometry,
                                       FlexContactDetector& flex, double real_glass_x, std::mt19937& rng) {
  const double dt = 0.01, t_approach = 1.0, t_touch = t_approach + f.approach.trajectory.duration();
  std::vector<ContactEvent> events;
  for (double t = 0.0; t < t_touch + f.touch.duration(); t += dt) {
    const MinSnapTrajectory& traj = t < t_touch ? f.approach.trajectory : f.touch;
    const double tau = std::max(0.0, t < t_touch ? t - t_approach : t - t_touch);
    const Eigen::Isometry3d T_world_body = TouchActionPlanner::bodyPose(traj.position(tau), traj.yaw(tau));
    ContactSample sample{t, {}};
    for (int m = 0; m < geometry.modules(); ++m)
      sample.values.push_back(
          flexVoltage(geometry.contactPoint(T_world_body, m).x() - real_glass_x, 1.45 - 0.04 * m, rng));
    events.clear();
    flex.process(sample, events);
    const auto contact = std::find_if(events.begin(), events.end(), [](const ContactEvent& e) {
      return e.type == ContactEventType::Contact;
    });
    if (contact == events.end()) continue;
    if (t < t_touch) fail("contact before the touch segment at t = ", t, " s");
    return Contact{*contact, t, t_touch, T_world_body, traj.yaw(tau)};
  }
  return std::nullopt;
}

// The navigator's part after the executor stopped at the contact: confirm the surface at the contact
// point, put it into the glass layer, plan the return to the ready pose.
void confirmAndReturn(const Contact& c, const TouchFlight& f, const ContactGeometry& geometry, int id,
                      double real_glass_x, GlassSurfaceMap& surfaces, VolumetricMap& map,
                      TouchActionPlanner& planner) {
  const Eigen::Vector3d point = geometry.contactPoint(c.T_world_body, c.event.module);
  const Eigen::Vector3d before = surfaces.surface(id).centroid;
  surfaces.confirm(id, point);
  const GlassSurface& confirmed = surfaces.surface(id);
  const long voxels = map.insertConfirmedGlass(confirmed);
  VehicleState stopped;
  stopped.position = c.T_world_body.translation();
  stopped.yaw = c.yaw;
  const TrajectoryResult back = planner.planReturn(f.action, stopped);
  std::printf("contact: module %d at t = %.2f s (%.2f s into the touch), %.3f V over threshold %.3f V\n",
              c.event.module, c.t, c.t - c.t_touch, c.event.value, c.event.threshold);
  std::printf("contact point (%.3f %.3f %.3f), %.1f mm past the real pane\n", point.x(), point.y(), point.z(),
              1000 * (point.x() - real_glass_x));
  std::printf(
      "surface %d %s, shifted by %.3f m toward the vehicle; glass layer +%ld voxels, centroid free: %s\n", id,
      toString(confirmed.state), (confirmed.centroid - before).dot(f.action.normal), voxels,
      map.isFree(confirmed.centroid) ? "yes" : "no");
  std::printf("return to the ready pose: %s, %.2f s, ends at rest %.3f m from it\n",
              back.ok() ? "ok" : "failed", back.trajectory.duration(),
              (back.trajectory.position(back.trajectory.duration()) - f.action.ready_position).norm());
}

}  // namespace

int main() {
  try {
    const double real_glass_x = 3.0;  // where the pane really is
    GlassSurfaceMap surfaces;
    const int id = surfaces.integrate(detection(real_glass_x + 0.05, 1.6, 0.5, 2.0)).id;
    VolumetricMapConfig vc;
    vc.bounds = {Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(8, 3, 3)};
    VolumetricMap map(vc);
    const PlanningConfig planning;
    TouchActionPlanner planner(planning);
    Replanner replanner(map, planning);
    const ContactGeometry geometry;
    FlexContactDetector flex(geometry.modules());
    std::mt19937 rng(42);

    VehicleState state;
    state.position = {0.0, 0.2, 1.2};
    const TouchFlight flight = planFlight(surfaces.surface(id), state, planning, planner, replanner);
    const std::optional<Contact> contact = flyUntilContact(flight, geometry, flex, real_glass_x, rng);
    if (!contact) {
      std::printf("no contact up to the end position: surface %d would be invalidated\n", id);
      return 1;
    }
    confirmAndReturn(*contact, flight, geometry, id, real_glass_x, surfaces, map, planner);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
