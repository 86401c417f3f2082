// The parse-from-text overloads (what the fuzz targets call) match the file readers, name their source
// and line, and the regressions the fuzzers and their review found (docs/RELIABILITY.md).
#include "glassnav/error.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/io/trajectory.hpp"
#include "glassnav/io/tum_sequence.hpp"
#include "temp_dir.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using Catch::Matchers::Contains;

namespace {

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

const char* kCamera =
    R"({"fx": 50, "fy": 51, "cx": 31.5, "cy": 23.5, "width": 64, "height": 48, "depth_scale": 1000})";

}  // namespace

TEST_CASE("parse strings: text and file readers agree") {
  test::TempDir dir;
  const SequenceCamera a = parseCameraJson(kCamera, "camera.json");
  const SequenceCamera b = readCameraJson(dir.write("camera.json", kCamera));
  CHECK(a.intrinsics.fx == b.intrinsics.fx);
  CHECK(a.intrinsics.fy == 51);
  CHECK(a.intrinsics.width == b.intrinsics.width);
  CHECK(a.depth_scale == b.depth_scale);

  const std::string conf = R"({"confidence": {"1": 0.93, "2": 0.81}})";
  CHECK(parseMaskConfidence(conf, "m.json") == readMaskConfidence(dir.write("m.json", conf)));

  const std::string index = "# c\n1.0 rgb/1.png\r\n\n  2.5\trgb/2.png";  // CRLF, blank, no final newline
  const auto i = parseIndexFile(index, "rgb.txt");
  CHECK(i == readIndexFile(dir.write("rgb.txt", index)));
  REQUIRE(i.size() == 2);
  CHECK(i[1] == std::make_pair(2.5, std::string("rgb/2.png")));

  const std::string traj = "# gt\n1 0 0 0 0 0 0 1\n2 1 2 3 0 0 0.7071068 0.7071068\n";
  const auto t = parseTrajectory(traj, "gt.txt");
  REQUIRE(t.size() == 2);
  CHECK(readTrajectory(dir.write("gt.txt", traj)).size() == 2);
  CHECK(t[1].T_world_camera.translation() == Eigen::Vector3d(1, 2, 3));
}

TEST_CASE("parse strings: errors name the source and the line as the file readers do") {
  CHECK(errorOf([] { parseIndexFile("# c\n\nabc rgb/1.png\n", "rgb.txt"); }) ==
        "rgb.txt:3: 'abc' is not a timestamp");
  CHECK(errorOf([] { parseIndexFile("1.0\n", "depth.txt"); }) ==
        "depth.txt:1: expected 'timestamp filename' (got 1 fields)");
  CHECK(errorOf([] { parseTrajectory("1 0 0 0 0 0 0 1\n1 2 3\n", "gt.txt"); }) ==
        "gt.txt:2: expected 8 numbers 'timestamp tx ty tz qx qy qz qw' (got 3 fields)");
  CHECK(errorOf([] { parseCameraJson(R"({"fx": 50})", "cam"); }) == "cam: fy: missing required key");
  CHECK(errorOf([] { parseMaskConfidence("[]", "m"); }) == "m: top level: expected an object (got array)");
  CHECK_THAT(errorOf([] { parseCameraJson("{\"fx\": 50,\n \"fy\": }", "cam"); }),
             Contains("cam: invalid JSON: parse error at line 2, column"));
  // The file readers keep their own message for a missing file.
  CHECK_THAT(errorOf([] { readCameraJson("/nonexistent/camera.json"); }),
             Contains("/nonexistent/camera.json: cannot open"));
  CHECK_THAT(errorOf([] { readIndexFile("/nonexistent/rgb.txt"); }), Contains("/nonexistent/rgb.txt: cannot open"));
}

TEST_CASE("parse strings regression: a number beyond double's range is an Error, not nlohmann's out_of_range") {
  // Found by fuzz_waypoints_json: "1e616" made nlohmann throw out_of_range.406, which escaped every
  // JSON parser (they caught parse_error only) and terminated glassnav-plan and the replay tools.
  CHECK(errorOf([] { parseCameraJson(R"({"fx": 1e999})", "cam"); }) ==
        "cam: invalid JSON: number overflow parsing '1e999' at line 1, column 8");
  CHECK(errorOf([] { parseMaskConfidence("{\"confidence\":\n {\"1\": -1e400}}", "m"); }) ==
        "m: invalid JSON: number overflow parsing '-1e400' at line 2, column 8");
  CHECK_THAT(errorOf([] { parseScene(R"({"bounds": {"min": [0, 0, 1e309]}})", "s.json"); }),
             Contains("s.json: invalid JSON: number overflow parsing '1e309'"));
}

TEST_CASE("parse strings regression: lenient numbers and duplicate labels") {
  // "+-5" was read as -5 (the '+' skipped, then from_chars took "-5").
  CHECK(errorOf([] { parseIndexFile("+-5 rgb/1.png\n", "rgb.txt"); }) == "rgb.txt:1: '+-5' is not a timestamp");
  CHECK(errorOf([] { parseIndexFile("++5 rgb/1.png\n", "rgb.txt"); }) == "rgb.txt:1: '++5' is not a timestamp");
  CHECK(parseIndexFile("+5 rgb/1.png\n", "rgb.txt").front().first == 5.0);
  // A width above LLONG_MAX was wrapped negative and reported as "got -1".
  CHECK(errorOf([] {
          parseCameraJson(
              R"({"fx": 50, "fy": 50, "cx": 1, "cy": 1, "width": 18446744073709551615, "height": 48, "depth_scale": 1})",
              "cam");
        }) == "cam: width: integer out of range (got 18446744073709551615)");
  // "1" and "1.0" are the same label: the second was silently kept.
  CHECK(errorOf([] { parseMaskConfidence(R"({"confidence": {"1": 0.2, "1.0": 0.9}})", "m"); }) ==
        "m: confidence.1.0: label 1 is given twice");
}
