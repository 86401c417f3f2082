// Example 6: the parts an autopilot links, in threads at real rates, with the real serial ADC backend:
//
//   camera thread   replays a recorded RGB-D sequence (TUM layout, masks) at its own timestamps (30 Hz),
//                   and feeds the state estimator's poses (here: the recording's) into a PoseBuffer;
//   contact thread  reads the flex modules' ADC on a serial port (SerialAdcContactSensor, 1 kHz) through
//                   ContactMonitor, which runs the FlexContactDetector;
//   control thread  (main) at 100 Hz: hands new frames to Navigator::addFrame, each contact event with the
//                   body pose *at the event's time* (PoseBuffer::at) to Navigator::addContactEvent, and
//                   calls Navigator::step with the latest state.
//
// It prints one line per frame with its latency (from the frame's due time to the end of addFrame) and a
// summary. The vehicle here is the recording, so the navigator's commands are printed, not flown.
//
//   06_serial_adc_loop SEQUENCE_DIR SERIAL_PORT [GOAL_X GOAL_Y GOAL_Z]
//
// Its test (tests/contact/test_serial_loop_example.cpp) streams the ADC protocol into a pseudo-terminal.
#include <glassnav/contact/contact_monitor.hpp>
#include <glassnav/contact/serial_adc.hpp>
#include <glassnav/error.hpp>
#include <glassnav/geometry/pose_buffer.hpp>
#include <glassnav/io/tum_sequence.hpp>
#include <glassnav/navigation/navigator.hpp>
#include <glassnav/perception/glass_segmenter.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

using namespace glassnav;
using Clock = std::chrono::steady_clock;

// A contact event waits at most this long for the pose history to reach its time [s].
constexpr double kMaxPoseWait = 0.2;

namespace {

// What the threads share, each part behind the mutex of its producer.
struct Shared {
  Clock::time_point epoch = Clock::now();
  double now() const { return std::chrono::duration<double>(Clock::now() - epoch).count(); }

  std::mutex frames_mutex;
  struct Due {
    RgbdFrame frame;
    double due = 0.0;  // when the camera delivered it [s since epoch]
  };
  std::deque<Due> frames;  // at most 3: the oldest is dropped (and counted) when control falls behind
  long frames_dropped = 0;

  std::mutex poses_mutex;
  PoseBuffer poses;

  std::mutex events_mutex;
  std::vector<ContactEvent> events;
  long samples = 0;

  std::atomic<bool> camera_done{false}, stop{false};
};

void cameraThread(TumSequenceReader& reader, const Eigen::Isometry3d& T_body_camera, Shared& s) {
  const double start = 1.5;  // s after the epoch: the flex detector calibrates at rest first
  const double t0 = reader.entries().empty() ? 0.0 : reader.entries().front().timestamp;
  while (auto frame = reader.next()) {
    const double due = start + frame->timestamp - t0;
    std::this_thread::sleep_until(s.epoch + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(due)));
    if (frame->T_world_camera) {
      const std::lock_guard<std::mutex> lock(s.poses_mutex);
      s.poses.add(due, *frame->T_world_camera * T_body_camera.inverse());
    }
    const std::lock_guard<std::mutex> lock(s.frames_mutex);
    s.frames.push_back({std::move(*frame), due});
    if (s.frames.size() > 3) {
      s.frames.pop_front();
      ++s.frames_dropped;
    }
  }
  s.camera_done = true;
}

void contactThread(ContactMonitor& monitor, Shared& s) {
  std::vector<ContactSample> samples;
  std::vector<ContactEvent> events;
  while (!s.stop) {
    samples.clear();
    events.clear();
    monitor.poll(0.005, samples, events);
    const std::lock_guard<std::mutex> lock(s.events_mutex);
    s.samples += static_cast<long>(samples.size());
    s.events.insert(s.events.end(), events.begin(), events.end());
  }
}

// The latest state from the pose history: position, yaw, and velocity by a 0.1 s difference.
std::optional<VehicleState> latestState(Shared& s) {
  const std::lock_guard<std::mutex> lock(s.poses_mutex);
  const auto t1 = s.poses.newest();
  if (!t1) return std::nullopt;
  const Eigen::Isometry3d now = *s.poses.at(*t1);
  VehicleState state;
  state.position = now.translation();
  state.yaw = std::atan2(now.linear()(1, 0), now.linear()(0, 0));
  if (const auto before = s.poses.at(*t1 - 0.1)) state.velocity = (now.translation() - before->translation()) / 0.1;
  return state;
}

// What the control thread counts and reports.
struct ControlTally {
  std::vector<double> latency_ms;  // per frame, from its due time to the end of addFrame
  long contacts = 0, releases = 0, faults = 0, without_pose = 0, commands = 0;
  NavigatorMode mode = NavigatorMode::Idle;
};

// The frames the camera delivered since the last tick, into the navigator.
void addFrames(Shared& shared, Navigator& nav, ControlTally& tally) {
  std::deque<Shared::Due> frames;
  {
    const std::lock_guard<std::mutex> lock(shared.frames_mutex);
    frames.swap(shared.frames);
  }
  for (Shared::Due& f : frames) {
    nav.addFrame(f.frame, instancesFromLabels(f.frame.mask, f.frame.confidence));
    tally.latency_ms.push_back(1e3 * (shared.now() - f.due));
    std::printf("frame %3zu  t = %6.3f s  latency %6.1f ms\n", tally.latency_ms.size(), f.due,
                tally.latency_ms.back());
  }
}

// The contact events since the last tick, each with the body pose at its time. An event waits until the
// pose history covers its time: the pose of a contact is where the body was when the module bent, which
// the estimator reports a little later.
void addContactEvents(Shared& shared, std::deque<ContactEvent>& pending, Navigator& nav,
                      ControlTally& tally) {
  {
    const std::lock_guard<std::mutex> lock(shared.events_mutex);
    pending.insert(pending.end(), shared.events.begin(), shared.events.end());
    shared.events.clear();
  }
  while (!pending.empty()) {
    const ContactEvent& e = pending.front();
    bool wait = false, posed = false;
    std::optional<Eigen::Isometry3d> T_world_body;
    {
      const std::lock_guard<std::mutex> lock(shared.poses_mutex);
      T_world_body = shared.poses.at(e.t);
      const auto newest = shared.poses.newest();
      wait = !T_world_body && (!newest || *newest < e.t) && shared.now() - e.t < kMaxPoseWait;
      if (!wait) posed = nav.addContactEvent(e, shared.poses);  // the pose at the event's time
    }
    if (wait) break;
    tally.contacts += e.type == ContactEventType::Contact;
    tally.releases += e.type == ContactEventType::Release;
    tally.faults += e.type == ContactEventType::Fault;
    if (!posed) {  // before the first pose, in a gap, or never covered: never a guessed pose
      ++tally.without_pose;
    } else {
      std::printf("contact event: %s on module %d at t = %.3f s, body at (%.2f, %.2f, %.2f)\n",
                  std::string(toString(e.type)).c_str(), e.module, e.t, T_world_body->translation().x(),
                  T_world_body->translation().y(), T_world_body->translation().z());
    }
    pending.pop_front();
  }
}

// The control thread at 100 Hz until the camera is done and every frame is handed over. The goal (if
// any) is set once the first pose is known.
ControlTally controlLoop(Shared& shared, Navigator& nav, const std::optional<Eigen::Vector3d>& goal) {
  ControlTally tally;
  std::deque<ContactEvent> pending;
  bool goal_set = false;
  const auto period = std::chrono::milliseconds(10);  // control at 100 Hz
  for (auto tick = Clock::now();; tick += period) {
    std::this_thread::sleep_until(tick);
    addFrames(shared, nav, tally);
    addContactEvents(shared, pending, nav, tally);
    const double t = shared.now();
    const std::optional<VehicleState> state = latestState(shared);
    if (state) {
      if (!goal_set && goal) {
        nav.setGoal(*goal);
        goal_set = true;
      }
      const NavigatorCommand cmd = nav.step(t, *state);
      tally.commands += cmd.new_trajectory ? 1 : 0;
      if (cmd.mode != tally.mode)
        std::printf("t = %6.3f s  navigator: %s (%s)\n", t, toString(cmd.mode), cmd.reason.c_str());
      tally.mode = cmd.mode;
    }
    if (shared.camera_done) {
      const std::lock_guard<std::mutex> lock(shared.frames_mutex);
      if (shared.frames.empty()) break;
    }
  }
  return tally;
}

void printSummary(const ControlTally& tally, const Shared& shared, const SensorStats& st,
                  const FlexContactDetector& flex, const Navigator& nav) {
  std::vector<double> sorted = tally.latency_ms;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  const double worst = sorted.empty() ? 0.0 : sorted.back();
  std::printf("frames: %zu processed, %ld dropped; latency median %.1f ms, max %.1f ms\n",
              tally.latency_ms.size(), shared.frames_dropped, median, worst);
  std::printf("adc: %ld samples, %llu skipped lines, %llu disconnects; detector %s\n", shared.samples,
              static_cast<unsigned long long>(st.skipped.total()),
              static_cast<unsigned long long>(st.disconnects),
              flex.calibrated() ? "calibrated" : "NOT calibrated");
  std::printf("contact events: %ld contact, %ld release, %ld fault, %ld without a pose\n", tally.contacts,
              tally.releases, tally.faults, tally.without_pose);
  std::printf("navigator: %zu surfaces, %ld new trajectories, %d unexpected contacts, final mode %s\n",
              nav.surfaces().surfaces().size(), tally.commands, nav.stats().unexpected_contacts,
              toString(tally.mode));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 6) {
    std::fprintf(stderr, "usage: %s SEQUENCE_DIR SERIAL_PORT [GOAL_X GOAL_Y GOAL_Z]\n", argv[0]);
    return 1;
  }
  try {
    TumSequenceReader reader(argv[1]);
    Shared shared;
    NavigatorConfig config;
    config.volumetric.pixel_stride = 2;
    Navigator nav(reader.camera().intrinsics, config);
    const ContactGeometry geometry(config.contact);

    SerialAdcConfig adc;
    adc.port = argv[2];
    adc.protocol.modules = geometry.modules();
    SerialAdcContactSensor sensor(adc, shared.epoch);  // stamps in the example's time base
    FlexContactDetector flex(geometry.modules());
    ContactMonitor monitor(sensor, flex);
    std::optional<Eigen::Vector3d> goal;
    if (argc == 6) goal = Eigen::Vector3d(std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5]));

    std::thread contact(contactThread, std::ref(monitor), std::ref(shared));
    std::thread camera(cameraThread, std::ref(reader), config.planning.touch.T_body_camera, std::ref(shared));
    const ControlTally tally = controlLoop(shared, nav, goal);
    shared.stop = true;
    camera.join();
    contact.join();
    printSummary(tally, shared, sensor.stats(), flex, nav);
    return 0;
  } catch (const glassnav::Error& e) {
    std::fprintf(stderr, "06_serial_adc_loop: %s\n", e.what());
    return 1;
  }
}
