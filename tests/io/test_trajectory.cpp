#include "glassnav/error.hpp"
#include "glassnav/io/trajectory.hpp"
#include "glassnav/io/truth.hpp"
#include "temp_dir.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace glassnav;

TEST_CASE("trajectory: parses TUM lines, skips comments, normalises quaternions") {
  test::TempDir dir;
  const auto file = dir.write("gt.txt",
                              "# ground truth\n\n1.5 1 2 3 0 0 0 1\n"
                              "  2.25\t4 5 6 0 0 0.7071068 0.7071068  \r\n");
  const auto poses = readTrajectory(file);
  REQUIRE(poses.size() == 2);
  CHECK(poses[0].timestamp == 1.5);
  CHECK(poses[0].T_world_camera.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  CHECK(poses[1].timestamp == 2.25);
  CHECK(
      (poses[1].T_world_camera.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  CHECK(poses[1].T_world_camera.linear().determinant() == Approx(1.0));
}

TEST_CASE("trajectory: bad lines name the file and line") {
  test::TempDir dir;
  const auto bad = [&](const std::string& line) {
    const auto f = dir.write("t.txt", "# header\n0 0 0 0 0 0 0 1\n" + line + "\n");
    try {
      readTrajectory(f);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string where = (dir / "t.txt").string() + ":3: ";
  CHECK(bad("1 2 3") == where + "expected 8 numbers 'timestamp tx ty tz qx qy qz qw' (got 3 fields)");
  CHECK(bad("1 2 3 x 0 0 0 1") == where + "'x' is not a finite number");
  CHECK(bad("1 2 3 4 0 0 0 nan") == where + "'nan' is not a finite number");
  CHECK(bad("1 2 3 4 0 0 0 0.5") == where + "quaternion norm 0.5 is not 1");
  CHECK_THROWS_WITH(readTrajectory(dir / "missing.txt"), (dir / "missing.txt").string() + ": cannot open");
}

TEST_CASE("trajectory: write then read is lossless (seeded random poses)") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-10, 10);
  std::vector<StampedPose> poses;
  for (int i = 0; i < 100; ++i) {
    StampedPose p;
    p.timestamp = 1000.0 + i * 0.033;  // µs-resolution timestamps survive the 6-decimal format
    p.T_world_camera.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    p.T_world_camera.translation() = Eigen::Vector3d(U(rng), U(rng), U(rng));
    poses.push_back(p);
  }
  test::TempDir dir;
  writeTrajectory(dir / "gt.txt", poses);
  const auto back = readTrajectory(dir / "gt.txt");
  REQUIRE(back.size() == poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    CHECK(back[i].timestamp == Approx(poses[i].timestamp).margin(1e-9));
    CHECK(back[i].T_world_camera.translation() == poses[i].T_world_camera.translation());
    CHECK((back[i].T_world_camera.linear() - poses[i].T_world_camera.linear()).norm() < 1e-14);
  }
}

TEST_CASE("truth: write then read, with documented errors") {
  test::TempDir dir;
  PaneTruth t;
  t.id = 3;
  t.corners = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}};
  t.centroid = {2.0 / 3, 0, 1.0 / 3};
  t.normal = {0, -1, 0};
  t.glass = false;
  writeTruthJson(dir / "truth.json", {t});
  const auto back = readTruthJson(dir / "truth.json");
  REQUIRE(back.size() == 1);
  CHECK(back[0].id == 3);
  CHECK(back[0].corners == t.corners);
  CHECK(back[0].centroid == t.centroid);
  CHECK(back[0].normal == t.normal);
  CHECK(back[0].glass == false);
  const auto f = dir.write(
      "bad.json",
      R"({"panes": [{"id": 1.5, "corners": [], "centroid": [0,0,0], "normal": [0,0,1], "glass": true}]})");
  CHECK_THROWS_WITH(readTruthJson(f), f.string() + ": panes[0].id: expected an integer (got 1.5)");
}
