// glassnav-sim end to end: the run JSON, the benchmark outputs, plots, the octomap and the exit codes.
#ifdef GLASSNAV_SIM_TOOL

#include "glassnav/sim/benchmark.hpp"
#include "glassnav/sim/scene_truth.hpp"
#include "glassnav/sim/simulator.hpp"
#include "sim_test_support.hpp"
#include "shell_tool.hpp"
#include "spawn.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/wait.h>

#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

using namespace glassnav;

namespace {

std::string slurp(const std::filesystem::path& path) {
  return test::readText(path);
}

/// Runs the tool with stdout and stderr into files of `dir`; returns its exit code (-1: killed by a signal).
int runTool(std::vector<std::string> args, const test::SimTempDir& dir) {
  args.insert(args.begin(), GLASSNAV_SIM_TOOL);
  const pid_t pid =
      test::spawnProcess(std::move(args), (dir / "stdout.txt").string(), (dir / "stderr.txt").string());
  REQUIRE(pid > 0);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void checkRunObject(const nlohmann::json& j) {
  for (const char* key :
       {"scene", "method", "policy", "seed", "goals", "reached_all", "terminated_safely", "duration_s",
        "path_length_m", "contacts", "impacts", "collisions", "touches", "surfaces", "peak_rss_mb",
        "min_clearance_m", "speed_at_min_clearance_mps", "min_clearance_time_s", "last_resort_stops"})
    CHECK(j.contains(key));
  // Every bundled scene has geometry, so the clearance is a number; a collision is a negative one.
  REQUIRE(j.at("min_clearance_m").is_number());
  CHECK((j.at("min_clearance_m").get<double>() < 0) == (j.at("collisions").get<int>() > 0));
  CHECK(j.at("speed_at_min_clearance_mps").get<double>() >= 0);
  CHECK(j.at("last_resort_stops").get<int>() >= 0);
  for (const auto& g : j.at("goals")) {
    CHECK(g.contains("goal"));
    CHECK(g.contains("reached"));
    const std::string status = g.at("status");
    CHECK((status == "reached" || status == "no_path" || status == "timeout" || status == "collision"));
  }
  for (const auto& t : j.at("touches")) {
    CHECK(t.contains("surface"));
    CHECK(t.at("point").size() == 3);
    const std::string outcome = t.at("outcome");
    CHECK((outcome == "confirmed" || outcome == "invalidated" || outcome == "aborted"));
  }
  CHECK(j.at("peak_rss_mb").get<double>() > 0);
  // The wall time by stage: every stage non-negative, together the run's wall time.
  const auto& timing = j.at("timing");
  double sum = 0;
  for (const char* key :
       {"render", "depth_insertion", "detection", "surface_map", "planning", "navigator", "other"}) {
    REQUIRE(timing.contains(key));
    CHECK(timing.at(key).get<double>() >= -0.002);
    sum += timing.at(key).get<double>();
  }
  CHECK(sum == Approx(j.at("wall_time_s").get<double>()).margin(0.01));
  if (j.at("method") != "contact-based") CHECK(timing.at("detection").get<double>() > 0);
  CHECK(timing.at("render").get<double>() > 0);
  CHECK(timing.at("depth_insertion").get<double>() > 0);
}

// The progress lines of a tool's stderr ("[k/n] ..."; OctoMap writes its own notes there too).
std::vector<std::string> progressLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);)
    if (line.rfind("[", 0) == 0) out.push_back(line);
  return out;
}

// The plot keeps everything it draws inside the image: its outermost columns and rows are background.
void checkPlotBorder(const std::filesystem::path& png) {
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  REQUIRE(!img.empty());
  const int border = 3;
  long drawn = 0;
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const bool edge = u >= img.cols - border || v >= img.rows - border || u < border || v < border;
      if (edge && img.at<cv::Vec3b>(v, u) != cv::Vec3b(255, 255, 255)) ++drawn;
    }
  INFO(png.string() << ": " << img.cols << "x" << img.rows);
  CHECK(drawn == 0);
}

}  // namespace

TEST_CASE("glassnav-sim: one run writes the JSON, the plot and the octomap", "[tool]") {
  test::SimTempDir dir;
  const int rc = runTool({test::bundledScene("sliding_window").string(), "--method", "proposed", "--policy",
                          "paper", "--seed", "3", "--json", (dir / "run.json").string(), "--plot",
                          (dir / "run.png").string(), "--octomap", (dir / "map.bt").string()},
                         dir);
  INFO(slurp(dir / "stderr.txt"));
  CHECK(rc == 0);
  const auto j = nlohmann::json::parse(slurp(dir / "run.json"));
  checkRunObject(j);
  CHECK(j.at("scene") == "sliding_window");
  CHECK(j.at("method") == "proposed");
  CHECK(j.at("policy") == "paper");
  CHECK(j.at("seed") == 3);
  CHECK(j.at("reached_all") == true);
  // Which half the first plan crosses depends on the seed; the open half must have been invalidated
  // to fly through, and a confirmation can only come from the glass half (y < 2.95 m).
  REQUIRE(j.at("touches").size() >= 1);
  int invalidated = 0;
  for (const auto& t : j.at("touches")) {
    if (t.at("outcome") == "invalidated") ++invalidated;
    if (t.at("outcome") == "confirmed") CHECK(t.at("point")[1].get<double>() < 2.95);
  }
  CHECK(invalidated == 1);
  // The clearance is sampled every simulation step, so no recorded track point (every 0.1 s, positions
  // to 1 mm) comes closer. Touching points are left out: there the touched glass is exempt.
  const SceneTruth truth(loadScene(test::bundledScene("sliding_window")));
  const double min_clearance = j.at("min_clearance_m");
  CHECK(min_clearance >= 0.0);
  CHECK(min_clearance < 1.0);
  for (const auto& p : j.at("track")) {
    if (p.at(4) == "touching") continue;
    const Eigen::Vector3d x(p.at(1).get<double>(), p.at(2).get<double>(), p.at(3).get<double>());
    const double d = truth.nearestObstacle(x, std::numeric_limits<double>::infinity()).distance;
    CHECK(d - SimulatorConfig{}.safety_radius >= min_clearance - 2e-3);
  }
  CHECK(std::filesystem::file_size(dir / "run.png") > 1000);
  checkPlotBorder(dir / "run.png");
  CHECK(std::filesystem::file_size(dir / "map.bt") > 100);
  CHECK(slurp(dir / "stdout.txt").find("reached") != std::string::npos);
  // stderr is a file, not a terminal: one progress line per finished goal, no carriage returns.
  const std::string err = slurp(dir / "stderr.txt");
  CHECK(err.find('\r') == std::string::npos);
  const std::size_t goals = j.at("goals").size();
  const auto progress = progressLines(err);
  REQUIRE(progress.size() == goals);
  for (std::size_t i = 0; i < goals; ++i)
    CHECK(progress[i].rfind("[" + std::to_string(i + 1) + "/" + std::to_string(goals) + "] ", 0) == 0);
}

TEST_CASE("glassnav-sim --benchmark: results.json, benchmark.md and one plot per method", "[tool]") {
  test::SimTempDir dir;
  const int rc = runTool({test::bundledScene("glass_door").string(), "--benchmark", "--runs", "1", "--out",
                          (dir / "bench").string()},
                         dir);
  const std::string err = slurp(dir / "stderr.txt");
  INFO(err);
  CHECK(rc == 0);
  // Without a terminal: one line per finished run, e.g. "[3/5] proposed/paper seed 1: 31.2 s simulated, ...".
  CHECK(err.find('\r') == std::string::npos);
  const auto progress = progressLines(err);
  REQUIRE(progress.size() == 5);
  for (std::size_t i = 0; i < progress.size(); ++i) {
    CHECK(progress[i].rfind("[" + std::to_string(i + 1) + "/5] ", 0) == 0);
    CHECK(progress[i].find(" seed 1: ") != std::string::npos);
    CHECK(progress[i].find(" s simulated, ") != std::string::npos);
    CHECK(progress[i].find(", reached 1/1") != std::string::npos);
  }
  const auto j = nlohmann::json::parse(slurp(dir / "bench" / "results.json"));
  CHECK(j.at("scene") == "glass_door");
  REQUIRE(j.at("runs").size() == 5);
  for (const auto& r : j.at("runs")) checkRunObject(r);
  REQUIRE(j.at("summary").size() == 5);
  for (const auto& s : j.at("summary")) {
    for (const char* key :
         {"method", "policy", "runs", "reached_all", "duration_s", "path_length_m", "contacts", "impacts",
          "collisions", "min_clearance_m", "speed_at_min_clearance_mps", "last_resort_stops"})
      CHECK(s.contains(key));
    CHECK(s.at("duration_s").contains("avg"));
    CHECK(s.at("duration_s").contains("std"));
    CHECK(s.at("policy").is_null() == (s.at("method") != "proposed"));
  }
  const std::string md = slurp(dir / "bench" / "benchmark.md");
  CHECK(md.find("| Method | Duration avg (s)") != std::string::npos);
  CHECK(md.find("| Min clearance (m) | Speed at min clearance (m/s) | Last-resort stops |") !=
        std::string::npos);
  CHECK(md.find("proposed (smart)") != std::string::npos);
  CHECK(slurp(dir / "stdout.txt").find("| contact-based |") != std::string::npos);
  for (const char* png :
       {"non-contact.png", "contact-based.png", "proposed_paper.png", "proposed_smart.png", "oracle.png"}) {
    REQUIRE(std::filesystem::exists(dir / "bench" / png));
    checkPlotBorder(dir / "bench" / png);
  }
  CHECK(j.at("cpu_time_s").get<double>() > 0);
  CHECK(j.at("timing").contains("render"));
  CHECK(md.find("time by stage") != std::string::npos);
}

TEST_CASE("glassnav-sim: a collision makes the exit code non-zero; bad input is exit code 1", "[tool]") {
  test::SimTempDir dir;
  // The start 0.2 m from the corridor wall: the safety sphere (0.25 m) is in the wall from the beginning.
  Scene scene = loadScene(test::bundledScene("glass_door"));
  scene.start = Eigen::Vector3d(1.5, 0.8, 1.2);
  saveScene(scene, dir / "scene.json");
  CHECK(runTool({(dir / "scene.json").string(), "--json", (dir / "run.json").string(), "--quiet"}, dir) == 2);
  CHECK(slurp(dir / "stderr.txt").empty());  // --quiet: no progress lines
  const auto j = nlohmann::json::parse(slurp(dir / "run.json"));
  CHECK(j.at("collisions").get<int>() >= 1);
  CHECK(j.at("terminated_safely") == false);
  // The sphere starts 0.05 m inside the wall: the clearance reads that (the vehicle rests there first).
  CHECK(j.at("min_clearance_m").get<double>() <= -0.05 + 1e-4);

  CHECK(runTool({(dir / "scene.json").string(), "--method", "tiercel"}, dir) == 1);
  CHECK(slurp(dir / "stderr.txt").find("unknown method 'tiercel'") != std::string::npos);
  CHECK(runTool({(dir / "missing.json").string()}, dir) != 0);
}

TEST_CASE("glassnav-sim --benchmark --scenes random:K --goals random:N: the protocol's smoke run", "[tool]") {
  test::SimTempDir dir;
  const int rc = runTool({"--benchmark", "--scenes", "random:2", "--goals", "random:3", "--runs", "1", "--out",
                          (dir / "p").string(), "--quiet"},
                         dir);
  INFO(slurp(dir / "stderr.txt"));
  CHECK(rc == 0);
  const auto j = nlohmann::json::parse(slurp(dir / "p" / "summary.json"));
  REQUIRE(j.at("cases").size() == 2);
  CHECK(j.at("protocol").at("scene_seed") == kHeldOutSceneSeed);
  // Scene k is family k of the generator with seed 7001 + k; each case has 3 sampled goals.
  CHECK(j.at("cases")[0].at("scene") == "random_7001");
  CHECK(j.at("cases")[1].at("scene") == "enclosure_7002");
  for (const auto& c : j.at("cases")) CHECK(c.at("goals").size() == 3);
  // Every method flew the same goals of its case.
  REQUIRE(j.at("runs").size() == 10);
  const auto full = nlohmann::json::parse(slurp(dir / "p" / "results.json"));
  for (const auto& r : full.at("runs")) {
    const auto& goals = j.at("cases")[r.at("case").get<std::size_t>()].at("goals");
    REQUIRE(r.at("goals").size() == goals.size());
    for (std::size_t k = 0; k < goals.size(); ++k) CHECK(r.at("goals")[k].at("goal") == goals[k]);
  }
  for (const auto& s : j.at("summary")) {
    const double avg = s.at("duration_s").at("avg");
    CHECK(s.at("duration_s_ci95")[0].get<double>() <= avg);
    CHECK(s.at("duration_s_ci95")[1].get<double>() >= avg);
    CHECK(s.at("goals") == 6);
  }
  CHECK(j.at("ratios").size() == 10);
  const std::string md = slurp(dir / "p" / "benchmark.md");
  CHECK(md.find("| duration / non-contact | 0.79 |") != std::string::npos);
  CHECK(md.find("scene seeds 7001-7002 (held out") != std::string::npos);
  CHECK(j.at("markdown").at("ratios").get<std::string>().find("contacts / contact-based") != std::string::npos);
  // Malformed specs are input errors.
  CHECK(runTool({"--benchmark", "--scenes", "random:0", "--goals", "random:3"}, dir) == 1);
  CHECK(runTool({"--benchmark", "--scenes", "random:2", "--goals", "rand:3"}, dir) == 1);
  CHECK(runTool({"--benchmark"}, dir) == 1);
}

#endif
