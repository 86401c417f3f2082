// SerialAdcContactSensor against real pseudo-terminals: the test writes the line protocol into the master
// side, the sensor reads the slave side like a serial device.
#include "glassnav/contact/contact_monitor.hpp"
#include "glassnav/contact/replay.hpp"
#include "glassnav/contact/serial_adc.hpp"
#include "glassnav/error.hpp"

#include "contact_test_support.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <thread>

using namespace glassnav;
using namespace glassnav::test;
using namespace std::chrono_literals;

namespace {
SerialAdcConfig configFor(const std::string& path) {
  SerialAdcConfig c;
  c.port = path;
  c.reconnect_initial_backoff = 0.005;
  c.reconnect_max_backoff = 0.02;
  return c;
}

/// Polls until `done()` or `limit` passes; returns the last status.
template <typename Done>
ReadStatus pollUntil(ContactMonitor& m, std::vector<ContactSample>& s, std::vector<ContactEvent>& e,
                     Done done, std::chrono::milliseconds limit = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  ReadStatus st = ReadStatus::Ok;
  while (!done() && std::chrono::steady_clock::now() < end) st = m.poll(0.02, s, e);
  return st;
}

std::size_t countOf(const std::vector<ContactEvent>& ev, ContactEventType type, int module) {
  std::size_t n = 0;
  for (const auto& e : ev) n += e.type == type && e.module == module;
  return n;
}
}  // namespace

TEST_CASE("live over a pty: calibration, one onset and release per bump, replay agrees",
          "[contact][serial]") {
  Pty pty;
  TempDir dir;
  SerialAdcContactSensor sensor(configFor(pty.path));
  CHECK(sensor.connected());
  FlexDetectorConfig dc;
  dc.calibration_duration = 0.15;
  dc.stall_timeout = 5.0;  // the writer thread may be descheduled on a busy machine: no stall faults here
  FlexContactDetector detector(2, dc);
  ContactMonitor monitor(sensor, detector);

  FlexProfile profile;  // rest noise, a 60-sample bump on module 0 from sample 200
  const auto counts = profile.counts();
  std::thread writer([&] {
    pty.write("\n");  // ends the line the sensor discards after opening
    stream(pty, counts);
  });
  std::vector<ContactSample> samples;
  std::vector<ContactEvent> events;
  pollUntil(monitor, samples, events, [&] { return samples.size() >= counts.size(); });
  writer.join();

  REQUIRE(samples.size() == counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    CHECK(samples[i].values[0] == counts[i][0] * (3.3 / 4095.0));
    if (i > 0) CHECK(samples[i].t >= samples[i - 1].t);
  }
  CHECK(sensor.stats().skipped.partial == 1);
  CHECK(sensor.stats().skipped.total() == 1);
  REQUIRE(detector.calibrated());
  CHECK(detector.state(0).baseline == Approx(1500 * 3.3 / 4095).epsilon(1e-3));

  // Noise at rest gives nothing; the bump gives exactly one contact and one release on module 0.
  CHECK(countOf(events, ContactEventType::Contact, 0) == 1);
  CHECK(countOf(events, ContactEventType::Release, 0) == 1);
  CHECK(countOf(events, ContactEventType::Contact, 1) == 0);
  CHECK(events.size() == 2);
  REQUIRE(events.size() >= 1);
  // Onset within the debounce window after the first sample beyond the threshold.
  std::size_t first_beyond = 0;
  while (first_beyond < samples.size() && !(samples[first_beyond].values[0] > events[0].threshold))
    ++first_beyond;
  REQUIRE(first_beyond < samples.size());
  CHECK(first_beyond == static_cast<std::size_t>(profile.bump_begin));
  CHECK(events[0].t >= samples[first_beyond].t);
  CHECK(events[0].t == samples[first_beyond + dc.debounce_samples - 1].t);

  // Replaying a recording of the same samples gives the same events.
  const std::string rec = dir.file("live.csv");
  {
    ContactCsvWriter w(rec, 2);
    for (const auto& s : samples) w.write(s);
  }
  ReplayContactSensor replay(rec);
  FlexContactDetector det2(2, dc);
  ContactMonitor m2(replay, det2);
  std::vector<ContactSample> s2;
  std::vector<ContactEvent> e2;
  while (m2.poll(0.0, s2, e2) != ReadStatus::EndOfStream) {
  }
  REQUIRE(e2.size() == events.size());
  for (std::size_t k = 0; k < e2.size(); ++k) {
    CHECK(e2[k].t == events[k].t);
    CHECK(e2[k].type == events[k].type);
    CHECK(e2[k].value == events[k].value);
    CHECK(e2[k].threshold == events[k].threshold);
  }
}

TEST_CASE("garbage on the line is counted and skipped, never a sample", "[contact][serial]") {
  Pty pty;
  SerialAdcContactSensor sensor(configFor(pty.path));
  FlexContactDetector detector(2);
  ContactMonitor monitor(sensor, detector);
  const std::string junk = std::string("\n") + "100,200\r\n" + "hello\n" + "1,2,3\n" + "9999,1\n" +
                           std::string("\x01\x02\xfe\xff\x00,\n", 7) + std::string(500, '7') + "\n" + "\n" +
                           "300 400\n";
  pty.write(junk);
  std::vector<ContactSample> samples;
  std::vector<ContactEvent> events;
  pollUntil(monitor, samples, events, [&] { return sensor.stats().lines >= 9; });
  REQUIRE(samples.size() == 2);
  CHECK(samples[0].values == std::vector<double>{100 * (3.3 / 4095), 200 * (3.3 / 4095)});
  CHECK(samples[1].values == std::vector<double>{300 * (3.3 / 4095), 400 * (3.3 / 4095)});
  const SensorStats st = sensor.stats();
  CHECK(st.skipped.partial == 1);
  CHECK(st.skipped.bad_token == 2);
  CHECK(st.skipped.wrong_field_count == 1);
  CHECK(st.skipped.out_of_range == 1);
  CHECK(st.skipped.overlong == 1);
  CHECK(st.skipped.empty == 1);
  CHECK(st.samples == 2);
  CHECK(st.bytes == junk.size());
  CHECK(events.empty());
}

TEST_CASE("a device that vanishes and comes back gives fault, then recovered", "[contact][serial]") {
  TempDir dir;
  const std::string link = dir.file("ttyFLEX");
  auto first = std::make_unique<Pty>();
  repoint(link, first->path);
  SerialAdcContactSensor sensor(configFor(link));
  FlexDetectorConfig dc;
  dc.stall_timeout = 5.0;  // the loss must be reported by the backend, not by a stall
  FlexContactDetector detector(2, dc);
  detector.setCalibration(0, 1.0, 0.0);
  detector.setCalibration(1, 1.0, 0.0);
  ContactMonitor monitor(sensor, detector);
  std::vector<ContactSample> samples;
  std::vector<ContactEvent> events;

  first->write("\n1241,1241\n1241,1241\n");
  pollUntil(monitor, samples, events, [&] { return samples.size() >= 2; });
  REQUIRE(samples.size() == 2);
  CHECK(events.empty());

  // Unplugged: the device node goes away (as udev removes /dev/ttyUSB0), then the device. The link must not
  // keep naming the old pty: its number may be handed to another process's new pty.
  repoint(link, dir.file("absent"));
  first.reset();
  ReadStatus st = pollUntil(monitor, samples, events, [&] { return !events.empty(); });
  CHECK(st == ReadStatus::LinkLost);
  REQUIRE(events.size() == 2);
  for (int m = 0; m < 2; ++m) {
    CHECK(events[static_cast<std::size_t>(m)].type == ContactEventType::Fault);
    CHECK(events[static_cast<std::size_t>(m)].reason == FaultReason::LinkLost);
    CHECK(events[static_cast<std::size_t>(m)].module == m);
  }
  CHECK_FALSE(sensor.connected());
  CHECK(monitor.poll(0.03, samples, events) == ReadStatus::Offline);  // retrying, with back-off

  Pty second;  // plugged in again: a new device node behind the same path
  repoint(link, second.path);
  pollUntil(monitor, samples, events, [&] { return sensor.connected(); });
  REQUIRE(sensor.connected());
  second.write("\n1241,1241\n1241,1241\n1241,1241\n1241,1241\n");
  pollUntil(monitor, samples, events, [&] { return events.size() >= 4; });
  REQUIRE(events.size() == 4);
  CHECK(events[2].type == ContactEventType::Recovered);
  CHECK(events[3].type == ContactEventType::Recovered);
  CHECK(events[2].t > events[0].t);
  CHECK(sensor.stats().disconnects == 1);
  CHECK(sensor.stats().reconnects == 1);
  CHECK(samples.size() == 6);
}

TEST_CASE("SerialAdcContactSensor errors name the port, the OS error and bad settings", "[contact][serial]") {
  TempDir dir;
  const std::string missing = dir.file("ttyNONE");
  CHECK_THROWS_WITH(SerialAdcContactSensor(configFor(missing)),
                    "SerialAdcContactSensor: cannot open '" + missing + "': No such file or directory");
  const std::string plain = dir.file("plain.txt");
  std::ofstream(plain) << "512,498\n";
  CHECK_THROWS_WITH(SerialAdcContactSensor(configFor(plain)),
                    Catch::StartsWith("SerialAdcContactSensor: cannot open '" + plain + "': not a terminal"));
  Pty pty;
  SerialAdcConfig c = configFor(pty.path);
  c.baud = 12345;
  CHECK_THROWS_WITH(SerialAdcContactSensor(c), Catch::StartsWith("baud rate 12345 bit/s is not a supported"));
  c = configFor(pty.path);
  c.reconnect_max_backoff = 0.001;
  CHECK_THROWS_WITH(c.validate(), Catch::StartsWith("SerialAdcConfig.reconnect_max_backoff must be >="));
  CHECK(baudConstant(9600) == B9600);
}
