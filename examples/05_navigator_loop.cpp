// Example 5: the navigator in a control loop (fig:system, fig:p2p), with no middleware. The loop owns
// time, sensors and the vehicle: every 0.2 s it renders an RGB-D frame at the camera pose and hands it,
// with the segmenter's masks, to Navigator::addFrame; every 20 ms it samples the two flex modules,
// runs FlexContactDetector and passes its events to Navigator::addContactEvent; then it calls
// Navigator::step and follows the trajectory it returns (perfectly, in this example).
//
// The scene: a wall across a corridor with a double window, one half glass and one half open, both
// reported as glass by the segmenter (subsec:exp_window). The navigator touches the half its path
// crosses first; if it is glass it is confirmed and the next plan crosses the other half, whose touch
// finds no contact: invalidated, and the vehicle flies through.
//
//   05_navigator_loop [paper|smart]
#include <glassnav/contact/flex_detector.hpp>
#include <glassnav/error.hpp>
#include <glassnav/navigation/navigator.hpp>
#include <glassnav/perception/glass_segmenter.hpp>
#include <glassnav/sim/rgbd_camera.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

using namespace glassnav;

namespace {

Scene doubleWindowScene() {
  Scene s;
  s.name = "double window";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1.5, 0), Eigen::Vector3d(9, 1.5, 2.5));
  auto box = [&s](Eigen::Vector3d lo, Eigen::Vector3d hi) {
    s.boxes.push_back({lo, hi, Eigen::Vector3d::Constant(0.75)});
  };
  box({-1.5, -1.6, -0.1}, {9.5, 1.6, 0.0});  // floor
  box({-1.5, -1.6, 2.5}, {9.5, 1.6, 2.6});   // ceiling
  box({-1.5, 1.5, 0.0}, {9.5, 1.6, 2.5});    // side walls
  box({-1.5, -1.6, 0.0}, {9.5, -1.5, 2.5});
  // Closed at both ends: where depth has no return there is no observed free space, and the navigator's
  // committed-safe rule would only creep forward into it (docs/NAVIGATION.md, "Flight safety").
  box({9.5, -1.6, 0.0}, {9.6, 1.6, 2.5});
  box({-1.6, -1.6, 0.0}, {-1.5, 1.6, 2.5});
  box({3.98, -1.5, 0.0}, {4.02, 1.5, 0.25});  // the cross wall below and above the window
  box({3.98, -1.5, 2.25}, {4.02, 1.5, 2.5});
  auto pane = [&s](double y0, double y1, bool glass) {
    s.panes.push_back({{{4, y0, 0.3}, {4, y1, 0.3}, {4, y1, 2.2}, {4, y0, 2.2}}, glass, 0.05, 0.9});
  };
  pane(0.05, 1.45, true);     // glass half
  pane(-1.45, -0.05, false);  // open half
  s.start = {0.0, 0.7, 1.2};
  s.goals = {{8.0, 0.7, 1.2}};
  return s;
}

// How far `tip` is pressed past a real glass pane (0 if it touches none) [m].
double penetration(const Scene& scene, const std::vector<PaneGeometry>& panes, const Eigen::Vector3d& body,
                   const Eigen::Vector3d& tip) {
  double deepest = 0.0;
  for (size_t i = 0; i < panes.size(); ++i) {
    if (!scene.panes[i].glass) continue;
    const Plane plane = panes[i].plane();
    const double side = plane.signedDistance(body) > 0 ? 1.0 : -1.0;
    const double depth = -side * plane.signedDistance(tip);
    if (depth > 0 && depth < 0.2 && contains(panes[i].polygon, panes[i].plane_frame.to2d(tip)))
      deepest = std::max(deepest, depth);
  }
  return deepest;
}

NavigatorConfig navigatorConfig(const Scene& scene, const char* policy) {
  NavigatorConfig config;
  config.policy = touchPolicyFromString(policy);
  config.planning.touch.target = defaultTouchTarget(config.policy);  // Smart aims at the crossing
  config.volumetric.bounds = {scene.bounds.min(), scene.bounds.max()};
  config.volumetric.pixel_stride = 2;
  return config;
}

// The flex modules at time t: bend past the glass, with ADC-like noise; the detector's events.
std::vector<ContactEvent> senseContact(double t, const Scene& scene, const std::vector<PaneGeometry>& panes,
                                       const VehicleState& state, const Eigen::Isometry3d& T_world_body,
                                       const ContactGeometry& geometry, FlexContactDetector& flex,
                                       std::mt19937& rng) {
  ContactSample sample{t, {}};
  for (int m = 0; m < geometry.modules(); ++m) {
    const double p = penetration(scene, panes, state.position, geometry.contactPoint(T_world_body, m));
    sample.values.push_back(1.45 + 2.0 * std::asin(std::min(1.0, p / 0.114)) +
                            std::normal_distribution<double>(0.0, 0.004)(rng));
  }
  std::vector<ContactEvent> events;
  flex.process(sample, events);
  return events;
}

// The executor follows the trajectory perfectly: the state at t + dt; `path` grows by the step.
void followTrajectory(const NavigatorCommand& cmd, double t, double dt, VehicleState& state, double& path) {
  const double tau = t + dt - cmd.start_time;
  const Eigen::Vector3d next = cmd.trajectory->position(tau);
  path += (next - state.position).norm();
  state.position = next;
  state.velocity = cmd.trajectory->velocity(tau);
  state.acceleration = cmd.trajectory->acceleration(tau);
  state.yaw = cmd.trajectory->yaw(tau);
  state.yaw_rate = cmd.trajectory->yawRate(tau);
}

struct Flight {
  NavigatorMode mode = NavigatorMode::Idle;  // at the end
  double t = 0.0;                            // when it ended [s]
  double path = 0.0;                         // flown [m]
};

constexpr double kCalibration = 1.0;  // the flex modules at rest before the goal is set [s]

// The control loop: a frame every 0.2 s, the flex modules and Navigator::step every 20 ms, until the goal
// is reached, 5 s of hovering, or 150 s.
Flight runFlight(const Scene& scene, const RgbdCamera& camera, const NavigatorConfig& config, Navigator& nav,
                 const ContactGeometry& geometry, FlexContactDetector& flex, std::mt19937& rng) {
  const auto panes = scene.paneGeometries();
  VehicleState state;
  state.position = scene.start;
  const double dt = 0.02, frame_interval = 0.2;
  double next_frame = 0.0;
  bool stopped_by_contact = false;
  Flight f;
  double hover_since = -1.0;
  for (long step = 0; f.t < 150.0; ++step, f.t = step * dt) {
    const double t = f.t;
    const Eigen::Isometry3d T_world_body = TouchActionPlanner::bodyPose(state.position, state.yaw);
    if (t >= next_frame) {  // camera
      next_frame += frame_interval;
      RgbdFrame frame =
          camera.render(T_world_body * config.planning.touch.T_body_camera, static_cast<std::uint64_t>(step));
      nav.addFrame(frame, instancesFromLabels(frame.mask, frame.confidence));
    }
    const std::vector<ContactEvent> events =
        senseContact(t, scene, panes, state, T_world_body, geometry, flex, rng);
    for (const ContactEvent& e : events) nav.addContactEvent(e, T_world_body);
    if (t >= kCalibration && !nav.goal() && f.mode == NavigatorMode::Idle) nav.setGoal(scene.goals.front());

    const NavigatorCommand cmd = nav.step(t, state);
    if (cmd.mode != f.mode) std::printf("t = %6.2f s  %-11s %s\n", t, toString(cmd.mode), cmd.reason.c_str());
    f.mode = cmd.mode;
    if (cmd.new_trajectory) stopped_by_contact = false;
    if (f.mode == NavigatorMode::Reached) break;
    hover_since = f.mode == NavigatorMode::Hovering ? (hover_since < 0 ? t : hover_since) : -1.0;
    if (hover_since >= 0 && t - hover_since > 5.0) break;
    // The executor: follow the trajectory; a touch stops at its first contact.
    if (cmd.touching && std::any_of(events.begin(), events.end(), [](const ContactEvent& e) {
          return e.type == ContactEventType::Contact;
        }))
      stopped_by_contact = true;
    if (!cmd.trajectory || stopped_by_contact) {
      state.velocity.setZero();
      state.acceleration.setZero();
      continue;
    }
    followTrajectory(cmd, t, dt, state, f.path);
  }
  return f;
}

void printSummary(const Navigator& nav, const NavigatorConfig& config, const Flight& f) {
  const NavigatorStats& s = nav.stats();
  std::printf("policy %s: %s after %.1f s, path %.2f m, %d replans (%d failed), %zu surfaces\n",
              toString(config.policy), f.mode == NavigatorMode::Reached ? "goal reached" : "goal not reached",
              f.t - kCalibration, f.path, s.replans, s.failed_replans, nav.surfaces().size());
  for (const TouchRecord& r : s.touches)
    std::printf("  touch of surface %d: %s at (%.2f %.2f %.2f)\n", r.surface_id, toString(r.outcome),
                r.point.x(), r.point.y(), r.point.z());
  std::printf("touches: %zu\n", s.touches.size());
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Scene scene = doubleWindowScene();
    RgbdCameraConfig camera_config;
    camera_config.intrinsics = {168.6, 168.6, 159.5, 119.5, 320, 240};  // 87° wide, as a D435
    const RgbdCamera camera(scene, camera_config);
    const NavigatorConfig config = navigatorConfig(scene, argc > 1 ? argv[1] : "paper");
    Navigator nav(camera_config.intrinsics, config);
    const ContactGeometry geometry(config.contact);
    FlexContactDetector flex(geometry.modules());
    std::mt19937 rng(7);
    const Flight f = runFlight(scene, camera, config, nav, geometry, flex, rng);
    printSummary(nav, config, f);
    return f.mode == NavigatorMode::Reached ? 0 : 1;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
