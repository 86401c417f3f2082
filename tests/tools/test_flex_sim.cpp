// The simulated flex modules through the real FlexContactDetector: rest, bending, contact onset,
// determinism and fault injection.
#include "sim_test_support.hpp"

#include "glassnav/contact/contact_monitor.hpp"
#include "glassnav/error.hpp"
#include "glassnav/planning/touch_action.hpp"
#include "glassnav/sim/flex_sensor_sim.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace glassnav;

namespace {

struct Rig {
  SceneTruth truth{test::paneRoom()};
  SimFlexSensorConfig config;
  std::unique_ptr<SimulatedFlexSensor> sensor;
  std::unique_ptr<FlexContactDetector> detector;
  std::unique_ptr<ContactMonitor> monitor;
  std::vector<ContactSample> samples;
  std::vector<ContactEvent> events;

  explicit Rig(SimFlexSensorConfig c = {}) : config(c) {
    sensor = std::make_unique<SimulatedFlexSensor>(truth, ContactGeometryConfig{}, config);
    detector = std::make_unique<FlexContactDetector>(sensor->modules());
    monitor = std::make_unique<ContactMonitor>(*sensor, *detector);
  }
  // Advances to `t` with the body at x = `x` facing +x, toward the glass at x = 3 (tips 0.35 m ahead).
  void at(double t, double x, double speed = 0.0) {
    sensor->advance(t, TouchActionPlanner::bodyPose({x, 0, 1.5}, 0.0), speed);
    monitor->poll(0.0, samples, events);
  }
};

}  // namespace

TEST_CASE("SimulatedFlexSensor: at rest the detector calibrates and reports nothing", "[flex]") {
  Rig rig;
  for (int k = 0; k <= 200; ++k) rig.at(k * 0.02, 2.0);  // 4 s, 0.65 m in front of the glass
  CHECK(rig.detector->calibrated());
  CHECK(rig.events.empty());
  CHECK(rig.samples.size() == 400);  // 100 Hz
  for (int m = 0; m < 2; ++m) {
    const ModuleState& s = rig.detector->state(m);
    CHECK(s.baseline == Approx(1.45 + m * -0.04).margin(0.003));
    CHECK(s.sigma == Approx(0.004).margin(0.0015));
  }
  // Samples are quantised to the 12-bit ADC.
  const double lsb = 3.3 / 4095.0;
  for (double v : rig.samples.back().values) CHECK(std::abs(v / lsb - std::round(v / lsb)) < 1e-6);
}

TEST_CASE("SimulatedFlexSensor: bending follows atan(depth / length)", "[flex]") {
  SimFlexSensorConfig c;
  c.noise_sigma = 0.0;
  c.vibration_sigma = 0.0;
  Rig rig(c);
  rig.at(0.0, 2.67);
  rig.at(0.01, 2.67);  // tips at x = 3.02: 2 cm into the glass
  REQUIRE(rig.samples.size() == 1);
  const double expected = 1.45 + 2.0 * std::atan2(0.02, 0.114);
  CHECK(rig.samples[0].values[0] == Approx(expected).margin(3.3 / 4095));
  CHECK(rig.sensor->penetration(0).kind == TruthKind::Glass);
  CHECK(rig.sensor->penetration(0).depth == Approx(0.02).margin(1e-9));
  CHECK(rig.sensor->penetration(1).depth == Approx(0.02).margin(1e-9));
}

TEST_CASE("SimulatedFlexSensor: a touch at v_touch is detected within a few millimetres", "[flex]") {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SimFlexSensorConfig c;
    c.seed = seed;
    Rig rig(c);
    for (int k = 0; k <= 75; ++k) rig.at(k * 0.02, 2.0);  // calibrate for 1.5 s
    REQUIRE(rig.detector->calibrated());
    REQUIRE(rig.events.empty());
    double t = 1.5, x = 2.0;
    while (rig.events.empty() && x < 2.75) {
      t += 0.02;
      x += 0.2 * 0.02;
      rig.at(t, x, 0.2);
    }
    REQUIRE_FALSE(rig.events.empty());
    const ContactEvent& e = rig.events.front();
    CHECK(e.type == ContactEventType::Contact);
    // The tip is at x + 0.35; glass at 3.0. Onset needs δ = 0.05 V ≈ 2.9 mm of bending, then 3 samples (2 mm
    // apart).
    const double depth = rig.sensor->bodyPoseAt(e.t).translation().x() + 0.35 - 3.0;
    CHECK(depth > 0.0);
    CHECK(depth < 0.010);
  }
}

TEST_CASE("SimulatedFlexSensor: the same seed gives the same samples", "[flex]") {
  Rig a, b;
  SimFlexSensorConfig other;
  other.seed = 99;
  Rig c(other);
  for (int k = 0; k <= 50; ++k) {
    a.at(k * 0.02, 2.0, 0.5);
    b.at(k * 0.02, 2.0, 0.5);
    c.at(k * 0.02, 2.0, 0.5);
  }
  REQUIRE(a.samples.size() == b.samples.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    CHECK(a.samples[i].values == b.samples[i].values);
    differs = differs || a.samples[i].values != c.samples[i].values;
  }
  CHECK(differs);
}

TEST_CASE("SimulatedFlexSensor: a broken wire is a rail fault, then recovers", "[flex]") {
  SimFlexSensorConfig c;
  c.fault_start = 2.0;
  c.fault_end = 2.5;
  Rig rig(c);
  for (int k = 0; k <= 200; ++k) rig.at(k * 0.02, 2.0);
  int faults = 0, recovered = 0, contacts = 0;
  for (const auto& e : rig.events) {
    faults += e.type == ContactEventType::Fault;
    recovered += e.type == ContactEventType::Recovered;
    contacts += e.type == ContactEventType::Contact;
  }
  CHECK(faults == 2);
  CHECK(recovered == 2);
  CHECK(contacts == 0);
  CHECK(rig.events.front().reason == FaultReason::Rail);
}

TEST_CASE("SimFlexSensorConfig::validate names the field", "[flex]") {
  SimFlexSensorConfig c;
  c.sample_rate = 0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("SimFlexSensorConfig.sample_rate"));
  c = {};
  c.rest_voltage = 3.4;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("SimFlexSensorConfig.rest_voltage"));
  c = {};
  c.module_length = -1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("SimFlexSensorConfig.module_length"));
  const SceneTruth truth(test::paneRoom());
  SimulatedFlexSensor s(truth, {});
  s.advance(1.0, Eigen::Isometry3d::Identity(), 0.0);
  CHECK_THROWS_WITH(s.advance(0.5, Eigen::Isometry3d::Identity(), 0.0), Catch::Contains("backwards"));
}
