// glassnav-sim end to end: the run JSON, the benchmark outputs, plots, the octomap and the exit codes.
#ifdef GLASSNAV_SIM_TOOL

#include "sim_test_support.hpp"
#include "spawn.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <fstream>
#include <sstream>
#include <utility>

using namespace glassnav;

namespace {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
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
        "path_length_m", "contacts", "impacts", "collisions", "touches", "surfaces", "peak_rss_mb"})
    CHECK(j.contains(key));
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
  CHECK(std::filesystem::file_size(dir / "run.png") > 1000);
  CHECK(std::filesystem::file_size(dir / "map.bt") > 100);
  CHECK(slurp(dir / "stdout.txt").find("reached") != std::string::npos);
}

TEST_CASE("glassnav-sim --benchmark: results.json, benchmark.md and one plot per method", "[tool]") {
  test::SimTempDir dir;
  const int rc = runTool({test::bundledScene("glass_door").string(), "--benchmark", "--runs", "1", "--out",
                          (dir / "bench").string(), "--quiet"},
                         dir);
  INFO(slurp(dir / "stderr.txt"));
  CHECK(rc == 0);
  const auto j = nlohmann::json::parse(slurp(dir / "bench" / "results.json"));
  CHECK(j.at("scene") == "glass_door");
  REQUIRE(j.at("runs").size() == 5);
  for (const auto& r : j.at("runs")) checkRunObject(r);
  REQUIRE(j.at("summary").size() == 5);
  for (const auto& s : j.at("summary")) {
    for (const char* key : {"method", "policy", "runs", "reached_all", "duration_s", "path_length_m",
                            "contacts", "impacts", "collisions"})
      CHECK(s.contains(key));
    CHECK(s.at("duration_s").contains("avg"));
    CHECK(s.at("duration_s").contains("std"));
    CHECK(s.at("policy").is_null() == (s.at("method") != "proposed"));
  }
  const std::string md = slurp(dir / "bench" / "benchmark.md");
  CHECK(md.find("| Method | Duration avg (s)") != std::string::npos);
  CHECK(md.find("proposed (smart)") != std::string::npos);
  CHECK(slurp(dir / "stdout.txt").find("| contact-based |") != std::string::npos);
  for (const char* png :
       {"non-contact.png", "contact-based.png", "proposed_paper.png", "proposed_smart.png", "oracle.png"})
    CHECK(std::filesystem::exists(dir / "bench" / png));
}

TEST_CASE("glassnav-sim: a collision makes the exit code non-zero; bad input is exit code 1", "[tool]") {
  test::SimTempDir dir;
  // The start 0.2 m from the corridor wall: the safety sphere (0.25 m) is in the wall from the beginning.
  Scene scene = loadScene(test::bundledScene("glass_door"));
  scene.start = Eigen::Vector3d(1.5, 0.8, 1.2);
  saveScene(scene, dir / "scene.json");
  CHECK(runTool({(dir / "scene.json").string(), "--json", (dir / "run.json").string()}, dir) == 2);
  const auto j = nlohmann::json::parse(slurp(dir / "run.json"));
  CHECK(j.at("collisions").get<int>() >= 1);
  CHECK(j.at("terminated_safely") == false);

  CHECK(runTool({(dir / "scene.json").string(), "--method", "tiercel"}, dir) == 1);
  CHECK(slurp(dir / "stderr.txt").find("unknown method 'tiercel'") != std::string::npos);
  CHECK(runTool({(dir / "missing.json").string()}, dir) != 0);
}

#endif
