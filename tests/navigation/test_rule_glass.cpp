// The committed-safe rule near glass: the surface margin, "may only leave" for a check that starts near a
// surface or beside unobserved space, and the unresolved-glass layer (segmented glass without a plane).
#include "glassnav/error.hpp"
#include "glassnav/navigation/committed_safety.hpp"
#include "glassnav/navigation/navigator.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/planning/yaw.hpp"
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

using namespace glassnav;
using namespace glassnav::test;

namespace {

const Eigen::Vector3d kEye(0.0, 0.0, 1.5);

// Free space observed by rays from kEye out to 6 m, within `azimuth` and `elevation` of +x [deg].
VolumetricMap rayMap(double azimuth, double elevation) {
  VolumetricMapConfig c;
  c.bounds = {Eigen::Vector3d(-6, -6, 0), Eigen::Vector3d(6, 6, 3)};
  c.max_range = 5.0;
  c.unknown_is_free = true;
  VolumetricMap map(c);
  std::vector<Eigen::Vector3d> points;
  for (double az = -azimuth; az <= azimuth; az += 0.5)
    for (double el = -elevation; el <= elevation; el += 0.5) {
      const double a = az * M_PI / 180, e = el * M_PI / 180;
      points.push_back(kEye + 6.0 * Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)));
    }
  map.insertPointCloud(points, kEye);
  return map;
}

// Every voxel round kEye observed (rays all round, ±60° of elevation).
VolumetricMap openMap() { return rayMap(180.0, 60.0); }

MinSnapTrajectory along(const Eigen::Vector3d& from, const Eigen::Vector3d& velocity, double duration) {
  MinSnapTrajectory t = MinSnapTrajectory::constantVelocity(from, velocity, duration);
  t.setYaw(YawProfile::constant(0.0, duration));
  return t;
}

// A camera at kEye looking along +x (optical z = world x, optical x = −world y, optical y = −world z).
Eigen::Isometry3d cameraAlongX() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = kEye;
  return T;
}

// Support image flagging the centre 20 x 20 px as glass without a plane, its frame `range` away [m].
std::vector<float> centreSupport(const PinholeIntrinsics& k, float range) {
  std::vector<float> support(static_cast<size_t>(k.width * k.height), 0.0f);
  for (int v = k.height / 2 - 10; v < k.height / 2 + 10; ++v)
    for (int u = k.width / 2 - 10; u < k.width / 2 + 10; ++u) support[static_cast<size_t>(v * k.width + u)] = range;
  return support;
}

NavigatorConfig ruleConfig() {
  NavigatorConfig c = testConfig({Eigen::Vector3d(-3, -2, 0.05), Eigen::Vector3d(8, 2, 2.55)});
  c.safety.enabled = true;
  return c;
}

}  // namespace

CommittedSafetyConfig strict() {
  CommittedSafetyConfig c;
  c.strict_glass = true;
  return c;
}

TEST_CASE("The rule keeps the vehicle radius plus the surface margin from glass, strict or not") {
  // A detected plane is centimetres off the pane: the body sphere alone let a vehicle rest 0.256 m from
  // a fitted plane 1.8 cm behind the real pane, 1.2 cm into it (l-corner soak seed 5106).
  const VolumetricMap map = openMap();
  const double r = PlanningConfig{}.vehicle_radius;
  GlassSurface pane = paneAtX(1.0, -1.0, 1.0, 0.5, 2.5);
  pane.id = 4;
  for (const CommittedSafetyConfig& config : {strict(), CommittedSafetyConfig{}}) {
    CommittedSafety rule(map, PlanningConfig{}, config);
    REQUIRE(rule.surfaceClearance() == Approx(r + 0.05));
    CHECK_FALSE(rule.isSafe({1.0 - r - 0.03, 0.0, 1.5}, {pane}));  // outside the body, inside the margin
    CHECK(rule.isSafe({1.0 - r - 0.06, 0.0, 1.5}, {pane}));
  }
  CommittedSafetyConfig none = strict();
  none.surface_margin = 0.0;
  CHECK(CommittedSafety(map, PlanningConfig{}, none).isSafe({1.0 - r - 0.03, 0.0, 1.5}, {pane}));
  none.surface_margin = -0.01;
  CHECK_THROWS_WITH(none.validate(), Catch::Contains("CommittedSafetyConfig.surface_margin"));
}

TEST_CASE("Strict or with depth through glass bounded, a check that starts near a surface may leave it, never come nearer") {
  const VolumetricMap map = openMap();
  GlassSurface pane = paneAtX(1.0, -1.0, 1.0, 0.5, 2.5);
  pane.id = 2;
  const Eigen::Vector3d near(1.0 - 0.27, 0.0, 1.5);  // inside the clearance already (after a touch)
  CommittedSafetyConfig plain;
  plain.glass_bounds_depth = false;
  for (const CommittedSafetyConfig& config : {strict(), CommittedSafetyConfig{}, plain}) {
    CommittedSafety rule(map, PlanningConfig{}, config);
    rule.markSwept(near);
    const BackupVerdict away = rule.check(along(near, {-0.3, 0, 0}, 3.0), 0.0, 0.3, {pane});
    // Without an origin the start is checked like any sample: the navigator leaves such a surface out.
    CHECK(away.safe == config.glass_bounds_depth);
    const BackupVerdict closer = rule.check(along(near, {0.2, 0, 0}, 3.0), 0.0, 0.3, {pane});
    CHECK_FALSE(closer.safe);
    CHECK_THAT(closer.problem, Catch::Contains("surface 2"));
    VehicleState at_rest;
    at_rest.position = near;
    // Holding where it is does not come nearer.
    CHECK(rule.safeStop(at_rest, {pane}).verified_free == config.glass_bounds_depth);
  }
}

TEST_CASE("Strict or with depth through glass bounded, an unobserved voxel beside the start fails only samples nearer to it") {
  // Depth all round but from behind (azimuth beyond ±100°): the start sphere's rear is unobserved.
  const VolumetricMap map = rayMap(100.0, 89.5);
  CommittedSafety rule(map, PlanningConfig{}, strict());
  // At the eye: the observed sphere reaches voxels behind it that no ray crossed.
  const Eigen::Vector3d start = kEye;
  Eigen::Vector3d voxel;
  REQUIRE_FALSE(rule.isSafe(start, {}, -1, nullptr, &voxel));
  REQUIRE(voxel.x() < start.x());
  CHECK(rule.check(along(start, {0.3, 0, 0}, 3.0), 0.0, 0.3, {}).safe);     // away from it
  CHECK_FALSE(rule.check(along(start, {-0.3, 0, 0}, 3.0), 0.0, 0.3, {}).safe);  // toward it
  // The default (glass_bounds_depth) keeps this part of strict glass: a vehicle stopped beside a pane,
  // whose sphere reaches the space behind it, may leave.
  CommittedSafety by_default(map, PlanningConfig{}, CommittedSafetyConfig{});
  CHECK(by_default.check(along(start, {0.3, 0, 0}, 3.0), 0.0, 0.3, {}).safe);
  CHECK_FALSE(by_default.check(along(start, {-0.3, 0, 0}, 3.0), 0.0, 0.3, {}).safe);
  // Without either, the start is checked like any sample: nothing beside an unobserved voxel is verified.
  CommittedSafetyConfig plain;
  plain.glass_bounds_depth = false;
  CHECK_FALSE(CommittedSafety(map, PlanningConfig{}, plain).check(along(start, {0.3, 0, 0}, 3.0), 0.0, 0.3, {}).safe);
}

TEST_CASE("Glass segmented without a plane is unresolved along its rays until a clear look") {
  const VolumetricMap map = openMap();
  CommittedSafetyConfig config = strict();
  config.unresolved_pixel_stride = 1;
  CommittedSafety rule(map, PlanningConfig{}, config);
  rule.markSwept(kEye);
  const PinholeIntrinsics k = testIntrinsics();
  const Eigen::Isometry3d T = cameraAlongX();
  // Depth 4 m everywhere (a wall seen through the glass); the centre 20 × 20 px is glass without a plane,
  // its frame's nearest point 2 m away: unresolved from 1 m (unresolved_near_fraction 0.5) to the wall.
  std::vector<float> depth(static_cast<size_t>(k.width * k.height), 4.0f);
  const std::vector<float> support = centreSupport(k, 2.0f);
  const DepthImageView view = DepthImageView::fromFloat(depth.data(), k.width, k.height);
  rule.observeUnresolved(view, support.data(), k, T);
  CHECK(rule.unresolvedVoxelCount() > 0);
  CHECK_FALSE(rule.isUnresolved(kEye + Eigen::Vector3d(0.8, 0, 0)));  // nearer than half the frame's range
  CHECK(rule.isUnresolved(kEye + Eigen::Vector3d(1.5, 0, 0)));
  CHECK(rule.isUnresolved(kEye + Eigen::Vector3d(3.5, 0, 0)));
  CHECK_FALSE(rule.isUnresolved(kEye + Eigen::Vector3d(4.5, 0, 0)));  // beyond the depth reading
  CHECK_FALSE(rule.isUnresolved(kEye + Eigen::Vector3d(2.0, 1.5, 0)));  // outside the mask's cone

  // The rule: a flight into the cone stops short of it; unresolved voxels fail as unobserved.
  const BackupVerdict into = rule.check(along(kEye, {0.9, 0, 0}, 4.0), 0.0, 1.0, {});
  CHECK_FALSE(into.safe);
  CHECK_THAT(into.problem, Catch::Contains("unresolved glass"));
  CHECK(rule.check(along(kEye, {0.3, 0, 0}, 1.0), 0.0, 1.0, {}).safe);  // 0.3 m on, braking short of 1 m

  SECTION("a frame that flags the same pixels keeps them") {
    rule.observeUnresolved(view, support.data(), k, T);
    CHECK(rule.isUnresolved(kEye + Eigen::Vector3d(1.5, 0, 0)));
  }
  SECTION("a look through unflagged pixels releases what lies in front of its depth, not behind") {
    std::vector<float> near_wall(depth.size(), 2.0f);  // now a wall at 2 m hides what lies beyond
    rule.observeUnresolved(DepthImageView::fromFloat(near_wall.data(), k.width, k.height), nullptr, k, T);
    CHECK_FALSE(rule.isUnresolved(kEye + Eigen::Vector3d(1.5, 0, 0)));
    CHECK(rule.isUnresolved(kEye + Eigen::Vector3d(3.5, 0, 0)));
  }
  SECTION("invalid depth releases nothing") {
    std::vector<float> holes(depth.size(), 0.0f);
    const size_t before = rule.unresolvedVoxelCount();
    rule.observeUnresolved(DepthImageView::fromFloat(holes.data(), k.width, k.height), nullptr, k, T);
    CHECK(rule.unresolvedVoxelCount() == before);
  }
  SECTION("swept voxels are never unresolved") {
    rule.markSwept(kEye + Eigen::Vector3d(1.5, 0, 0));
    CHECK_FALSE(rule.isUnresolved(kEye + Eigen::Vector3d(1.5, 0, 0)));
  }
  SECTION("without a frame in view the glass may be as near as the body") {
    CommittedSafety fresh(map, PlanningConfig{}, config);
    std::vector<float> unbounded(depth.size(), 0.0f);
    for (size_t i = 0; i < support.size(); ++i)
      if (support[i] > 0) unbounded[i] = std::numeric_limits<float>::infinity();
    fresh.observeUnresolved(view, unbounded.data(), k, T);
    CHECK(fresh.isUnresolved(kEye + Eigen::Vector3d(0.4, 0, 0)));
    CHECK_FALSE(fresh.isUnresolved(kEye + Eigen::Vector3d(0.1, 0, 0)));  // within the vehicle radius
  }
  SECTION("known glass on the way: unresolved only beyond it; a known opening: nothing") {
    CommittedSafety fresh(map, PlanningConfig{}, config);
    GlassSurface pane = paneAtX(kEye.x() + 2.0, -1.5, 1.5, 0.0, 3.0);
    fresh.observeUnresolved(view, support.data(), k, T, {pane});
    CHECK_FALSE(fresh.isUnresolved(kEye + Eigen::Vector3d(1.5, 0, 0)));
    CHECK(fresh.isUnresolved(kEye + Eigen::Vector3d(3.0, 0, 0)));
    GlassSurface opening = pane;
    opening.state = SurfaceState::Invalidated;
    CommittedSafety other(map, PlanningConfig{}, config);
    other.observeUnresolved(view, support.data(), k, T, {opening});
    CHECK(other.unresolvedVoxelCount() == 0);
    GlassSurface aside = paneAtX(kEye.x() + 2.0, 2.0, 3.0, 0.0, 3.0);  // beside the cone
    other.observeUnresolved(view, support.data(), k, T, {aside});
    CHECK(other.isUnresolved(kEye + Eigen::Vector3d(1.5, 0, 0)));
    REQUIRE(other.isUnresolved(kEye + Eigen::Vector3d(3.0, 0, 0)));
    // A flagged look through the opening releases what it sees beyond it (in front of its depth); in
    // front of the opening the flagged look keeps it.
    other.observeUnresolved(view, support.data(), k, T, {opening});
    CHECK_FALSE(other.isUnresolved(kEye + Eigen::Vector3d(3.0, 0, 0)));
    CHECK(other.isUnresolved(kEye + Eigen::Vector3d(1.5, 0, 0)));
  }
  CHECK_THROWS_AS(rule.observeUnresolved(DepthImageView::fromFloat(depth.data(), 10, 10), nullptr, k, T), Error);
}

TEST_CASE("Touching known glass, what may stand behind it is exempt only while the body is short of it") {
  const VolumetricMap map = openMap();
  CommittedSafetyConfig config = strict();
  config.unresolved_pixel_stride = 1;
  const PinholeIntrinsics k = testIntrinsics();
  const Eigen::Isometry3d T = cameraAlongX();
  // The centre 20 x 20 px glass without a plane, a wall 4 m away behind it, a known pane 2 m ahead.
  std::vector<float> depth(static_cast<size_t>(k.width * k.height), 4.0f);
  const std::vector<float> support = centreSupport(k, 2.0f);
  const DepthImageView view = DepthImageView::fromFloat(depth.data(), k.width, k.height);
  CommittedSafety fresh(map, PlanningConfig{}, config);
  GlassSurface pane = paneAtX(kEye.x() + 2.0, -1.5, 1.5, 0.0, 3.0);
  pane.id = 7;
  fresh.markSwept(kEye);
  fresh.observeUnresolved(view, support.data(), k, T, {pane});
  const Eigen::Vector3d behind = kEye + Eigen::Vector3d(2.15, 0, 0);  // the first voxel beyond the pane
  REQUIRE(fresh.isUnresolved(behind));
  // The body 0.15 m short of the pane: its observed sphere reaches the voxel behind it.
  const Eigen::Vector3d short_of = kEye + Eigen::Vector3d(1.85, 0, 0);
  std::string why;
  CHECK_FALSE(fresh.isSafe(short_of, {pane}, -1, &why));
  CHECK_THAT(why, Catch::Contains("unresolved glass"));
  CHECK(fresh.isSafe(short_of, {pane}, 7));     // the touch of this pane
  CHECK_FALSE(fresh.isSafe(short_of, {pane}, 3));  // a touch of another surface
  // Past the plane the voxels ahead are on the body's side: not exempt.
  CHECK_FALSE(fresh.isSafe(kEye + Eigen::Vector3d(2.05, 0, 0), {pane}, 7, &why));
  CHECK_THAT(why, Catch::Contains("unresolved glass"));
}

TEST_CASE("The navigator counts glass rejected for want of a plane as unresolved, and only that") {
  // A glass instance over the image centre whose frame ring has no depth (too few boundary points):
  // unresolved; the same instance below τ_s is not glass to the navigator and marks nothing.
  const PinholeIntrinsics k = testIntrinsics();
  auto [frame, g] = ringlessGlass();
  CHECK(wantsPlane(DetectionRejection::TooFewBoundaryPoints));
  CHECK(wantsPlane(DetectionRejection::NarrowSupport));
  CHECK_FALSE(wantsPlane(DetectionRejection::LowConfidence));
  CHECK_FALSE(wantsPlane(DetectionRejection::SolidSurface));
  {
    Navigator nav(k, ruleConfig());
    GlassInstance unsure = g;
    unsure.confidence = 0.5;
    nav.addFrame(frame, {unsure});
    CHECK(nav.stats().unresolved_instances == 0);
  }
  Navigator nav(k, ruleConfig());
  nav.addFrame(frame, {g});
  CHECK(nav.stats().unresolved_instances == 1);
  CHECK(nav.surfaces().surfaces().empty());
}

TEST_CASE("A rejection records the range of the nearest frame point in view") {
  // The ring's depth is one column of a vertical post 2 m away: a narrow support, its nearest point ~2 m.
  const PinholeIntrinsics k = testIntrinsics();
  GlassDetector detector(k);
  cv::Mat depth = cv::Mat::zeros(k.height, k.width, CV_32FC1);
  const cv::Rect inside(30, 10, 20, 40);
  for (int v = 0; v < k.height; ++v)
    depth.at<float>(v, inside.x - 1) = 2.0f;
  GlassInstance g;
  g.mask = cv::Mat::zeros(k.height, k.width, CV_8UC1);
  g.mask(inside).setTo(255);
  g.box = inside;
  g.label = 7;
  g.confidence = 0.95;
  const FrameDetections d = detector.detect(depth, Eigen::Isometry3d::Identity(), {g});
  REQUIRE(d.surfaces.empty());
  REQUIRE(d.rejected.size() == 1);
  CHECK(wantsPlane(d.rejected[0].reason));
  CHECK(d.rejected[0].nearest_support == Approx(2.0).margin(0.1));
  // A low-confidence rejection measured no ring.
  g.confidence = 0.1;
  CHECK(std::isnan(detector.detect(depth, Eigen::Isometry3d::Identity(), {g}).rejected[0].nearest_support));
}
