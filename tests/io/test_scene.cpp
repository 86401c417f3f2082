#include "glassnav/error.hpp"
#include "glassnav/io/scene.hpp"
#include "glassnav/io/truth.hpp"
#include "temp_dir.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace glassnav;
using Catch::Matchers::Contains;
using Catch::Matchers::Equals;

namespace {
// A 1.2 × 1.0 m window in the plane y = 2, corners ordered so the normal is −y.
const char* kScene = R"({
  "name": "glass_door",
  "bounds": {"min": [-1, -3, 0], "max": [12, 3, 3]},
  "boxes": [{"min": [0, 3, 0], "max": [12, 3.2, 3], "color": [0.2, 0.4, 0.6]},
            {"min": [5, -1, 0], "max": [6, 0, 1]}],
  "panes": [{"corners": [[1, 2, 1], [2.2, 2, 1], [2.2, 2, 2], [1, 2, 2]], "glass": true,
             "frame": 0.05, "confidence": 0.8},
            {"corners": [[4, -2, 0.5], [4, -1, 0.5], [4, -1.5, 1.5]], "glass": false}],
  "start": [0, 0, 1],
  "goals": [[10, 0, 1], [11, 1, 1.5]]
})";

// The scene text with `from` replaced by `to` (once), to make one invalid variant at a time.
std::string variant(const std::string& from, const std::string& to) {
  std::string s = kScene;
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

std::string errorOf(const std::string& text) {
  try {
    parseScene(text, "scene.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST_CASE("scene: parses every key, with the documented defaults") {
  const Scene s = parseScene(kScene);
  CHECK(s.name == "glass_door");
  CHECK(s.bounds.min().isApprox(Eigen::Vector3d(-1, -3, 0)));
  CHECK(s.bounds.max().isApprox(Eigen::Vector3d(12, 3, 3)));
  REQUIRE(s.boxes.size() == 2);
  CHECK(s.boxes[0].color.isApprox(Eigen::Vector3d(0.2, 0.4, 0.6)));
  CHECK(s.boxes[1].color.isApprox(Eigen::Vector3d::Constant(0.7)));
  REQUIRE(s.panes.size() == 2);
  CHECK(s.panes[0].confidence == 0.8);
  CHECK(s.panes[1].glass == false);
  CHECK(s.panes[1].frame == 0.05);
  CHECK(s.panes[1].confidence == 0.9);
  CHECK(s.start.isApprox(Eigen::Vector3d(0, 0, 1)));
  REQUIRE(s.goals.size() == 2);
  CHECK(s.goals[1].isApprox(Eigen::Vector3d(11, 1, 1.5)));
}

TEST_CASE("scene: pane geometry is the analytic one") {
  const Scene s = parseScene(kScene);
  const auto g = s.paneGeometries();
  REQUIRE(g.size() == 2);
  CHECK(g[0].normal.isApprox(Eigen::Vector3d(0, -1, 0)));
  CHECK(g[0].centroid.isApprox(Eigen::Vector3d(1.6, 2, 1.5)));
  CHECK(g[0].area == Approx(1.2));
  CHECK(area(g[0].frame_outline) == Approx(1.3 * 1.1));
  double band = 0;
  for (const auto& q : g[0].frameQuads()) {
    Polygon2 p;
    for (const auto& v : q) p.push_back(g[0].plane_frame.to2d(v));
    band += area(p);
    for (const auto& v : q) CHECK(std::abs(g[0].plane().signedDistance(v)) < 1e-12);
  }
  CHECK(band == Approx(1.3 * 1.1 - 1.2));
  // Triangle: centroid is the vertex mean, normal from the corner order.
  CHECK(g[1].centroid.isApprox(Eigen::Vector3d(4, -1.5, 5.0 / 6.0)));
  CHECK(g[1].normal.isApprox(Eigen::Vector3d(1, 0, 0)));
  CHECK(g[1].frameQuads().size() == 3);
}

TEST_CASE("scene: frame band tiles the outline for random convex panes") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 3 + trial % 6;
    const double r = 0.3 + U(rng), w = 0.01 + 0.1 * U(rng);
    const Eigen::Vector3d axis = Eigen::Vector3d(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(3 * U(rng), axis).toRotationMatrix();
    ScenePane pane;
    pane.frame = w;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * (k + 0.3 * U(rng)) / n;
      pane.corners.push_back(R * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0) +
                             Eigen::Vector3d(1, 2, 3));
    }
    const PaneGeometry g = paneGeometry(pane);
    CHECK(g.normal.isApprox(R.col(2), 1e-9));
    double band = 0;
    for (const auto& q : g.frameQuads()) {
      Polygon2 p;
      for (const auto& v : q) p.push_back(g.plane_frame.to2d(v));
      band += area(p);
    }
    CHECK(band == Approx(area(g.frame_outline) - g.area).epsilon(1e-9));
    for (const auto& p : g.polygon) CHECK(distanceToBoundary(g.frame_outline, p) >= w - 1e-9);
  }
}

TEST_CASE("scene: JSON round trip is lossless") {
  const Scene s = parseScene(kScene);
  const Scene t = parseScene(sceneToJson(s));
  CHECK(sceneToJson(t) == sceneToJson(s));
  CHECK(t.panes[0].corners[2] == s.panes[0].corners[2]);
  test::TempDir dir;
  saveScene(s, dir / "s.json");
  CHECK(sceneToJson(loadScene(dir / "s.json")) == sceneToJson(s));
}

TEST_CASE("scene: errors name the file and the JSON path") {
  CHECK_THAT(errorOf(variant("\"name\"", "\"nmae\"")),
             Equals("scene.json: nmae: unknown key (allowed: name, bounds, boxes, panes, start, goals)"));
  CHECK_THAT(errorOf(variant("\"color\"", "\"colour\"")),
             Equals("scene.json: boxes[0].colour: unknown key (allowed: min, max, color)"));
  CHECK_THAT(errorOf(variant("\"glass\": false", "\"glas\": false")),
             Equals("scene.json: panes[1].glas: unknown key (allowed: corners, glass, frame, confidence)"));
  CHECK_THAT(errorOf(variant("\"bounds\"", "\"b\"")), Contains("scene.json: b: unknown key"));
  CHECK_THAT(errorOf(variant("\"start\": [0, 0, 1],", "")),
             Equals("scene.json: start: missing required key"));
  CHECK_THAT(errorOf(variant("\"max\": [6, 0, 1]", "\"max\": [6, 0]")),
             Equals("scene.json: boxes[1].max: expected an array of 3 numbers (got 2 elements)"));
  CHECK_THAT(errorOf(variant("\"max\": [6, 0, 1]", "\"max\": [6, 0, \"1\"]")),
             Equals("scene.json: boxes[1].max[2]: expected a number (got string)"));
  CHECK_THAT(
      errorOf(variant("\"max\": [6, 0, 1]", "\"max\": [4, 0, 1]")),
      Equals("scene.json: boxes[1]: min must be < max on every axis (got min [5, -1, 0], max [4, 0, 1])"));
  CHECK_THAT(errorOf(variant("[0.2, 0.4, 0.6]", "[200, 0.4, 0.6]")),
             Equals("scene.json: boxes[0].color[0]: must be in [0, 1] (got 200)"));
  CHECK_THAT(errorOf(variant("\"glass\": true", "\"glass\": 1")),
             Equals("scene.json: panes[0].glass: expected true or false (got number)"));
  CHECK_THAT(errorOf(variant("\"confidence\": 0.8", "\"confidence\": 1.5")),
             Equals("scene.json: panes[0].confidence: must be in [0, 1] (got 1.5)"));
  CHECK_THAT(errorOf(variant("\"frame\": 0.05", "\"frame\": -0.1")),
             Equals("scene.json: panes[0].frame: must be finite and >= 0 m (got -0.1)"));
  CHECK_THAT(errorOf(variant("[[4, -2, 0.5], [4, -1, 0.5], [4, -1.5, 1.5]]", "[[4, -2, 0.5], [4, -1, 0.5]]")),
             Equals("scene.json: panes[1].corners: need at least 3 corners (got 2)"));
  CHECK_THAT(errorOf(variant("[[4, -2, 0.5], [4, -1, 0.5], [4, -1.5, 1.5]]",
                             "[[4, -2, 0.5], [4, -1, 0.5], [4, 0, 0.5]]")),
             Equals("scene.json: panes[1].corners: degenerate polygon (zero area)"));
  CHECK_THAT(
      errorOf(variant("[[1, 2, 1], [2.2, 2, 1], [2.2, 2, 2], [1, 2, 2]]",
                      "[[1, 2, 1], [2.2, 2, 1], [1.4, 2, 1.3], [1, 2, 2]]")),
      Equals("scene.json: panes[0].corners: not a convex polygon in order (turns back at corners[2])"));
  CHECK_THAT(errorOf(variant("[[1, 2, 1], [2.2, 2, 1], [2.2, 2, 2], [1, 2, 2]]",
                             "[[1, 2, 1], [2.2, 2, 2], [2.2, 2, 1], [1, 2, 2]]")),
             Equals("scene.json: panes[0].corners: degenerate polygon (zero area)"));
  CHECK_THAT(errorOf(variant("\"start\": [0, 0, 1]", "\"start\": [0, 0, 4]")),
             Equals("scene.json: start: [0, 0, 4] is outside bounds [-1, -3, 0] .. [12, 3, 3]"));
  CHECK_THAT(errorOf(variant("[11, 1, 1.5]", "[11, 1, -1]")),
             Contains("scene.json: goals[1]: [11, 1, -1] is outside bounds"));
  CHECK_THAT(errorOf(variant("\"boxes\": [", "\"boxes\": [,")),
             Contains("scene.json: invalid JSON: parse error at line 4, column"));
  CHECK_THAT(errorOf("[1, 2]"), Equals("scene.json: top level: expected an object (got array)"));
}

TEST_CASE("scene: non-coplanar corners are reported with the offset") {
  // A saddle: corners alternately 0.07 m in front of and behind the plane y = 2.
  const std::string text = variant("[[1, 2, 1], [2.2, 2, 1], [2.2, 2, 2], [1, 2, 2]]",
                                   "[[1, 2.07, 1], [2.2, 1.93, 1], [2.2, 2.07, 2], [1, 1.93, 2]]");
  CHECK_THAT(errorOf(text), Equals("scene.json: panes[0].corners: not coplanar (0.07 m off)"));
  // Within the 5 mm tolerance the pane is accepted.
  CHECK_NOTHROW(parseScene(variant("[[1, 2, 1], [2.2, 2, 1]", "[[1, 2.004, 1], [2.2, 2, 1]")));
}

TEST_CASE("scene: programmatic scenes are validated the same way") {
  Scene s = parseScene(kScene);
  s.panes[0].corners = {{1, 2.16, 1}, {2.2, 1.84, 1}, {2.2, 2.16, 2}, {1, 1.84, 2}};
  CHECK_THROWS_WITH(s.validate(), "panes[0].corners: not coplanar (0.16 m off)");
  s = parseScene(kScene);
  s.boxes[1].color.x() = std::nan("");
  CHECK_THROWS_WITH(s.validate(), "boxes[1].color[0]: must be in [0, 1] (got nan)");
}

TEST_CASE("scene: missing file and the shipped corridor") {
  CHECK_THROWS_WITH(loadScene("/nonexistent/scene.json"), "/nonexistent/scene.json: cannot open");
  const Scene corridor = loadScene(std::string(GLASSNAV_SOURCE_DIR) + "/data/scenes/corridor.json");
  CHECK(corridor.panes.size() >= 4);
  int openings = 0;
  for (const auto& p : corridor.panes) openings += !p.glass;
  CHECK(openings >= 1);
  const auto truth = sceneTruth(corridor);
  REQUIRE(truth.size() == corridor.panes.size());
  CHECK(truth[0].id == 1);
}
