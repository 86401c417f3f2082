#include "glassnav/planning/waypoints_io.hpp"

#include "glassnav/error.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sstream>

using namespace glassnav;

TEST_CASE("parseWaypointsRequest: full and minimal documents") {
  const auto r =
      parseWaypointsRequest(R"({"waypoints": [[0,0,1],[2,0,1],[2,3,1.5]], "v_max": 2.0, "a_max": 0.5,
      "durations": [2, 3], "start_velocity": [0.1, 0, 0], "end_velocity": [0, 0.2, 0]})");
  REQUIRE(r.waypoints.size() == 3);
  CHECK(r.waypoints[2].isApprox(Eigen::Vector3d(2, 3, 1.5)));
  CHECK(r.v_max == 2.0);
  CHECK(r.a_max == 0.5);
  REQUIRE(r.durations);
  CHECK(*r.durations == std::vector<double>{2, 3});
  CHECK(r.start_velocity.isApprox(Eigen::Vector3d(0.1, 0, 0)));
  CHECK(r.end_velocity.isApprox(Eigen::Vector3d(0, 0.2, 0)));
  const auto m = parseWaypointsRequest(R"({"waypoints": [[0,0,0],[1,1,1]]})");
  CHECK(m.v_max == 1.0);
  CHECK_FALSE(m.durations);
  CHECK(m.start_velocity.isZero());
}

TEST_CASE("parseWaypointsRequest: errors name the source and the JSON path") {
  auto bad = [](const std::string& text) { return parseWaypointsRequest(text, "w.json"); };
  CHECK_THROWS_WITH(bad(R"({"waypoints": [[0,0,0],[1,"a",1]]})"),
                    Catch::Contains("w.json: /waypoints/1/1: expected a number (got string \"a\")"));
  CHECK_THROWS_WITH(bad(R"({"waypoints": [[0,0,0],[1,1]]})"),
                    Catch::Contains("w.json: /waypoints/1: expected an array of 3 numbers (got [1,1])"));
  CHECK_THROWS_WITH(bad(R"({"waypoints": [[0,0,0]]})"),
                    Catch::Contains("/waypoints: needs at least 2 waypoints (got 1)"));
  CHECK_THROWS_WITH(bad(R"({"v_max": 1})"), Catch::Contains("w.json: /waypoints: missing"));
  CHECK_THROWS_WITH(bad(R"({"waypoints": [[0,0,0],[1,1,1]], "vmax": 2})"),
                    Catch::Contains("w.json: /vmax: unknown key"));
  CHECK_THROWS_WITH(bad(R"({"waypoints": [[0,0,0],[1,1,1]], "v_max": -2})"),
                    Catch::Contains("/v_max: must be > 0 m/s (got -2)"));
  CHECK_THROWS_WITH(bad(R"({"waypoints": [[0,0,0],[1,1,1]], "durations": [1, 2]})"),
                    Catch::Contains("/durations: 2 waypoints need 1 durations (got 2)"));
  CHECK_THROWS_WITH(bad(R"({"waypoints": [[0,0,0],[1,1,1]], "durations": [0]})"),
                    Catch::Contains("/durations/0: a duration must be > 0 s (got 0)"));
  CHECK_THROWS_WITH(bad("{\n  \"waypoints\": [[0,0,0],\n  [1,1,1]],,\n}"),
                    Catch::Contains("w.json: invalid JSON at line 3, column"));
  CHECK_THROWS_WITH(bad("[1, 2]"), Catch::Contains("w.json: /: expected an object (got array)"));
  // Regression (fuzz_waypoints_json): a number beyond double's range made nlohmann throw out_of_range,
  // which escaped the parser.
  CHECK_THROWS_WITH(bad("{\"waypoints\": [[0, 0, 1],\n [1e616, 0, 1]]}"),
                    Catch::Contains("w.json: invalid JSON at line 2, column 3: ") &&
                        Catch::Contains("number overflow parsing '1e616'"));
  CHECK_THROWS_WITH(readWaypointsFile("/nonexistent/w.json"),
                    Catch::Contains("/nonexistent/w.json: cannot open for reading"));
}

TEST_CASE("trajectoryToJson: coefficients reproduce the trajectory, CSV has every sample") {
  const auto traj = MinSnapTrajectory::solve({{0, 0, 1}, {1, 2, 1}, {3, 2, 2}}, {2.0, 2.5});
  const auto j = nlohmann::json::parse(trajectoryToJson(traj));
  REQUIRE(j["segments"].size() == 2);
  CHECK(j["total_duration"].get<double>() == Approx(4.5));
  CHECK(j["snap_cost"].get<double>() == Approx(traj.snapCost()));
  CHECK(j["length"].get<double>() == Approx(traj.length()));
  CHECK(j["max_velocity"].get<double>() == Approx(traj.maxVelocity()));
  CHECK(j["max_acceleration"].get<double>() == Approx(traj.maxAcceleration()));
  const auto& seg = j["segments"][1];
  const double t = 1.3;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis)
    for (int k = 7; k >= 0; --k) p(axis) = p(axis) * t + seg["coefficients"][axis][k].get<double>();
  CHECK((p - traj.position(2.0 + t)).norm() < 1e-12);

  std::ostringstream csv;
  writeSamplesCsv(csv, traj, 0.5);
  std::istringstream in(csv.str());
  std::string line;
  std::getline(in, line);
  CHECK(line == "t,x,y,z,vx,vy,vz,ax,ay,az,yaw");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  CHECK(rows == 10);  // 0, 0.5, ..., 4.5
}
