// glassnav-contact end to end: the built tool against a pty and against recordings.
#ifdef GLASSNAV_CONTACT_TOOL

#include "contact_test_support.hpp"
#include "spawn.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <sstream>
#include <utility>

using namespace glassnav::test;
using namespace std::chrono_literals;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

/// Starts the tool with stdout and stderr going to files.
pid_t spawnTool(std::vector<std::string> args, const std::string& out, const std::string& err) {
  args.insert(args.begin(), GLASSNAV_CONTACT_TOOL);
  const pid_t pid = spawnProcess(std::move(args), out, err);
  REQUIRE(pid > 0);
  return pid;
}

/// Exit code of `pid`, or -1 if it had to be killed after `limit`, -2 if it died by a signal.
int waitExit(pid_t pid, std::chrono::milliseconds limit = 10000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(5ms);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
}

template <typename Pred>
bool waitFor(Pred pred, std::chrono::milliseconds limit = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

/// The count N of "recorded N samples" in the tool's stderr, or -1.
long recordedCount(const std::string& err) {
  const auto p = err.find("recorded ");
  return p == std::string::npos ? -1 : std::stol(err.substr(p + 9));
}

std::size_t csvRows(const std::string& path) {
  return lines(slurp(path)).size() - 1;
}

int runTool(const std::vector<std::string>& args, const TempDir& dir, std::string* out = nullptr,
            std::string* err = nullptr) {
  const std::string o = dir.file("run.out"), e = dir.file("run.err");
  const int rc = waitExit(spawnTool(args, o, e));
  if (out) *out = slurp(o);
  if (err) *err = slurp(e);
  return rc;
}
}  // namespace

TEST_CASE("glassnav-contact --help documents the contract", "[contact][tool]") {
  TempDir dir;
  std::string out;
  REQUIRE(runTool({"--help"}, dir, &out) == 0);
  for (const char* opt :
       {"--port", "--baud", "--modules", "--json", "--record", "--replay", "--plot", "--duration"})
    CHECK_THAT(out, Catch::Contains(opt));
  CHECK(runTool({}, dir) == 2);
}

TEST_CASE("glassnav-contact live on a pty: JSON lines flushed at once, SIGINT flushes, replay agrees",
          "[contact][tool]") {
  Pty pty;
  TempDir dir;
  const std::string rec = dir.file("rec.csv"), out = dir.file("live.out"), err = dir.file("live.err");
  const std::vector<std::string> detector = {"--calibration", "0.15", "--stall-timeout", "5"};
  std::vector<std::string> args = {"--port", pty.path, "--json", "--record", rec};
  args.insert(args.end(), detector.begin(), detector.end());
  const pid_t pid = spawnTool(args, out, err);
  REQUIRE(waitFor([&] { return slurp(err).find("calibrating") != std::string::npos; }));
  pty.write("\n");
  FlexProfile profile;
  stream(pty, profile.counts());
  // Both events appear while the tool still runs: each line is flushed as it is written.
  const bool seen = waitFor([&] { return lines(slurp(out)).size() >= 2; });
  ::kill(pid, SIGINT);
  REQUIRE(waitExit(pid) == 0);
  REQUIRE(seen);
  const std::string live = slurp(out), live_err = slurp(err);
  INFO(live_err);
  CHECK_THAT(live_err, Catch::Contains("calibrated module 0"));
  CHECK_THAT(live_err, Catch::Contains("stopped by signal"));

  const auto ev = lines(live);
  REQUIRE(ev.size() == 2);
  const auto on = nlohmann::json::parse(ev[0]), off = nlohmann::json::parse(ev[1]);
  CHECK(on.size() == 5);
  CHECK(on["event"] == "contact");
  CHECK(on["module"] == 0);
  CHECK(on["value"].get<double>() > on["threshold"].get<double>());
  CHECK(off["event"] == "release");
  CHECK(off["t"].get<double>() > on["t"].get<double>());
  CHECK(ev[0].rfind("{\"t\": ", 0) == 0);
  CHECK_THAT(ev[0], Catch::Contains(", \"event\": \"contact\", \"module\": 0, \"value\": "));

  // The recording holds every processed sample, then reproduces the live events exactly.
  const long recorded = recordedCount(live_err);
  CHECK(recorded >= profile.bump_end);
  CHECK(csvRows(rec) == static_cast<std::size_t>(recorded));
  std::vector<std::string> replay = {"--replay", rec, "--json"};
  replay.insert(replay.end(), detector.begin(), detector.end());
  std::string replayed;
  REQUIRE(runTool(replay, dir, &replayed) == 0);
  CHECK(replayed == live);
}

TEST_CASE("glassnav-contact ends cleanly on SIGTERM with the recording complete", "[contact][tool]") {
  Pty pty;
  TempDir dir;
  const std::string rec = dir.file("rec.csv"), err = dir.file("term.err");
  const pid_t pid = spawnTool({"--port", pty.path, "--record", rec}, dir.file("term.out"), err);
  REQUIRE(waitFor([&] { return slurp(err).find("calibrating") != std::string::npos; }));
  pty.write("\n");
  FlexProfile profile;
  profile.samples = 100;
  stream(pty, profile.counts(), 10, std::chrono::microseconds(2000));
  std::this_thread::sleep_for(200ms);
  ::kill(pid, SIGTERM);
  REQUIRE(waitExit(pid) == 0);
  const std::string e = slurp(err);
  INFO(e);
  CHECK_THAT(e, Catch::Contains("stopped by signal"));
  CHECK_THAT(e, Catch::Contains("skipped lines: 1 ("));  // the line joined mid-way after opening
  const long recorded = recordedCount(e);
  CHECK(recorded > 0);
  CHECK(csvRows(rec) == static_cast<std::size_t>(recorded));
  CHECK(slurp(rec).rfind("t,v0,v1\n", 0) == 0);
}

TEST_CASE("glassnav-contact: a device that vanishes and comes back gives fault, then recovered",
          "[contact][tool]") {
  TempDir dir;
  const std::string link = dir.file("ttyFLEX"), out = dir.file("v.out"), err = dir.file("v.err");
  auto first = std::make_unique<Pty>();
  repoint(link, first->path);
  const pid_t pid = spawnTool({"--port", link, "--json", "--calibration", "0.05", "--stall-timeout", "5",
                               "--reconnect-backoff", "0.005", "--reconnect-max", "0.02"},
                              out, err);
  REQUIRE(waitFor([&] { return slurp(err).find("calibrating") != std::string::npos; }));
  FlexProfile rest;
  rest.samples = 120;
  rest.bump = 0;
  first->write("\n");
  stream(*first, rest.counts());
  const bool calibrated =
      waitFor([&] { return slurp(err).find("calibrated module 1") != std::string::npos; });
  repoint(link, dir.file("absent"));  // unplugged: the node goes, then the device
  first.reset();
  const bool faulted = waitFor([&] { return lines(slurp(out)).size() >= 2; });
  Pty second;
  repoint(link, second.path);
  const bool reopened = waitFor([&] { return slurp(err).find("open again") != std::string::npos; });
  second.write("\n");
  stream(second, rest.counts());
  const bool recovered = waitFor([&] { return lines(slurp(out)).size() >= 4; });
  ::kill(pid, SIGINT);
  REQUIRE(waitExit(pid) == 0);
  INFO(slurp(err));
  CHECK(calibrated);
  CHECK(faulted);
  CHECK(reopened);
  REQUIRE(recovered);
  const auto ev = lines(slurp(out));
  REQUIRE(ev.size() == 4);
  const std::vector<std::string> expect = {"fault", "fault", "recovered", "recovered"};
  for (std::size_t k = 0; k < ev.size(); ++k) {
    const auto j = nlohmann::json::parse(ev[k]);
    CHECK(j["event"] == expect[k]);
    CHECK(j["module"] == static_cast<int>(k % 2));
  }
  CHECK_THAT(slurp(err), Catch::Contains("disconnects 1, reconnects 1"));
}

TEST_CASE("glassnav-contact --duration bounds a live run", "[contact][tool]") {
  Pty pty;
  TempDir dir;
  std::string err;
  REQUIRE(runTool({"--port", pty.path, "--duration", "0.2"}, dir, nullptr, &err) == 0);
  CHECK_THAT(err, Catch::Contains("0 samples"));
  CHECK_THAT(err, Catch::Contains("ended before calibration"));
}

TEST_CASE("glassnav-contact replay: human view, --plot PNG, errors name file and line", "[contact][tool]") {
  TempDir dir;
  const std::string csv = dir.file("in.csv");
  {
    std::ofstream f(csv);
    f << "t,v0,v1\n";
    for (int i = 0; i < 2000; ++i) f << i * 1e-3 << "," << ((i >= 1200 && i < 1400) ? 1.5 : 1.2) << ",1.0\n";
  }
  std::string out, err;
  REQUIRE(runTool({"--replay", csv, "--plot", dir.file("p.png")}, dir, &out, &err) == 0);
  CHECK_THAT(out, Catch::Contains("module 0  contact"));
  CHECK_THAT(out, Catch::Contains("module 0  release"));
  CHECK(slurp(dir.file("p.png")).rfind("\x89PNG", 0) == 0);

  std::ofstream(dir.file("bad.csv")) << "t,v0,v1\n0,1,1\n0.001,1\n";
  REQUIRE(runTool({"--replay", dir.file("bad.csv")}, dir, nullptr, &err) == 1);
  CHECK_THAT(err, Catch::Contains(dir.file("bad.csv") + ":3: expected 3 fields"));
  REQUIRE(runTool({"--replay", csv, "--modules", "3"}, dir, nullptr, &err) == 1);
  CHECK_THAT(err, Catch::Contains("--modules 3 but"));
  REQUIRE(runTool({"--port", dir.file("nope")}, dir, nullptr, &err) == 1);
  CHECK_THAT(err, Catch::Contains("cannot open '" + dir.file("nope") + "'"));
}

#endif  // GLASSNAV_CONTACT_TOOL
