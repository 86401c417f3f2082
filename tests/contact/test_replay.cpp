#include "glassnav/contact/contact_monitor.hpp"
#include "glassnav/contact/replay.hpp"
#include "glassnav/error.hpp"

#include "contact_test_support.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <random>

using namespace glassnav;
using glassnav::test::TempDir;

namespace {
void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::vector<ContactSample> readAll(ReplayContactSensor& r) {
  std::vector<ContactSample> out;
  while (r.read(out, 0.0) != ReadStatus::EndOfStream) {
  }
  return out;
}
}  // namespace

TEST_CASE("a recording replays bit-identical samples", "[contact][replay]") {
  TempDir dir;
  const std::string path = dir.file("rec.csv");
  const std::uint32_t seed = 42;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 3.3);
  std::vector<ContactSample> in;
  double t = 0.0;
  for (int i = 0; i < 2000; ++i) {
    t += std::round(u(rng) * 1e3) / 1e6;  // µs-stamped like SerialAdcContactSensor
    in.push_back({t, {u(rng), u(rng), i * (3.3 / 4095.0)}});
  }
  {
    ContactCsvWriter w(path, 3);
    for (const auto& s : in) w.write(s);
    CHECK(w.rows() == in.size());
  }
  ReplayContactSensor r(path, 100);
  CHECK(r.modules() == 3);
  CHECK(r.progress() < 0.01);
  const auto out = readAll(r);
  REQUIRE(out.size() == in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    REQUIRE(out[i].t == in[i].t);
    REQUIRE(out[i].values == in[i].values);
  }
  CHECK(r.now() == in.back().t);
  CHECK(r.progress() == 1.0);
  CHECK(r.stats().samples == in.size());
  std::ifstream f(path);
  std::string header;
  std::getline(f, header);
  CHECK(header == "t,v0,v1,v2");
  CHECK(contactCsvHeader(2) == "t,v0,v1");
}

TEST_CASE("replay accepts hand-written CSV: spaces, CRLF, blank lines", "[contact][replay]") {
  TempDir dir;
  writeText(dir.file("a.csv"), "t, v0, v1\r\n0.0, 1.0, 2\r\n\r\n0.5,1.5,2.5\n\n");
  ReplayContactSensor r(dir.file("a.csv"));
  const auto s = readAll(r);
  REQUIRE(s.size() == 2);
  CHECK(s[1].t == 0.5);
  CHECK(s[1].values == std::vector<double>{1.5, 2.5});
}

TEST_CASE("replay errors name the file, line and value", "[contact][replay]") {
  TempDir dir;
  const auto check = [&](const std::string& text, const std::string& message) {
    const std::string path = dir.file("bad.csv");
    writeText(path, text);
    INFO(text);
    CHECK_THROWS_WITH(
        [&] {
          ReplayContactSensor r(path);
          readAll(r);
        }(),
        path + message);
  };
  check("", ":1: empty file, expected the header t,v0,v1,...");
  check("time,a,b\n", ":1: header 'time,a,b' is not t,v0,v1,... with 1 to 16 modules");
  check("t,v0,v2\n", ":1: header 't,v0,v2' is not t,v0,v1,... with 1 to 16 modules");
  check("t\n", ":1: header 't' is not t,v0,v1,... with 1 to 16 modules");
  check("t,v0,v1\n0,1,2\n0.1,1\n", ":3: expected 3 fields (t and 2 values), got 2");
  check("t,v0,v1\n0,1,x2\n", ":2: field v1 'x2' is not a finite number");
  check("t,v0,v1\n0,nan,1\n", ":2: field v0 'nan' is not a finite number");
  check("t,v0,v1\n1,1,1\n0.5,1,1\n", ":3: time 0.5 s is before the previous row's 1 s");
  CHECK_THROWS_WITH(
      ReplayContactSensor(dir.file("missing.csv")),
      dir.file("missing.csv") + ": cannot open the contact recording: No such file or directory");
}

TEST_CASE("ContactMonitor on a replay gives the detector's events, stalls included", "[contact][replay]") {
  TempDir dir;
  const std::string path = dir.file("gap.csv");
  FlexDetectorConfig c;
  c.calibration_duration = 0.1;
  std::vector<ContactSample> samples;
  for (int i = 0; i < 1000; ++i) {
    if (i >= 400 && i < 700) continue;  // 0.3 s without samples
    const double bump = (i >= 200 && i < 260) ? 0.4 : 0.0;
    samples.push_back({i * 1e-3, {1.0 + bump + ((i % 3) - 1) * 1e-3, 2.0}});
  }
  {
    ContactCsvWriter w(path, 2);
    for (const auto& s : samples) w.write(s);
  }
  FlexContactDetector direct(2, c);
  std::vector<ContactEvent> expected;
  for (const auto& s : samples) direct.process(s, expected);

  ReplayContactSensor replay(path, 64);
  FlexContactDetector det(2, c);
  ContactMonitor monitor(replay, det);
  std::vector<ContactSample> got_samples;
  std::vector<ContactEvent> got;
  while (monitor.poll(0.0, got_samples, got) != ReadStatus::EndOfStream) {
  }
  CHECK(got_samples.size() == samples.size());
  REQUIRE(got.size() == expected.size());
  REQUIRE(got.size() == 6);  // contact, release, 2 × stall fault, 2 × recovered
  for (std::size_t k = 0; k < got.size(); ++k) {
    CHECK(got[k].t == expected[k].t);
    CHECK(got[k].type == expected[k].type);
    CHECK(got[k].module == expected[k].module);
    CHECK(got[k].value == expected[k].value);
  }
  CHECK(got[2].reason == FaultReason::Stall);
  CHECK(got[2].t == Approx(0.399 + 0.2));

  FlexContactDetector three(3, c);
  CHECK_THROWS_WITH(ContactMonitor(replay, three),
                    "ContactMonitor: the sensor has 2 modules but the detector 3");
}
