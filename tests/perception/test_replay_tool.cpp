// End to end through the built glassnav-replay: a short corridor sequence rendered with the library into
// a temporary directory, replayed with each segmenter; the outputs must parse.
#ifdef GLASSNAV_REPLAY_TOOL

#include "corridor_pipeline.hpp"
#include "glassnav/io/tum_sequence.hpp"

#include "shell_tool.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <unistd.h>

using namespace glassnav;

namespace {
using glassnav::test::readText;

struct Dir {
  std::filesystem::path path;
  explicit Dir(const std::string& name)
      : path(std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~Dir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// Frames 60–71 of corridor.traj.txt: three panes in view, some cut by the border.
void renderSequence(const std::filesystem::path& dir) {
  const Scene scene = loadScene(test::corridorPath("corridor.json"));
  const RgbdCamera camera(scene, {});
  const auto poses = readTrajectory(test::corridorPath("corridor.traj.txt"));
  TumSequenceWriter writer(dir, SequenceCamera{camera.config().intrinsics, camera.config().depth_scale});
  for (std::size_t i = 60; i < 72; ++i) {
    RgbdFrame f = camera.render(poses[i].T_world_camera, i);
    f.timestamp = poses[i].timestamp;
    writer.write(f);
  }
  writer.close();
}

int runTool(const std::string& args, const std::filesystem::path& log) {
  return test::runShellTool(GLASSNAV_REPLAY_TOOL, args, log);
}

}  // namespace

TEST_CASE("glassnav-replay: masks, depth cue and bad arguments on a rendered corridor") {
  Dir dir("glassnav_test_replay");
  const auto seq = dir.path / "seq";
  renderSequence(seq);

  SECTION("masks with overlays") {
    const auto out = dir.path / "out";
    const int rc = runTool(seq.string() + " --masks --overlays --out " + out.string(), dir.path / "log.txt");
    const std::string log = readText(dir.path / "log.txt");
    INFO(log);
    REQUIRE(rc == 0);
    CHECK_THAT(log, Catch::Contains("frames: 12 used, 0 skipped"));
    CHECK_THAT(log, Catch::Contains("detections (masks): "));
    CHECK_THAT(log, Catch::Contains("surfaces: 3 (3 potential)"));
    // Not a terminal: a progress line every 10 % of the frames (here every frame), no bar.
    CHECK_THAT(log, Catch::Contains("[1/12] replay: 1 frames used\n"));
    CHECK_THAT(log, Catch::Contains("[12/12] replay: 12 frames used\n"));
    CHECK(log.find('\r') == std::string::npos);
    const auto j = nlohmann::json::parse(readText(out / "surfaces.json"));
    REQUIRE(j.at("surfaces").size() == 3);
    for (const auto& s : j.at("surfaces")) {
      CHECK(s.at("state") == "potential");
      CHECK(s.at("centroid").size() == 3);
      CHECK(s.at("normal").size() == 3);
      CHECK(s.at("polygon").size() >= 3);
      CHECK(s.at("polygon")[0].size() == 3);
      CHECK(s.at("observations").get<int>() >= 1);
      CHECK(s.at("confidence").get<double>() >= 0.75);
      CHECK(std::abs(s.at("centroid")[1].get<double>() + 1.25) < 0.05);  // on the windowed wall
    }
    const std::string ply = readText(out / "glass.ply");
    CHECK_THAT(ply, Catch::StartsWith("ply\nformat ascii 1.0\n"));
    CHECK_THAT(ply, Catch::Contains("end_header\n"));
    CHECK(std::filesystem::file_size(out / "map.bt") > 100);
    CHECK(readText(out / "map.bt").rfind("# Octomap OcTree binary file", 0) == 0);
    std::size_t overlays = 0;
    for (const auto& e : std::filesystem::directory_iterator(out / "overlays"))
      overlays += e.path().extension() == ".png";
    CHECK(overlays == 12);
  }
  SECTION("depth cue") {
    const auto out = dir.path / "cue";
    const int rc = runTool(seq.string() + " --depth-cue --quiet --out " + out.string(), dir.path / "log.txt");
    const std::string log = readText(dir.path / "log.txt");
    INFO(log);
    REQUIRE(rc == 0);
    CHECK_THAT(log, Catch::Contains("detections (depth-cue): "));
    CHECK(log.find("[1/12]") == std::string::npos);  // --quiet
    CHECK(nlohmann::json::parse(readText(out / "surfaces.json")).at("surfaces").size() == 3);
  }
  SECTION("bad arguments") {
    CHECK(runTool("--help", dir.path / "log.txt") == 0);
    CHECK_THAT(readText(dir.path / "log.txt"), Catch::Contains("--depth-cue"));
    CHECK(runTool((dir.path / "missing").string() + " --out " + (dir.path / "o").string(),
                  dir.path / "log.txt") != 0);
    CHECK(runTool(seq.string() + " --masks --depth-cue --out " + (dir.path / "o").string(),
                  dir.path / "log.txt") != 0);
    const auto empty = dir.path / "empty.onnx";
    std::ofstream(empty).flush();
    CHECK(runTool(seq.string() + " --model " + empty.string() + " --out " + (dir.path / "o").string(),
                  dir.path / "log.txt") == 1);
    CHECK_THAT(readText(dir.path / "log.txt"), Catch::Contains("empty.onnx' is empty"));
  }
}

#ifdef GLASSNAV_YOLO_REPLICA_DIR
// Every YOLOv8n-seg replica (test_yolo_replica.cpp) through the tool as a user runs it: --model M.onnx on
// a one-frame sequence of the crafted image; the instances it writes equal the numpy truth.
TEST_CASE("glassnav-replay: --model runs every YOLOv8n-seg replica and decodes it exactly") {
  const std::filesystem::path replicas = GLASSNAV_YOLO_REPLICA_DIR;
  Dir dir("glassnav_test_replay_replica");
  std::stringstream list(GLASSNAV_YOLO_REPLICAS);
  for (std::string nc; std::getline(list, nc, ',');) {
    const std::string name = "yolov8n_seg_nc" + nc;
    const auto meta = nlohmann::json::parse(readText(replicas / (name + ".json")));
    const auto seq = dir.path / ("seq_" + nc);
    PinholeIntrinsics k;
    k.width = k.height = 640;
    k.cx = k.cy = 319.5;
    TumSequenceWriter writer(seq, SequenceCamera{k, 5000.0});
    RgbdFrame f;
    f.rgb = cv::imread((replicas / (name + ".ppm")).string());
    f.depth = cv::Mat::zeros(640, 640, CV_16UC1);
    f.depth_scale = 5000.0;
    f.T_world_camera = Eigen::Isometry3d::Identity();
    writer.write(f);
    writer.close();
    for (const char* opset : {"12", "17", "18", "19"}) {
      const auto out = dir.path / ("out_" + nc + "_" + opset);
      const std::string model = (replicas / (name + "_op" + opset + ".onnx")).string();
      std::ostringstream args;
      args.precision(17);
      args << seq.string() << " --model " << model << " --imgsz 640 --confidence "
           << meta.at("confidence_threshold").get<double>() << " --instances --quiet --out " << out.string();
      const int rc = runTool(args.str(), dir.path / "log.txt");
      INFO(name << " opset " << opset << ": " << readText(dir.path / "log.txt"));
      REQUIRE(rc == 0);
      std::vector<std::filesystem::path> jsons;
      for (const auto& e : std::filesystem::directory_iterator(out / "instances"))
        if (e.path().extension() == ".json") jsons.push_back(e.path());
      REQUIRE(jsons.size() == 1);
      const auto got = nlohmann::json::parse(readText(jsons[0])).at("instances");
      const auto& truth = meta.at("detections");
      REQUIRE(got.size() == truth.size());
      for (std::size_t i = 0; i < truth.size(); ++i) {
        CHECK(std::abs(got[i].at("confidence").get<double>() - truth[i].at("score").get<double>()) <= 1e-5);
        const cv::Mat a = cv::imread((out / "instances" / got[i].at("mask").get<std::string>()).string(),
                                     cv::IMREAD_GRAYSCALE) > 0;
        const cv::Mat b = cv::imread((replicas / truth[i].at("mask").get<std::string>()).string(),
                                     cv::IMREAD_GRAYSCALE) > 0;
        const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
        CHECK(inter / uni >= 0.99);
      }
    }
  }
}
#endif  // GLASSNAV_YOLO_REPLICA_DIR

#endif  // GLASSNAV_REPLAY_TOOL
