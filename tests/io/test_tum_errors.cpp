// Corrupt and inconsistent TUM sequences: the documented errors and skip reasons.
#include "glassnav/error.hpp"
#include "glassnav/io/tum_sequence.hpp"
#include "temp_dir.hpp"
#include "tum_fixtures.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>

using namespace glassnav;
using Catch::Matchers::Contains;

namespace {
// A valid two-frame sequence written by TumSequenceWriter.
void writeGood(const test::TempDir& dir) {
  TumSequenceWriter w(dir.path(), test::smallCamera());
  w.write(test::randomFrame(1, 1.0));
  w.write(test::randomFrame(2, 2.0));
}

std::string ctorError(const std::filesystem::path& dir, TumReaderConfig c = {}) {
  try {
    TumSequenceReader r(dir, c);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

// Reads every frame; returns the single skipped frame (REQUIREs exactly one) and checks the other loads.
SkippedFrame onlySkip(const std::filesystem::path& dir) {
  TumSequenceReader r(dir);
  int loaded = 0;
  while (r.next()) ++loaded;
  CHECK(loaded == 1);
  REQUIRE(r.report().skipped.size() == 1);
  CHECK(r.report().skippedTotal() == 1);
  return r.report().skipped[0];
}
}  // namespace

TEST_CASE("tum errors: broken index files throw naming file and line") {
  test::TempDir dir;
  writeGood(dir);
  const std::string d = dir.path().string();
  CHECK(ctorError(dir / "nope") == d + "/nope: not a directory");

  std::ofstream(dir / "rgb.txt", std::ios::app) << "3.0\n";
  CHECK(ctorError(dir.path()) == d + "/rgb.txt:5: expected 'timestamp filename' (got 1 fields)");
  dir.write("rgb.txt", "# c\nabc rgb/1.000000.png\n");
  CHECK(ctorError(dir.path()) == d + "/rgb.txt:2: 'abc' is not a timestamp");
  std::filesystem::remove(dir / "rgb.txt");
  CHECK(ctorError(dir.path()) == d + "/rgb.txt: cannot open");

  writeGood(dir);
  std::ofstream(dir / "groundtruth.txt", std::ios::app) << "3.0 1 2\n";
  CHECK(ctorError(dir.path()) ==
        d + "/groundtruth.txt:5: expected 8 numbers 'timestamp tx ty tz qx qy qz qw' (got 3 fields)");
}

TEST_CASE("tum errors: camera.json is checked key by key") {
  test::TempDir dir;
  writeGood(dir);
  const std::string f = (dir / "camera.json").string();
  dir.write(
      "camera.json",
      R"({"fx": 50, "fy": 50, "cx": 31.5, "cy": 23.5, "width": 64, "height": 48, "depth_scale": 5000, "fov": 1})");
  CHECK(ctorError(dir.path()) ==
        f + ": fov: unknown key (allowed: fx, fy, cx, cy, width, height, depth_scale)");
  dir.write("camera.json", R"({"fx": 50, "fy": 50, "cx": 31.5, "cy": 23.5, "width": 64, "height": 48})");
  CHECK(ctorError(dir.path()) == f + ": depth_scale: missing required key");
  dir.write(
      "camera.json",
      R"({"fx": 50, "fy": 50, "cx": 31.5, "cy": 23.5, "width": 64.5, "height": 48, "depth_scale": 5000})");
  CHECK(ctorError(dir.path()) == f + ": width: expected an integer (got 64.5)");
  dir.write(
      "camera.json",
      R"({"fx": -50, "fy": 50, "cx": 31.5, "cy": 23.5, "width": 64, "height": 48, "depth_scale": 5000})");
  CHECK(ctorError(dir.path()) == f + ": PinholeIntrinsics.fx must be finite and > 0 px (got -50)");
  dir.write("camera.json",
            R"({"fx": 50, "fy": 50, "cx": 31.5, "cy": 23.5, "width": 64, "height": 48, "depth_scale": 0})");
  CHECK(ctorError(dir.path()) == f + ": SequenceCamera.depth_scale must be finite and > 0 per metre (got 0)");
  dir.write("camera.json", "{\"fx\": 50,\n \"fy\": }");
  CHECK_THAT(ctorError(dir.path()), Contains(f + ": invalid JSON: parse error at line 2, column"));
}

TEST_CASE("tum errors: missing and corrupt images are skipped and counted") {
  test::TempDir dir;
  const std::string d = dir.path().string();
  SECTION("missing depth file") {
    writeGood(dir);
    std::filesystem::remove(dir / "depth/2.000000.png");
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::DepthUnreadable);
    CHECK(s.message == d + "/depth/2.000000.png: missing file");
    CHECK(s.rgb_file == "rgb/2.000000.png");
  }
  SECTION("corrupt PNG: garbage bytes") {
    writeGood(dir);
    dir.write("rgb/1.000000.png", "this is not a PNG");
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::RgbUnreadable);
    CHECK(s.message == d + "/rgb/1.000000.png: cannot decode image");
  }
  SECTION("corrupt PNG: truncated file") {
    writeGood(dir);
    const auto p = dir / "depth/1.000000.png";
    std::filesystem::resize_file(p, std::filesystem::file_size(p) / 3);
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::DepthUnreadable);
    CHECK(s.message == p.string() + ": cannot decode image");
  }
  SECTION("8-bit depth") {
    writeGood(dir);
    cv::imwrite(d + "/depth/1.000000.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(9)));
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::DepthUnreadable);
    CHECK(s.message ==
          d + "/depth/1.000000.png: expected a 16-bit single-channel depth image (got 1 channel(s), 8-bit)");
  }
  SECTION("16-bit rgb") {
    writeGood(dir);
    cv::imwrite(d + "/rgb/2.000000.png", cv::Mat(48, 64, CV_16UC3, cv::Scalar(9, 9, 9)));
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::RgbUnreadable);
    CHECK(s.message == d + "/rgb/2.000000.png: expected an 8-bit colour image (got 3 channel(s), 16-bit)");
  }
  SECTION("depth/rgb size mismatch") {
    writeGood(dir);
    cv::imwrite(d + "/depth/1.000000.png", cv::Mat(24, 32, CV_16UC1, cv::Scalar(9)));
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::SizeMismatch);
    CHECK(s.message == d + "/depth/1.000000.png: size 32x24 differs from the rgb image's 64x48");
  }
  SECTION("rgb differs from camera.json") {
    writeGood(dir);
    cv::imwrite(d + "/rgb/1.000000.png", cv::Mat(24, 32, CV_8UC3, cv::Scalar(9, 9, 9)));
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::SizeMismatch);
    CHECK(s.message == d + "/rgb/1.000000.png: size 32x24 differs from the camera's 64x48");
  }
  SECTION("mask of the wrong size") {
    writeGood(dir);
    cv::imwrite(d + "/masks/2.000000.png", cv::Mat(48, 32, CV_8UC1, cv::Scalar(1)));
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::SizeMismatch);
    CHECK(s.message == d + "/masks/2.000000.png: size 32x48 differs from the rgb image's 64x48");
  }
  SECTION("colour mask") {
    writeGood(dir);
    cv::imwrite(d + "/masks/2.000000.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 1, 1)));
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::MaskUnreadable);
    CHECK(s.message == d + "/masks/2.000000.png: expected a single-channel 8- or 16-bit label image (got 3 "
                           "channels, 8-bit)");
  }
  SECTION("bad mask JSON") {
    writeGood(dir);
    dir.write("masks/1.000000.json", R"({"confidence": {"one": 0.5}})");
    const auto s = onlySkip(dir.path());
    CHECK(s.reason == SkipReason::MaskUnreadable);
    CHECK(s.message == d + "/masks/1.000000.json: confidence.one: label must be an integer in [1, 65535]");
  }
}

TEST_CASE("tum errors: strict mode throws the skip message") {
  test::TempDir dir;
  writeGood(dir);
  dir.write("rgb/2.000000.png", "garbage");
  TumReaderConfig c;
  c.strict = true;
  TumSequenceReader r(dir.path(), c);
  CHECK(r.next());
  CHECK_THROWS_WITH(r.next(), (dir / "rgb/2.000000.png").string() + ": cannot decode image");
  c.max_time_difference = -1;
  CHECK_THROWS_WITH(TumSequenceReader(dir.path(), c),
                    "TumReaderConfig.max_time_difference must be finite and >= 0 s (got -1)");
}

TEST_CASE("tum errors: mask confidence files") {
  test::TempDir dir;
  const auto bad = [&](const std::string& text) {
    const auto f = dir.write("m.json", text);
    try {
      readMaskConfidence(f);
    } catch (const Error& e) {
      return std::string(e.what()).substr(f.string().size());
    }
    return std::string("no error");
  };
  CHECK(bad(R"({"confidence": {"1": 1.5}})") == ": confidence.1: must be in [0, 1] (got 1.5)");
  CHECK(bad(R"({"confidence": {"0": 0.5}})") == ": confidence.0: label must be an integer in [1, 65535]");
  CHECK(bad(R"({"confidence": {"2": "high"}})") == ": confidence.2: expected a number (got string)");
  CHECK(bad(R"({"confidence": [0.5]})") ==
        ": confidence: expected an object {\"label\": confidence} (got array)");
  CHECK(bad(R"({"conf": {}})") == ": conf: unknown key (allowed: confidence)");
  CHECK(readMaskConfidence(dir.write("ok.json", R"({"confidence": {"1": 0.93, "2": 0.81}})")) ==
        MaskConfidence{{1, 0.93}, {2, 0.81}});
}

TEST_CASE("tum errors: the writer rejects inconsistent frames") {
  test::TempDir dir;
  TumSequenceWriter w(dir.path(), test::smallCamera());
  auto f = test::randomFrame(1, 1.0);
  w.write(f);
  CHECK_THROWS_WITH(w.write(f),
                    "TumSequenceWriter: timestamps must increase by at least 1 µs (1.000000 after 1.000000)");
  f.timestamp = 2.0;
  auto g = f;
  g.T_world_camera.reset();
  CHECK_THROWS_WITH(w.write(g), "TumSequenceWriter: frame 2.000000: has no pose");
  g = f;
  g.rgb = cv::Mat(48, 64, CV_8UC1);
  CHECK_THROWS_WITH(w.write(g), "TumSequenceWriter: frame 2.000000: rgb must be CV_8UC3 of 64x48");
  g = f;
  g.depth_scale = 1000;
  CHECK_THROWS_WITH(w.write(g),
                    "TumSequenceWriter: frame 2.000000: depth_scale 1000 differs from the sequence's 5000");
  w.close();
  CHECK_THROWS_WITH(w.write(f), dir.path().string() + ": TumSequenceWriter is closed");
}
