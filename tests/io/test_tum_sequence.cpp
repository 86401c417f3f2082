#include "glassnav/error.hpp"
#include "glassnav/io/tum_sequence.hpp"
#include "temp_dir.hpp"
#include "tum_fixtures.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>

using namespace glassnav;
using test::randomFrame;
using test::sameImage;

TEST_CASE("tum: write then read a sequence is lossless") {
  test::TempDir dir;
  std::vector<RgbdFrame> frames;
  for (int i = 0; i < 6; ++i)
    frames.push_back(randomFrame(100 + i, 1305031102.175304 + 0.033 * i, i == 2 ? 300 : 0));
  frames[4].mask.convertTo(frames[4].mask, CV_8U);  // 8-bit masks are accepted on write too
  frames[5].mask.release();                         // a frame without a mask
  frames[5].confidence.clear();
  {
    TumSequenceWriter w(dir.path(), test::smallCamera());
    for (const auto& f : frames) w.write(f);
    CHECK(w.framesWritten() == 6);
  }
  CHECK(cv::imread((dir / "masks").string() + "/" + formatTimestamp(frames[0].timestamp) + ".png",
                   cv::IMREAD_UNCHANGED)
            .depth() == CV_8U);
  CHECK(cv::imread((dir / "masks").string() + "/" + formatTimestamp(frames[2].timestamp) + ".png",
                   cv::IMREAD_UNCHANGED)
            .depth() == CV_16U);

  TumSequenceReader r(dir.path());
  CHECK(r.camera().intrinsics.fx == 50.0);
  CHECK(r.camera().depth_scale == 5000.0);
  REQUIRE(r.size() == 6);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    INFO("frame " << i);
    const auto f = r.next();
    REQUIRE(f);
    CHECK(f->timestamp == Approx(frames[i].timestamp).margin(1e-6));
    CHECK(f->rgb_file == "rgb/" + formatTimestamp(frames[i].timestamp) + ".png");
    CHECK(sameImage(f->rgb, frames[i].rgb));
    CHECK(sameImage(f->depth, frames[i].depth));
    cv::Mat expected_mask;
    if (!frames[i].mask.empty()) frames[i].mask.convertTo(expected_mask, CV_16U);
    CHECK(sameImage(f->mask, expected_mask));
    CHECK(f->confidence == frames[i].confidence);
    REQUIRE(f->T_world_camera);
    CHECK(f->T_world_camera->translation() == frames[i].T_world_camera->translation());
    CHECK((f->T_world_camera->linear() - frames[i].T_world_camera->linear()).norm() < 1e-14);
    CHECK(f->depth_scale == 5000.0);
  }
  CHECK_FALSE(r.next());
  CHECK(r.report().loaded == 6);
  CHECK(r.report().without_mask == 1);
  CHECK(r.report().skippedTotal() == 0);
  CHECK(r.report().summary() == "6 rgb, 6 associated, 6 loaded, none skipped");
  r.rewind();
  CHECK(r.next()->timestamp == Approx(frames[0].timestamp).margin(1e-6));
  // Random access does not touch the report.
  CHECK(r.load(3)->timestamp == Approx(frames[3].timestamp).margin(1e-6));
  CHECK(r.report().loaded == 7);
}

TEST_CASE("tum: labels without a confidence entry get 1.0; masks/<stem>.json is optional") {
  test::TempDir dir;
  RgbdFrame f = randomFrame(5, 1.0);
  f.confidence = {{2, 0.25}};
  {
    TumSequenceWriter w(dir.path(), test::smallCamera());
    w.write(f);
    RgbdFrame g = randomFrame(6, 2.0);
    g.confidence.clear();
    w.write(g);
  }
  TumSequenceReader r(dir.path());
  const auto a = r.next();
  CHECK(a->confidence == MaskConfidence{{1, 1.0}, {2, 0.25}, {3, 1.0}});
  CHECK(a->confidenceOf(2) == 0.25);
  CHECK(a->confidenceOf(9) == 1.0);
  CHECK_FALSE(std::filesystem::exists(dir / "masks/2.000000.json"));
  CHECK(r.next()->confidence == MaskConfidence{{1, 1.0}, {2, 1.0}, {3, 1.0}});
}

namespace {
// A sequence directory with hand-written index files; every listed image exists.
void writeIndexed(const test::TempDir& dir, const std::vector<double>& rgb, const std::vector<double>& depth,
                  const std::vector<double>& poses) {
  writeCameraJson(dir / "camera.json", test::smallCamera());
  std::filesystem::create_directories(dir / "rgb");
  std::filesystem::create_directories(dir / "depth");
  std::ofstream r(dir / "rgb.txt"), d(dir / "depth.txt"), g(dir / "groundtruth.txt");
  int k = 0;
  for (double t : rgb) {
    const auto f = randomFrame(static_cast<std::uint64_t>(k++), t);
    cv::imwrite((dir / ("rgb/" + formatTimestamp(t) + ".png")).string(), f.rgb);
    r << formatTimestamp(t) << " rgb/" << formatTimestamp(t) << ".png\n";
  }
  for (double t : depth) {
    const auto f = randomFrame(static_cast<std::uint64_t>(k++), t);
    cv::imwrite((dir / ("depth/" + formatTimestamp(t) + ".png")).string(), f.depth);
    d << formatTimestamp(t) << " depth/" << formatTimestamp(t) << ".png\n";
  }
  for (double t : poses) g << formatTimestamp(t) << " 1 2 3 0 0 0 1\n";
}
}  // namespace

TEST_CASE("tum: association by nearest timestamp within the tolerance, skips counted") {
  test::TempDir dir;
  // rgb 0.3 has depth only 30 ms away; rgb 0.4 has no pose within 20 ms; rgb 0.000 and 0.005 compete
  // for the depth at 0.004, which goes to the nearer 0.005.
  writeIndexed(dir, {0.0, 0.005, 0.1, 0.2, 0.3, 0.4}, {0.004, 0.11, 0.19, 0.33, 0.41},
               {0.0, 0.1, 0.2, 0.3, 0.45});
  TumSequenceReader r(dir.path());
  REQUIRE(r.size() == 3);
  CHECK(r.entries()[0].timestamp == 0.005);
  CHECK(r.entries()[0].depth_timestamp == 0.004);
  CHECK(r.entries()[1].depth_file == "depth/0.110000.png");
  CHECK(r.entries()[2].depth_timestamp == 0.19);
  const auto& rep = r.report();
  CHECK(rep.rgb_entries == 6);
  CHECK(rep.depth_entries == 5);
  CHECK(rep.pose_entries == 5);
  CHECK(rep.associated == 3);
  CHECK(rep.skippedCount(SkipReason::NoDepth) == 2);
  CHECK(rep.skippedCount(SkipReason::NoPose) == 1);
  REQUIRE(rep.skipped.size() == 3);
  CHECK(rep.skipped[0].message == "rgb/0.000000.png (t = 0.000000 s): no unused depth image within 0.02 s");
  CHECK(rep.skipped[2].message ==
        "rgb/0.400000.png (t = 0.400000 s): no pose within 0.02 s (nearest 0.05 s away)");
  CHECK(rep.summary() == "6 rgb, 3 associated, 0 loaded, skipped: 2 no_depth, 1 no_pose");

  TumReaderConfig wide;
  wide.max_time_difference = 0.05;
  CHECK(TumSequenceReader(dir.path(), wide).size() == 5);  // 0.000 still loses the only near depth
}

TEST_CASE("tum: sequences without poses or camera.json") {
  test::TempDir dir;
  writeIndexed(dir, {0.0, 0.1}, {0.0, 0.1}, {});
  std::filesystem::remove(dir / "groundtruth.txt");
  CHECK_THROWS_WITH(
      TumSequenceReader(dir.path()),
      (dir / "groundtruth.txt").string() +
          ": cannot open (a sequence without poses needs TumReaderConfig.require_pose = false)");
  TumReaderConfig c;
  c.require_pose = false;
  TumSequenceReader r(dir.path(), c);
  REQUIRE(r.size() == 2);
  const auto f = r.next();
  REQUIRE(f);
  CHECK_FALSE(f->T_world_camera);
  CHECK(f->mask.empty());

  std::filesystem::remove(dir / "camera.json");
  CHECK_THROWS_WITH(TumSequenceReader(dir.path(), c), (dir / "camera.json").string() + ": cannot open");
  c.camera = test::smallCamera();
  CHECK(TumSequenceReader(dir.path(), c).size() == 2);
}

TEST_CASE("tum: frames are loaded lazily, one at a time") {
  test::TempDir dir;
  {
    TumSequenceWriter w(dir.path(), test::smallCamera());
    for (int i = 0; i < 4; ++i) w.write(randomFrame(static_cast<std::uint64_t>(i), i * 0.1));
  }
  TumSequenceReader r(dir.path());
  // The constructor reads only the index files: an image removed afterwards is noticed when reached.
  std::filesystem::remove(dir / "rgb/0.200000.png");
  CHECK(r.size() == 4);
  CHECK(r.next()->timestamp == 0.0);
  CHECK(r.next()->timestamp == 0.1);
  CHECK(r.next()->timestamp == 0.3);  // 0.2 skipped
  CHECK(r.report().skippedCount(SkipReason::RgbUnreadable) == 1);
  CHECK(r.report().skipped.back().message == (dir / "rgb/0.200000.png").string() + ": missing file");
}
