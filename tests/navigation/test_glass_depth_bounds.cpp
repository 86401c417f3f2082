// Depth through glass (CommittedSafetyConfig::glass_bounds_depth): which rays a known pane or this
// frame's glass masks bound, and where; what the bounded readings showed free behind a pane, kept for
// the touch that may find it open.
#include "glassnav/navigation/committed_safety.hpp"
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "../../src/navigation/glass_depth_bounds.hpp"
#include "../../src/navigation/voxel_keys.hpp"

using namespace glassnav;
using namespace glassnav::test;
using navigation_detail::GlassDepthBoundsInput;

namespace {

const Eigen::Vector3d kEye(0.0, 0.0, 1.5);

// A camera at kEye looking along +x (optical z = world x, optical x = −world y, optical y = −world z).
Eigen::Isometry3d alongX() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = kEye;
  return T;
}

// The pixel whose ray meets the plane x = kEye.x + 1 at (y, z) [px].
cv::Point pixelOf(const PinholeIntrinsics& k, double y, double z) {
  return {static_cast<int>(std::lround(k.cx - k.fx * y)), static_cast<int>(std::lround(k.cy - k.fy * (z - kEye.z())))};
}

// Range along pixel p's ray to the plane x = kEye.x + x [m].
double rangeTo(const PinholeIntrinsics& k, cv::Point p, double x) {
  return x * Eigen::Vector3d((p.x - k.cx) / k.fx, (p.y - k.cy) / k.fy, 1.0).norm();
}

GlassSurface knownPane(int id, double x, SurfaceState state) {
  GlassSurface s = paneAtX(x, -0.5, 0.5, 1.0, 2.0);
  s.id = id;
  s.state = state;
  return s;
}

GlassInstance centreMask(const PinholeIntrinsics& k, int label, int half) {
  GlassInstance g;
  g.mask = cv::Mat::zeros(k.height, k.width, CV_8UC1);
  g.box = cv::Rect(k.width / 2 - half, k.height / 2 - half, 2 * half, 2 * half);
  g.mask(g.box).setTo(255);
  g.label = label;
  g.confidence = 0.9;
  return g;
}

struct Bounds {
  cv::Mat limit, known_by;
  long n = 0;
  float at(cv::Point p) const { return limit.at<float>(p); }
  int by(cv::Point p) const { return known_by.at<int>(p); }
};

Bounds run(const std::vector<GlassSurface>& known, const std::vector<GlassInstance>* instances = nullptr,
           const FrameDetections* d = nullptr) {
  const PinholeIntrinsics k = testIntrinsics();
  const Eigen::Isometry3d T = alongX();
  const GlassDepthBoundsInput in{k, T, 1, 5.0, 0.1, known, instances, d};
  Bounds b;
  b.n = navigation_detail::glassDepthBounds(in, b.limit, b.known_by);
  return b;
}

}  // namespace

TEST_CASE("A known pane bounds the rays through it at its plane; an opening bounds nothing") {
  const PinholeIntrinsics k = testIntrinsics();
  const cv::Point centre = pixelOf(k, 0.0, 1.5), beside = pixelOf(k, 0.2, 1.5), off = pixelOf(k, 0.6, 1.5);
  const Bounds b = run({knownPane(3, 2.0, SurfaceState::Potential)});
  CHECK(b.at(centre) == Approx(rangeTo(k, centre, 2.0)).margin(1e-4));
  CHECK(b.by(centre) == 3);
  CHECK(b.at(beside) == Approx(rangeTo(k, beside, 2.0)).margin(1e-4));  // (2, 0.38): inside the half-width
  CHECK(std::isinf(b.at(off)));  // (2, 1.2): beyond the polygon and its voxel of tolerance
  CHECK(b.by(off) == -1);
  CHECK(b.n > 0);
  // Confirmed glass bounds too; an invalidated pane (an opening) and a pane beyond max_range do not.
  CHECK(run({knownPane(3, 2.0, SurfaceState::Confirmed)}).at(centre) == Approx(rangeTo(k, centre, 2.0)).margin(1e-4));
  CHECK(run({knownPane(3, 2.0, SurfaceState::Invalidated)}).n == 0);
  CHECK(run({knownPane(3, 6.0, SurfaceState::Potential)}).n == 0);
  // The nearer of two panes bounds the ray.
  const Bounds two = run({knownPane(4, 3.0, SurfaceState::Potential), knownPane(3, 2.0, SurfaceState::Potential)});
  CHECK(two.at(centre) == Approx(rangeTo(k, centre, 2.0)).margin(1e-4));
  CHECK(two.by(centre) == 3);
}

TEST_CASE("A glass mask bounds its own pixels: at its plane, at the known pane it looks through, or at the camera") {
  const PinholeIntrinsics k = testIntrinsics();
  const std::vector<GlassInstance> masks{centreMask(k, 1, 10)};
  const cv::Point centre(k.width / 2, k.height / 2), outside(2, 2);
  FrameDetections d;
  SECTION("accepted: at the detector's plane") {
    GlassSurface plane = paneAtX(3.0, -0.2, 0.2, 1.3, 1.7);
    d.surfaces.push_back(plane);
    d.labels.push_back(1);
    const Bounds b = run({}, &masks, &d);
    CHECK(b.at(centre) == Approx(rangeTo(k, centre, 3.0)).margin(1e-4));
    CHECK(std::isinf(b.at(outside)));
  }
  SECTION("rejected without a plane: at the camera, whatever part of its frame is in view") {
    RejectedInstance r;
    r.label = 1;
    r.reason = DetectionRejection::NarrowSupport;
    r.nearest_support = 2.4;  // seen obliquely, the pane may pass far nearer than its frame in view
    d.rejected.push_back(r);
    CHECK(run({}, &masks, &d).at(centre) == 0.0f);
    d.rejected[0].nearest_support = std::numeric_limits<double>::infinity();
    CHECK(run({}, &masks, &d).at(centre) == 0.0f);
    d.rejected[0].reason = DetectionRejection::GrazingView;  // edge-on glass is still glass
    CHECK(run({}, &masks, &d).at(centre) == 0.0f);
  }
  SECTION("not glass by the detector's own tests: no bound") {
    RejectedInstance r;
    r.label = 1;
    r.nearest_support = 2.4;
    for (const DetectionRejection reason : {DetectionRejection::SolidSurface, DetectionRejection::LowConfidence}) {
      r.reason = reason;
      d.rejected = {r};
      CHECK(run({}, &masks, &d).n == 0);
    }
  }
  SECTION("rejected, but mostly through a known pane: that pane's plane, also beyond its polygon") {
    RejectedInstance r;
    r.label = 1;
    r.reason = DetectionRejection::TooFewBoundaryPoints;
    r.nearest_support = std::numeric_limits<double>::infinity();  // up close: its frame out of view
    d.rejected.push_back(r);
    // The pane covers y, z within ±0.3 m at x = 2 (the mask's 10 px reach 0.4 m): most of the mask.
    GlassSurface pane = paneAtX(2.0, -0.3, 0.3, 1.2, 1.8);
    pane.id = 9;
    const std::vector<GlassInstance> wide{centreMask(k, 1, 10)};
    const Bounds b = run({pane}, &wide, &d);
    CHECK(b.at(centre) == Approx(rangeTo(k, centre, 2.0)).margin(1e-4));
    const cv::Point corner(k.width / 2 - 10, k.height / 2 - 10);  // (2, 0.38, 1.88): beside the polygon
    CHECK(b.by(corner) == -1);
    CHECK(b.at(corner) == Approx(rangeTo(k, corner, 2.0)).margin(1e-4));
  }
  SECTION("rejected with part of its frame in view, through a known pane: a nearer pane may stand in front") {
    // Enclosure seed 1002: a side pane seen in front of the far one its pixels look through, its frame
    // in view only at a post shared with a known pane; bounded at the far pane its rays freed the side
    // pane's own voxels, and the vehicle flew into it.
    RejectedInstance r;
    r.label = 1;
    r.reason = DetectionRejection::NarrowSupport;
    r.nearest_support = 1.0;
    d.rejected.push_back(r);
    GlassSurface pane = paneAtX(2.0, -0.3, 0.3, 1.2, 1.8);
    pane.id = 9;
    const Bounds b = run({pane}, &masks, &d);
    CHECK(b.at(centre) == 0.0f);
    CHECK(b.by(centre) == 9);  // known() still records the pane it looks through
  }
  SECTION("rejected with its ring not measured (NaN), through a known pane: not taken for that pane") {
    // Enclosure seed 5131: a side pane seen at a grazing angle in front of a known one, rejected for the
    // view (the detector then left nearest_support NaN); read as +inf, its rays cleared the space up to
    // the far pane, through its own voxels, and three methods flew into it.
    RejectedInstance r;
    r.label = 1;
    r.reason = DetectionRejection::GrazingView;
    d.rejected.push_back(r);
    REQUIRE(std::isnan(r.nearest_support));
    GlassSurface pane = paneAtX(2.0, -0.3, 0.3, 1.2, 1.8);
    pane.id = 9;
    const std::vector<GlassInstance> wide{centreMask(k, 1, 10)};
    const Bounds b = run({pane}, &wide, &d);
    CHECK(b.at(centre) == 0.0f);
    CHECK(b.by(centre) == 9);
  }
  SECTION("an instance seen mostly through a known opening is that opening") {
    GlassSurface plane = paneAtX(2.0, -0.2, 0.2, 1.3, 1.7);
    d.surfaces.push_back(plane);
    d.labels.push_back(1);
    CHECK(run({knownPane(5, 2.0, SurfaceState::Invalidated)}, &masks, &d).n == 0);
  }
}

TEST_CASE("Readings bounded by a pane keep what they showed free behind it, for the touch that opens it") {
  const PinholeIntrinsics k = testIntrinsics();
  const Eigen::Isometry3d T = alongX();
  const std::vector<GlassSurface> known{knownPane(3, 2.0, SurfaceState::Potential)};
  const GlassDepthBoundsInput in{k, T, 1, 5.0, 0.1, known, nullptr, nullptr};
  cv::Mat limit, known_by;
  REQUIRE(navigation_detail::glassDepthBounds(in, limit, known_by) > 0);
  std::vector<float> depth(static_cast<size_t>(k.width * k.height), 4.0f);  // a wall 4 m away
  const DepthImageView view = DepthImageView::fromFloat(depth.data(), k.width, k.height);
  std::map<int, std::unordered_set<std::uint64_t>> seen;
  navigation_detail::collectSeenThrough(in, view, limit, known_by, 1, 1.0, 100000, seen);
  CHECK(seen.empty());  // only the surfaces the caller keeps
  seen[3];
  navigation_detail::collectSeenThrough(in, view, limit, known_by, 1, 1.0, 100000, seen);
  const auto key = [](double x) { return navigation_detail::keyOf(kEye + Eigen::Vector3d(x, 0, 0), 0.1); };
  CHECK(seen[3].count(key(2.05)));
  CHECK(seen[3].count(key(2.95)));
  CHECK_FALSE(seen[3].count(key(3.25)));  // beyond seen_through_depth
  CHECK_FALSE(seen[3].count(key(1.85)));  // in front: the map has it already
  std::map<int, std::unordered_set<std::uint64_t>> capped{{3, {}}};
  navigation_detail::collectSeenThrough(in, view, limit, known_by, 1, 1.0, 50, capped);
  CHECK(capped[3].size() <= 60);  // stops growing at the cap (one ray's keys past it at most)

  // Made observed, they let the body's sphere reach across the pane's plane.
  VolumetricMapConfig c;
  c.bounds = {Eigen::Vector3d(-6, -6, 0), Eigen::Vector3d(6, 6, 3)};
  VolumetricMap map(c);
  map.insertDepth(view, k, T);  // depth 4 m everywhere, unbounded: the reference
  VolumetricMap bounded_map(c);
  DepthImageView bounded = view;
  bounded.clear_limit = limit.ptr<float>();
  bounded_map.insertDepth(bounded, k, T);
  CommittedSafety rule(bounded_map, PlanningConfig{}, CommittedSafetyConfig{});
  // 5 cm short of the pane: the sphere reaches the voxels behind the one the bounded rays end in.
  const Eigen::Vector3d short_of = kEye + Eigen::Vector3d(1.95, 0, 0);
  std::string why;
  CHECK(map.state(kEye + Eigen::Vector3d(2.15, 0, 0)) == VoxelState::Free);
  CHECK(bounded_map.state(kEye + Eigen::Vector3d(2.15, 0, 0)) == VoxelState::Unknown);
  CHECK_FALSE(rule.isSafe(short_of, {}, -1, &why));
  CHECK_THAT(why, Catch::Contains("unobserved"));
  CHECK(rule.isSafe(short_of, known, 3));  // the touch of that pane: across its plane is exempt
  rule.markObserved(seen[3]);
  CHECK(rule.isSafe(short_of, {}, -1, &why));
}

TEST_CASE("What a pane's readings showed behind it ends at glass known or segmented behind it") {
  // Held-out enclosure seed 5085: the readings through an opening also passed through a glass pane 0.7 m
  // behind it, never a surface (its masks rejected); when a touch found the opening open, those voxels
  // became observed and the vehicle flew into the pane at 0.99 m/s.
  const PinholeIntrinsics k = testIntrinsics();
  const Eigen::Isometry3d T = alongX();
  const auto key = [](double x) { return navigation_detail::keyOf(kEye + Eigen::Vector3d(x, 0, 0), 0.1); };
  std::vector<float> depth(static_cast<size_t>(k.width * k.height), 4.0f);  // a wall 4 m away
  const DepthImageView view = DepthImageView::fromFloat(depth.data(), k.width, k.height);
  // What surface 3 (a pane at x = 2) keeps behind it with `second` known as well.
  const auto behind = [&](const GlassSurface& second) {
    const std::vector<GlassSurface> known{knownPane(3, 2.0, SurfaceState::Potential), second};
    const GlassDepthBoundsInput in{k, T, 1, 5.0, 0.1, known, nullptr, nullptr};
    cv::Mat limit, known_by;
    REQUIRE(navigation_detail::glassDepthBounds(in, limit, known_by) > 0);
    std::map<int, std::unordered_set<std::uint64_t>> seen{{3, {}}};
    navigation_detail::collectSeenThrough(in, view, limit, known_by, 1, 1.0, 100000, seen);
    return seen[3];
  };
  SECTION("another known surface behind it") {
    const std::unordered_set<std::uint64_t> seen = behind(knownPane(4, 2.6, SurfaceState::Potential));
    CHECK(seen.count(key(2.05)));
    CHECK(seen.count(key(2.35)));
    CHECK_FALSE(seen.count(key(2.65)));  // the voxel of the pane behind and what lies past it
    CHECK_FALSE(seen.count(key(2.95)));
    // An opening behind it shows plain space: the segment runs its full depth.
    const std::unordered_set<std::uint64_t> open = behind(knownPane(4, 2.6, SurfaceState::Invalidated));
    CHECK(open.count(key(2.65)));
    CHECK(open.count(key(2.95)));
    // A second surface of the same pane (2 cm off its plane: parts of it seen apart) is no glass behind.
    const std::unordered_set<std::uint64_t> twins = behind(knownPane(4, 2.02, SurfaceState::Potential));
    CHECK(twins.count(key(2.55)));
    CHECK(twins.count(key(2.95)));
  }
  SECTION("glass segmented behind it (an instance seen through an opening)") {
    const std::vector<GlassSurface> known{knownPane(3, 2.0, SurfaceState::Potential)};
    std::vector<GlassInstance> masks{centreMask(k, 1, 10)};
    masks[0].behind_opening = true;
    FrameDetections d;
    const GlassDepthBoundsInput in{k, T, 1, 5.0, 0.1, known, &masks, &d};
    cv::Mat limit, known_by;
    REQUIRE(navigation_detail::glassDepthBounds(in, limit, known_by) > 0);
    const cv::Point centre(k.width / 2, k.height / 2);
    CHECK(limit.at<float>(centre) == Approx(rangeTo(k, centre, 2.0)).margin(1e-4));  // still bounded
    CHECK(known_by.at<int>(centre) == -1);  // but shows nothing behind the pane
    std::map<int, std::unordered_set<std::uint64_t>> seen{{3, {}}};
    navigation_detail::collectSeenThrough(in, view, limit, known_by, 1, 1.0, 100000, seen);
    CHECK_FALSE(seen[3].count(key(2.05)));  // the centre ray's voxels behind the pane
    CHECK_FALSE(seen[3].empty());           // rays beside the mask still show it
  }
}

TEST_CASE("The navigator keeps the space behind segmented glass unobserved, and only with the rule's bound") {
  const PinholeIntrinsics k = testIntrinsics();
  auto [frame, g] = ringlessGlass();  // a wall 3 m away; glass over the centre whose frame has no depth
  const Eigen::Isometry3d& T = *frame.T_world_camera;
  const Eigen::Vector3d through = T * k.backProject(k.cx, k.cy, 2.0);  // behind the glass's pixels
  const Eigen::Vector3d beside = T * k.backProject(5.0, 5.0, 2.0);    // outside the mask
  NavigatorConfig c = testConfig({Eigen::Vector3d(-3, -3, 0.05), Eigen::Vector3d(8, 3, 2.55)});
  c.safety.enabled = true;
  {
    Navigator nav(k, c);
    nav.addFrame(frame, {g});
    CHECK(nav.stats().glass_bounded_readings > 0);
    CHECK(nav.volumetricMap().state(through) == VoxelState::Unknown);
    CHECK(nav.volumetricMap().state(beside) == VoxelState::Free);
  }
  for (const bool bound : {false, true}) {
    NavigatorConfig off = c;
    off.safety.glass_bounds_depth = bound;
    GlassInstance unsure = g;
    unsure.confidence = 0.1;  // below τ_s: not glass to the detector, so it bounds nothing either
    Navigator nav(k, off);
    nav.addFrame(frame, {bound ? unsure : g});
    CHECK(nav.stats().glass_bounded_readings == 0);
    CHECK(nav.volumetricMap().state(through) == VoxelState::Free);
  }
}

TEST_CASE(
    "A pane seen through an opening lets no reading through it clear space, unless known glass bounds it") {
  // The simulator's overlap layer: glass behind an opening, whose ring would be the opening's frame, so
  // it is not fitted. Its rays meet glass somewhere: nothing along them is cleared (enclosure seeds 1009
  // and 1048: the depth through an opening freed the far pane's voxels, and the oracle flew into it).
  const PinholeIntrinsics k = testIntrinsics();
  std::vector<GlassInstance> behind{centreMask(k, 2, 10)};
  behind[0].behind_opening = true;
  const FrameDetections none;  // not fitted: neither a surface nor a rejection
  const cv::Point centre(k.width / 2, k.height / 2), outside(2, 2);
  const Bounds b = run({}, &behind, &none);
  CHECK(b.at(centre) == 0.0f);
  CHECK(std::isinf(b.at(outside)));
  // Through a known opening as well (a plain opening's own instance would bound nothing there).
  const Bounds open = run({knownPane(3, 1.0, SurfaceState::Invalidated)}, &behind, &none);
  CHECK(open.at(centre) == 0.0f);
  // Where a known pane bounds the ray, its plane stays the bound.
  const Bounds known = run({knownPane(3, 2.0, SurfaceState::Potential)}, &behind, &none);
  CHECK(known.at(centre) == Approx(rangeTo(k, centre, 2.0)).margin(1e-4));
  // Without the flag the same unfitted mask bounds nothing (it is no rejection the detector made).
  behind[0].behind_opening = false;
  CHECK(std::isinf(run({}, &behind, &none).at(centre)));
}

TEST_CASE("Panes reaching behind the camera bound exactly the rays that cross them (seeded poses)") {
  // A pane beside the vehicle (a corridor of glass) passes behind the camera: only the part in view can
  // be crossed, and the pixels searched must still include every ray that crosses it, as a test of every
  // pixel finds them.
  const PinholeIntrinsics k = testIntrinsics();
  const double reach = 5.0, tolerance = 0.1;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> yaw(0.0, 1.2), side(0.15, 1.5), height(1.0, 2.0);
  int behind_cases = 0, seen = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // A pane in the plane y = side, x in [-3, 4], z in [0.5, 2.5]; the camera above the origin, yawed
    // toward it.
    const double y = (trial % 2 ? 1.0 : -1.0) * side(rng);
    GlassSurface pane = makePane({{-3, y, 0.5}, {4, y, 0.5}, {4, y, 2.5}, {-3, y, 2.5}}, 0.9);
    pane.id = 5;
    pane.state = SurfaceState::Potential;
    Eigen::Isometry3d T = alongX();
    T.translation() = Eigen::Vector3d(0, 0, height(rng));
    T.linear() =
        Eigen::AngleAxisd((y > 0 ? 1.0 : -1.0) * yaw(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        T.linear();
    const Eigen::Isometry3d T_camera_world = T.inverse();
    bool behind = false;
    for (const Eigen::Vector2d& q : pane.polygon) behind |= (T_camera_world * pane.frame.to3d(q)).z() < 0.05;
    behind_cases += behind;
    const std::vector<GlassSurface> known{pane};
    const GlassDepthBoundsInput in{k, T, 1, reach, tolerance, known, nullptr, nullptr};
    cv::Mat limit, known_by;
    navigation_detail::glassDepthBounds(in, limit, known_by);
    int crossed = 0;
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d dir =
            (T.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0)).normalized();
        const double along = pane.frame.normal.dot(dir);
        const double at = pane.frame.normal.dot(pane.frame.origin - T.translation()) / along;
        if (!(at > 0) || at > reach) {
          CHECK(known_by.at<int>(v, u) == -1);
          continue;
        }
        const double d = distanceToPolygon(pane.polygon, pane.frame.to2d(T.translation() + at * dir));
        if (d < tolerance - 1e-6) {
          ++crossed;
          CHECK(known_by.at<int>(v, u) == 5);
          CHECK(limit.at<float>(v, u) == Approx(at).margin(1e-4));
        } else if (d > tolerance + 1e-6) {
          CHECK(known_by.at<int>(v, u) == -1);
        }
      }
    seen += crossed > 0;
  }
  CHECK(behind_cases >= 30);  // the case under test
  CHECK(seen >= 30);
}
