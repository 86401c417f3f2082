#pragma once
/// @file
/// The closed-loop simulator of sec:exp: a scene file, the synthetic RGB-D camera, a simulated segmenter
/// that reports every visible pane (glass or opening) with its confidence, the vehicle following the
/// navigator's trajectory (perfect tracking, fixed step), and simulated flex modules whose samples go
/// through the real FlexContactDetector. Nothing bypasses the pipeline: frames go through the real
/// GlassDetector and GlassSurfaceMap inside the Navigator, contacts through the real detector and
/// ContactGeometry. Metrics (collisions, contacts, impacts, openings crossed) come from the scene's
/// ground truth (SceneTruth), never from the navigator's own maps. Seeded: the same configuration and
/// seed give the same result.

#include "glassnav/contact/flex_detector.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/navigation/navigator.hpp"
#include "glassnav/planning/vehicle_geometry.hpp"
#include "glassnav/sim/contact_based.hpp"
#include "glassnav/sim/flex_sensor_sim.hpp"
#include "glassnav/sim/rgbd_camera.hpp"
#include "glassnav/sim/scene_truth.hpp"
#include "glassnav/sim/segmenter_noise.hpp"

#include <cstdint>
#include <functional>
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace glassnav {

/// The methods of subsec:exp_planning.
enum class SimMethod {
  Proposed,      ///< the Navigator with active contact engagement (policy paper or smart)
  NonContact,    ///< the Navigator with TouchPolicy::NoContact: every potential surface is an obstacle
  ContactBased,  ///< ContactBasedNavigator: vision ignored, bumper contacts marked occupied
  Oracle,        ///< the Navigator whose segmenter reports only real glass (as obstacles): the lower bound
};
/// "proposed", "non-contact", "contact-based", "oracle".
const char* toString(SimMethod method);
/// Parses the names of toString(SimMethod); throws glassnav::Error naming the value otherwise.
SimMethod simMethodFromString(const std::string& text);
/// True for the methods that take a touch policy (Proposed).
inline bool hasPolicy(SimMethod method) {
  return method == SimMethod::Proposed;
}

/// How one goal of the sequence ended.
enum class GoalStatus {
  Reached,    ///< within the navigator's goal tolerance
  NoPath,     ///< the navigator hovered without a feasible path for no_path_hover_time
  Timeout,    ///< not resolved within goal_timeout
  Collision,  ///< the safety sphere entered an obstacle while flying to this goal
};
/// "reached", "no_path", "timeout", "collision".
const char* toString(GoalStatus status);

/// The simulator's camera defaults: 320×240, 87° horizontal field of view (a D435's), depth noise on.
RgbdCameraConfig simulatorCameraDefaults();
/// The simulated vehicle's geometry, the one owner of its copies in SimulatorConfig: a 0.25 m body
/// sphere (the navigator's planning.vehicle_radius and the ground truth's safety_radius), a 0.05 m map
/// clearance (the navigator's volumetric.collision_radius = 0.30 m) and a 0.1 m resolution.
VehicleGeometry simulatorGeometry();
/// The navigator defaults the simulator starts from: NavigatorConfig defaults withGeometry
/// (simulatorGeometry()), depth decimated by 2, and the simulator's touch margin and observation count.
NavigatorConfig simulatorNavigatorDefaults();

/// Parameters of one simulated run.
struct SimulatorConfig {
  SimMethod method = SimMethod::Proposed;   ///< see SimMethod
  TouchPolicy policy = TouchPolicy::Paper;  ///< Proposed only: Paper or Smart
  std::uint64_t seed = 1;                   ///< seeds camera noise and flex noise (reported)
  double time_step = 0.02;                  ///< fixed simulation step: vehicle, ground truth, navigator [s]
  double camera_rate = 5.0;                 ///< RGB-D frames per second [Hz]
  RgbdCameraConfig camera = simulatorCameraDefaults();  ///< its seed is replaced by `seed`
  /// A real segmenter's errors on the exact masks (off by default: the benchmark); seed replaced by `seed`.
  SegmenterNoiseConfig segmenter_noise;
  /// The vehicle rests at the start this long before the first goal, so the flex detector calibrates [s].
  double calibration_time = 1.2;
  double goal_timeout = 150.0;      ///< a goal not resolved after this long is a timeout [s]
  double no_path_hover_time = 5.0;  ///< hovering this long without a path is no_path [s]
  /// Safety sphere of the ground-truth collision check: the body sphere, simulatorGeometry().body_radius.
  /// At most navigator.planning.vehicle_radius (validate()): the navigator keeps only its own body
  /// sphere off glass, so a larger truth sphere would count collisions it was never asked to avoid.
  /// The navigator's map keeps volumetric.collision_radius (0.30 m) [m].
  double safety_radius = simulatorGeometry().body_radius;
  double impact_speed_factor = 1.5;  ///< a contact faster than this · v_touch is an impact [-]
  double contact_merge_gap = 0.3;    ///< contacts with glass closer in time than this are one episode [s]
  double record_interval = 0.1;      ///< spacing of the recorded track [s]
  SimFlexSensorConfig flex;          ///< simulated flex modules (its seed is replaced by `seed`)
  FlexDetectorConfig flex_detector;  ///< the real detector the samples go through
  /// The navigator's configuration; the simulator sets policy from method/policy, volumetric.bounds from
  /// the scene and the detector's depth range (min_depth, max_depth [m]) from the camera's min_range and
  /// max_range. The depth scale travels with each frame (RgbdFrame::depth_scale = camera.depth_scale).
  NavigatorConfig navigator = simulatorNavigatorDefaults();
  /// The baseline's own fields (bumper, mark, back-off, retry); its FlightConfig block (goal_tolerance,
  /// rest_speed, bounds_margin, collision_check_interval, collision_horizon, planning, motion_tuning,
  /// volumetric) is taken from `navigator` (contactBased(); the values set here are replaced), so every
  /// method plans with the same map and planner. Its bumper is larger than the navigator's body sphere
  /// (ContactBasedConfig::validate), so larger than safety_radius too: it stops the vehicle before the
  /// truth counts a collision.
  ContactBasedConfig contact_based;

  /// The baseline's configuration: contact_based's own fields with `flight`'s FlightConfig block (the
  /// navigator's configuration as the simulator completes it), one block assignment.
  ContactBasedConfig contactBased(const FlightConfig& flight) const;
  /// Throws glassnav::Error naming the field and value of the first invalid field, then of the first
  /// inconsistent pair (both fields and values): contactBased(navigator).validate() (the baseline as it
  /// flies) and safety_radius <= navigator.planning.vehicle_radius.
  void validate() const;
};

/// One goal of a run.
struct GoalResult {
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  ///< [m]
  bool reached = false;                            ///< the vehicle got there
  GoalStatus status = GoalStatus::Timeout;         ///< see GoalStatus
  double duration = 0.0;                           ///< time from setting the goal to its outcome [s]
  double path_length = 0.0;                        ///< path flown meanwhile [m]
  int contacts = 0;                                ///< ground-truth contacts with glass meanwhile [-]
};

/// A ground-truth contact episode with real glass.
struct ContactRecord {
  double time = 0.0;                                ///< onset [s]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< where the module or bumper met the glass [m]
  int pane = -1;                                    ///< scene pane index
  double speed = 0.0;                               ///< vehicle speed at onset [m/s]
  bool impact = false;                              ///< speed > impact_speed_factor · v_touch
};

/// A ground-truth collision episode: the safety sphere entered an obstacle.
struct CollisionRecord {
  double time = 0.0;                                   ///< onset [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< vehicle centre [m]
  TruthKind kind = TruthKind::None;                    ///< Box, Frame or Glass
  int index = -1;                                      ///< box or pane index
  double speed = 0.0;                                  ///< [m/s]
};

/// A sample of the flown track.
struct TrackPoint {
  double t = 0.0;                                      ///< [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m]
  NavigatorMode mode = NavigatorMode::Idle;
};

/// A change of the navigator's mode or trajectory, with the navigator's reason (for logs).
struct ModeChange {
  double t = 0.0;  ///< [s]
  NavigatorMode mode = NavigatorMode::Idle;
  std::string reason;  ///< NavigatorCommand::reason
};

/// A surface of the final glass map with the scene pane it corresponds to (SceneTruth::matchPane).
struct SurfaceRecord {
  GlassSurface surface;
  int pane = -1;            ///< matched scene pane, −1 if none
  bool pane_glass = false;  ///< whether that pane is real glass
};

/// Where the wall time of one run went (results.json `timing`) [s]. The stages add up to wall_time_s.
struct RunTiming {
  double render = 0.0;           ///< synthetic camera and glass instances from its labels [s]
  double depth_insertion = 0.0;  ///< VolumetricMap::insertDepth [s]
  double detection = 0.0;        ///< GlassDetector::detect [s]
  double surface_map = 0.0;      ///< GlassSurfaceMap::integrate [s]
  double planning = 0.0;         ///< A*, minimum-snap, time allocation and their collision checks [s]
  double navigator = 0.0;        ///< the navigator's own logic (safety checks, decisions, glass layer) [s]
  double other = 0.0;            ///< the rest: vehicle, ground truth, flex modules, contact detector [s]

  /// Adds `t` stage by stage (sums over runs).
  RunTiming& operator+=(const RunTiming& t) {
    render += t.render, depth_insertion += t.depth_insertion, detection += t.detection;
    surface_map += t.surface_map, planning += t.planning, navigator += t.navigator, other += t.other;
    return *this;
  }
};

/// Everything one run records (the JSON of glassnav-sim, docs/SIMULATION.md).
struct RunResult {
  std::string scene;  ///< Scene::name
  SimMethod method = SimMethod::Proposed;
  std::optional<TouchPolicy> policy;  ///< set for Proposed
  std::uint64_t seed = 1;
  std::vector<GoalResult> goals;
  bool reached_all = false;             ///< every goal reached
  bool terminated_safely = false;       ///< no collision, and the vehicle ended at rest (reached or hovering)
  double duration_s = 0.0;              ///< from the first goal to the last outcome [s]
  double path_length_m = 0.0;           ///< [m]
  int contacts = 0;                     ///< ground-truth contact episodes with glass [-]
  int impacts = 0;                      ///< of which faster than impact_speed_factor · v_touch [-]
  int collisions = 0;                   ///< safety-sphere collision episodes [-]
  /// Episodes in which a contact module's tip met a box or a frame (not glass) faster than
  /// impact_speed_factor · v_touch: the modules reach past the safety sphere, so the body can pass a
  /// post cleanly while a tip strikes it. 0 for ContactBased (its bumper stops it) [-].
  int solid_tip_strikes = 0;
  /// Smallest true clearance of the run, sampled every time_step with the collision check's geometry:
  /// distance from the vehicle centre to the nearest box, frame or glass minus safety_radius (0:
  /// touching, < 0: a collision, −safety_radius: the centre inside a solid or on a pane). While the
  /// navigator is Touching, the glass of the pane it touches is left out (that contact is the method);
  /// ContactBased's bumps count. +∞ in a scene without geometry [m].
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double speed_at_min_clearance_mps = 0.0;  ///< vehicle speed at that sample [m/s]
  double min_clearance_time_s = 0.0;        ///< simulated time of that sample [s]
  /// NavigatorStats::last_resort_stops: stops whose path was not verified free; 0 for ContactBased,
  /// which has no such rule [-].
  int last_resort_stops = 0;
  /// NavigatorStats::rejected_detections: glass instances the detector rejected, by reason [-].
  std::array<int, kDetectionRejectionCount> rejected_detections{};
  /// NavigatorStats::glass_bounded_readings: depth readings through glass that cleared space only up
  /// to it (CommittedSafetyConfig::glass_bounds_depth) [-].
  long glass_bounded_readings = 0;
  std::vector<TouchRecord> touches;     ///< touch actions (Proposed) with their outcome
  std::vector<SurfaceRecord> surfaces;  ///< final glass map (empty for ContactBased)
  std::vector<ContactRecord> contact_log;
  /// Onsets of module contacts with boxes and frames (pane: the box or frame's index, −1 unknown), every
  /// speed; `impact` marks the solid_tip_strikes.
  std::vector<ContactRecord> solid_contact_log;
  std::vector<CollisionRecord> collision_log;
  std::vector<TrackPoint> track;      ///< every record_interval
  std::vector<ModeChange> log;        ///< every new trajectory or mode change
  std::vector<int> openings_crossed;  ///< scene panes that are openings, in order of first crossing
  int replans = 0;                    ///< standard trajectories planned [-]
  int failed_replans = 0;             ///< of which without a feasible path [-]
  int detours_instead_of_touch = 0;   ///< Smart: touches skipped for a detour [-]
  int unreachable_surfaces = 0;       ///< surfaces whose ready pose could not be reached [-]
  int bumper_contacts = 0;            ///< ContactBased: bumper contacts of any kind [-]
  long frames = 0;                    ///< RGB-D frames rendered [-]
  double sim_time_s = 0.0;            ///< simulated time including calibration [s]
  double wall_time_s = 0.0;           ///< wall-clock time of the run [s]
  double peak_rss_mb = 0.0;           ///< peak resident memory of the process at the end of the run [MB]
  RunTiming timing;                   ///< wall_time_s by stage [s]
  /// Non-empty when the run ended early because the navigator or a planner threw (the goals left are
  /// timeouts): the time and the exception's message.
  std::string error;

  /// Distinct touched surfaces: the potential surfaces that blocked the way and were touched [-].
  int touchedSurfaces() const;
};

/// What the progress callback sees, about once per simulated second.
struct SimProgress {
  int goal = 0;    ///< index of the current goal
  int goals = 0;   ///< goals in the sequence
  double t = 0.0;  ///< simulated time [s]
  NavigatorMode mode = NavigatorMode::Idle;
};
using SimProgressFn = std::function<void(const SimProgress&)>;

/// One closed-loop run over a scene. Each Simulator owns its camera, navigator, sensors and maps, so
/// several may run in parallel threads.
class Simulator {
 public:
  /// Validates the scene (it needs at least one goal) and the configuration (glassnav::Error).
  Simulator(Scene scene, SimulatorConfig config = {});
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  /// Runs the goal sequence from the scene's start. May be called again; each call starts afresh.
  RunResult run(const SimProgressFn& progress = {});

  /// The volumetric map at the end of the last run (glass layer included). Throws glassnav::Error
  /// before the first run.
  const VolumetricMap& volumetricMap() const;
  const Scene& scene() const;
  const SimulatorConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glassnav
