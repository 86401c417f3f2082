#pragma once
// The closed loop of one run (internal to glassnav::sim): one object per run holding the camera, the
// ground truth, the flex modules and their detector, the vehicle and the goal bookkeeping.

#include "glassnav/contact/contact_monitor.hpp"
#include "glassnav/sim/simulator.hpp"

#include <optional>
#include <vector>

namespace glassnav::sim_detail {

class RunLoop {
 public:
  /// Exactly one of `nav` and `cb` is set; both must outlive the loop.
  RunLoop(const Scene& scene, const SimulatorConfig& config, const NavigatorConfig& navigator, Navigator* nav,
          ContactBasedNavigator* cb);

  RunResult run(const SimProgressFn& progress);

 private:
  void moveVehicle(double t);
  void checkGroundTruth(double t, const Eigen::Vector3d& previous);
  void trackClearance(double t);
  void senseContact(double t);
  void renderFrame(double t);
  void navigate(double t);
  void startGoal(double t, bool tell_navigator);
  void finishGoal(double t, bool reached, GoalStatus status);
  void finishRun();

  const Scene& scene_;
  const SimulatorConfig& config_;
  Navigator* nav_;
  ContactBasedNavigator* cb_;
  RgbdCameraConfig camera_config_;
  RgbdCamera camera_;
  SegmenterNoise segmenter_noise_;
  SceneTruth truth_;
  SimulatedFlexSensor flex_;
  FlexContactDetector detector_;
  ContactMonitor monitor_;
  Eigen::Isometry3d T_body_camera_;
  double v_touch_;

  RunResult r_;
  // Vehicle: follows `trajectory_` from `start_time_`, or holds `frozen_` (stopped by a contact).
  std::shared_ptr<const MinSnapTrajectory> trajectory_;
  double start_time_ = 0.0;
  std::optional<VehicleState> frozen_;
  VehicleState state_;
  Eigen::Isometry3d T_world_body_ = Eigen::Isometry3d::Identity();
  NavigatorCommand cmd_;
  NavigatorMode mode_ = NavigatorMode::Idle;

  RgbdFrame frame_;
  std::vector<ContactSample> samples_;
  std::vector<ContactEvent> events_;
  double next_frame_ = 0.0;

  std::size_t goal_ = 0;
  bool goal_active_ = false, goal_collided_ = false;
  double goal_start_ = 0.0, goal_path_start_ = 0.0, hover_since_ = -1.0, first_goal_time_ = 0.0;
  std::size_t goal_contacts_start_ = 0;  // contact_log entries before the current goal
  bool in_collision_ = false, glass_contact_ = false, bumper_contact_ = false, solid_contact_ = false;
  double last_glass_contact_ = -1e300;
  double render_s_ = 0.0;  // RunTiming::render [s]
};

}  // namespace glassnav::sim_detail
