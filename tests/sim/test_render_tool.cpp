// glassnav-render end to end: progress without a terminal, --quiet, and the sequence it writes.
#ifdef GLASSNAV_RENDER_TOOL

#include "shell_tool.hpp"
#include "temp_dir.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>
#include <string>

namespace {
using glassnav::test::readText;

int runTool(const std::string& args, const std::filesystem::path& log) {
  return glassnav::test::runShellTool(GLASSNAV_RENDER_TOOL, args, log);
}

int countLines(const std::string& text, const std::string& prefix) {
  std::istringstream is(text);
  int n = 0;
  for (std::string line; std::getline(is, line);) n += line.rfind(prefix, 0) == 0;
  return n;
}

}  // namespace

TEST_CASE("glassnav-render: a progress line every 10 % of frames without a terminal; --quiet silences it") {
  glassnav::test::TempDir dir;
  const std::string scene = std::string(GLASSNAV_SOURCE_DIR) + "/data/scenes/glass_door.json";
  const std::string line =
      " --line 1.5 0 1.2 3 0 1.2 40 --width 64 --height 48 --fx 40 --fy 40 --cx 32 --cy 24";
  REQUIRE(runTool(scene + line + " --out " + (dir.path() / "seq").string(), dir.path() / "log.txt") == 0);
  const std::string log = readText(dir.path() / "log.txt");
  INFO(log);
  CHECK(log.find('\r') == std::string::npos);
  CHECK(countLines(log, "[") == 10);  // 40 frames: after every 4th
  CHECK(log.find("[4/40] render: frame 4 written\n") != std::string::npos);
  CHECK(log.find("[40/40] render: frame 40 written\n") != std::string::npos);
  CHECK(std::filesystem::exists(dir.path() / "seq" / "rgb.txt"));

  REQUIRE(runTool(scene + line + " --quiet --out " + (dir.path() / "quiet").string(),
                  dir.path() / "log.txt") == 0);
  CHECK(countLines(readText(dir.path() / "log.txt"), "[") == 0);
}

#endif  // GLASSNAV_RENDER_TOOL
