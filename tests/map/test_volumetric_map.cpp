#include "glassnav/map/volumetric_map.hpp"

#include "glassnav/error.hpp"
#include "glassnav/planning/replanner.hpp"
#include "glassnav/planning/touch_action.hpp"

#include <octomap/OcTree.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <set>

// The map's internal hash sets and cache, tested directly: their deletion logic is easy to get wrong
// and the map-level tests only exercise it through a few voxels.
#include "../../src/map/volumetric_internal.hpp"

using namespace glassnav;

namespace {

struct Box {
  Eigen::Vector3d min, max;
};

// Camera at `position` looking horizontally along `yaw` (body +x with the default camera mounting).
Eigen::Isometry3d cameraPose(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d t = TouchActionPlanner::bodyPose(position, yaw) * TouchActionConfig::defaultBodyCamera();
  t.translation() = position;
  return t;
}

// Ray-cast depth (metres along the optical axis) of axis-aligned boxes, 16-bit at 1000 units/m.
std::vector<std::uint16_t> renderDepth(const std::vector<Box>& boxes, const PinholeIntrinsics& k,
                                       const Eigen::Isometry3d& T_world_camera) {
  std::vector<std::uint16_t> depth(static_cast<size_t>(k.width * k.height), 0);
  const Eigen::Vector3d o = T_world_camera.translation();
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d =
          T_world_camera.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& b : boxes) {
        const auto t = AxisAlignedBox{b.min, b.max}.rayEntry(o, d, best);
        if (t && *t > 0) best = *t;
      }
      if (std::isfinite(best) && best < 60.0)
        depth[static_cast<size_t>(v * k.width + u)] = static_cast<std::uint16_t>(std::lround(best * 1000.0));
    }
  return depth;
}

PinholeIntrinsics smallCamera() {
  PinholeIntrinsics k;
  k.width = 160;
  k.height = 120;
  k.fx = k.fy = 131.25;
  k.cx = 79.5;
  k.cy = 59.5;
  return k;
}

const Box kWall{{3.0, -6, -4}, {3.2, 6, 4}};  // a wall 3 m ahead of a camera at the origin looking +x

GlassSurface pane(double x, double half) {
  GlassSurface s;
  s.id = 5;
  s.state = SurfaceState::Confirmed;
  s.centroid = Eigen::Vector3d(x, 0, 0);
  s.normal = Eigen::Vector3d::UnitX();
  s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(s.centroid, s.normal), s.centroid);
  s.polygon = counterClockwise(s.frame.to2d(
      std::vector<Eigen::Vector3d>{{x, -half, -half}, {x, half, -half}, {x, half, half}, {x, -half, half}}));
  return s;
}

}  // namespace

TEST_CASE("VolumetricMap: a depth frame of a wall gives occupied, free and unknown space") {
  VolumetricMap map;
  const PinholeIntrinsics k = smallCamera();
  const auto pose = cameraPose(Eigen::Vector3d::Zero(), 0.0);
  const InsertStats st = map.insertDepth(renderDepth({kWall}, k, pose), 1000.0, k, pose);
  CHECK(st.pixels_visited == 160 * 120);
  CHECK(st.used + st.invalid + st.too_close + st.skipped_outside == st.pixels_visited);
  CHECK(st.beyond_range == 0);
  CHECK(st.hit_voxels > 100);
  CHECK(st.changed_voxels >= st.hit_voxels);
  CHECK(map.state({3.05, 0, 0}) == VoxelState::Occupied);
  CHECK(map.state({1.5, 0.2, -0.1}) == VoxelState::Free);
  CHECK(map.state({5.0, 0, 0}) == VoxelState::Unknown);
  CHECK(map.state({-1.0, 0, 0}) == VoxelState::Unknown);
  CHECK(map.isFree({1.5, 0, 0}));
  CHECK_FALSE(map.isFree({2.9, 0, 0}));  // 0.15 m from the wall face
  CHECK(map.isFree({2.55, 0, 0}));       // 0.45 m away
  CHECK(map.isFree({5.0, 0, 0}));        // unknown is optimistic by default
  CHECK(map.occupiedVoxelCount() == static_cast<size_t>(st.hit_voxels));
  CHECK(std::string(toString(VoxelState::Free)) == "free");
}

TEST_CASE("VolumetricMap: sphere check matches the documented voxel-centre rule") {
  VolumetricMapConfig c;
  VolumetricMap map(c);
  const Eigen::Vector3d obstacle(1.03, 0.02, 1.01);
  map.insertPointCloud({obstacle}, {0.0, 0.0, 1.0});
  const auto& tree = map.octree();
  const octomap::OcTreeKey ok = tree.coordToKey(octomap::point3d(1.03f, 0.02f, 1.01f));
  const octomap::point3d oc = tree.keyToCoord(ok);
  const Eigen::Vector3d centre(oc.x(), oc.y(), oc.z());
  // Voxel-centre distances in whole voxels, so the comparison is exact (no float round-off at 0.3 m).
  const double reach = c.collision_radius / c.resolution + 0.5;
  for (double dx = -0.6; dx <= 0.6; dx += 0.013)
    for (double dy : {0.0, 0.11, 0.27}) {
      const Eigen::Vector3d p = centre + Eigen::Vector3d(dx, dy, 0.04);
      if (std::abs(std::remainder(p.x(), c.resolution)) < 1e-4) continue;  // on a face: see below
      const octomap::OcTreeKey pk = tree.coordToKey(octomap::point3d(p.x(), p.y(), p.z()));
      const int ex = pk[0] - ok[0], ey = pk[1] - ok[1], ez = pk[2] - ok[2];
      const int d2 = ex * ex + ey * ey + ez * ez;
      INFO("p = " << p.transpose() << ", voxel-centre distance " << std::sqrt(d2) << " voxels");
      CHECK(map.isFree(p) == (d2 > reach * reach + 1e-9));
    }
  // On a face between a free voxel and a blocked one, a point counts as blocked: a trajectory through it
  // lands a rounding error to either side.
  const double face = centre.x() + (std::floor(reach) + 0.5) * c.resolution;  // blocked below, free above
  CHECK_FALSE(map.isFree({face - 1e-3, centre.y(), centre.z()}));
  CHECK(map.isFree({face + 1e-3, centre.y(), centre.z()}));
  CHECK_FALSE(map.isFree({face + 1e-7, centre.y(), centre.z()}));
}

TEST_CASE("VolumetricMap: isSegmentFree visits every voxel, so a free chord is free at every point") {
  VolumetricMapConfig c;
  c.unknown_is_free = true;
  VolumetricMap map(c);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<Eigen::Vector3d> obstacles;
  for (int i = 0; i < 6; ++i) obstacles.emplace_back(u(rng), u(rng), 1.0 + 0.3 * u(rng));
  map.insertPointCloud(obstacles, {0.0, 0.0, 5.0});
  int free = 0, blocked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Eigen::Vector3d a(u(rng), u(rng), 1.0 + 0.3 * u(rng));
    const Eigen::Vector3d b(u(rng), u(rng), 1.0 + 0.3 * u(rng));
    const bool segment = map.isSegmentFree(a, b, 0.05);
    // Exact, not sampled: the step does not change the answer.
    CHECK(map.isSegmentFree(a, b, 100.0) == segment);
    CHECK(map.isSegmentFree(a, b, 1e-4) == segment);
    // Dense samples (0.5 mm) stand in for every point.
    const int n = static_cast<int>(std::ceil((b - a).norm() / 5e-4)) + 1;
    bool all = true;
    for (int i = 0; i <= n && all; ++i) all = map.isFree(a + (b - a) * (static_cast<double>(i) / n));
    INFO("trial " << trial << ": " << a.transpose() << " -> " << b.transpose());
    CHECK(segment == all);
    ++(segment ? free : blocked);
  }
  CHECK(free > 20);
  CHECK(blocked > 20);
  CHECK_FALSE(map.isSegmentFree({0, 0, 1}, {std::nan(""), 0, 1}, 0.05));
  // Unused, but checked as for every CollisionChecker (a caller's step suits any checker).
  CHECK_THROWS_WITH(map.isSegmentFree({0, 0, 1}, {1, 0, 1}, 0.0),
                    "VolumetricMap::isSegmentFree: step must be > 0 m (got 0)");
  CHECK_THROWS_WITH(map.isSegmentFree({0, 0, 1}, {1, 0, 1}, -1.0),
                    "VolumetricMap::isSegmentFree: step must be > 0 m (got -1)");
  CHECK_THROWS_AS(map.isSegmentFree({0, 0, 1}, {1, 0, 1}, std::nan("")), Error);
}

TEST_CASE("VolumetricMap: confirmed glass survives later depth frames whose rays pass through it") {
  VolumetricMap map;
  const PinholeIntrinsics k = smallCamera();
  const auto pose = cameraPose(Eigen::Vector3d::Zero(), 0.0);
  const auto depth = renderDepth({kWall}, k, pose);  // glass is transparent: depth sees the wall behind
  map.insertDepth(depth, 1000.0, k, pose);

  // Control: a pane that only depth put into the octree is carved away by the next frames.
  VolumetricMap control;
  std::vector<Eigen::Vector3d> phantom;
  for (double y = -0.5; y <= 0.5; y += 0.05)
    for (double z = -0.5; z <= 0.5; z += 0.05) phantom.emplace_back(2.0, y, z);
  control.insertPointCloud(phantom, Eigen::Vector3d::Zero());
  REQUIRE_FALSE(control.isFree({2.0, 0, 0}));

  // Confirm the pane, then fly the same frames through it.
  const long added = map.insertConfirmedGlass(pane(2.0, 0.5));
  CHECK(added > 50);
  CHECK(map.glassVoxelCount() == static_cast<size_t>(added));
  CHECK(map.isGlass({2.0, 0.1, 0.1}));
  REQUIRE_FALSE(map.isFree({2.0, 0, 0}));
  for (int frame = 0; frame < 6; ++frame) {
    map.insertDepth(depth, 1000.0, k, pose);
    control.insertDepth(depth, 1000.0, k, pose);
  }
  // The depth octree itself now holds the pane's voxels as free: the rays did pass through them ...
  const octomap::OcTreeNode* node = map.octree().search(2.0, 0.0, 0.0);
  REQUIRE(node != nullptr);
  CHECK_FALSE(map.octree().isNodeOccupied(node));
  CHECK(control.isFree({2.0, 0, 0}));
  // ... but the glass layer keeps the pane blocked.
  CHECK(map.state({2.0, 0, 0}) == VoxelState::Occupied);
  CHECK_FALSE(map.isFree({2.0, 0, 0}));
  CHECK_FALSE(map.isFree({1.85, 0.3, -0.2}));
  CHECK(map.isFree({1.5, 0, 0}));
  CHECK(map.isFree({2.0, 0.0, 0.9}));  // above the pane, 0.4 m clear of its top edge
}

TEST_CASE("VolumetricMap: a voxel that turns free is released by the cache") {
  VolumetricMap map;
  const Eigen::Vector3d origin(0, 0, 0);
  map.insertPointCloud({{2.0, 0.0, 0.0}}, origin);
  REQUIRE_FALSE(map.isFree({2.0, 0, 0}));
  // Later rays go through to 4 m: the occupied voxel is observed free repeatedly.
  for (int i = 0; i < 8; ++i) map.insertPointCloud({{4.0, 0.0, 0.0}}, origin);
  CHECK(map.state({2.0, 0, 0}) == VoxelState::Free);
  CHECK(map.isFree({2.0, 0, 0}));
  CHECK_FALSE(map.isFree({4.0, 0, 0}));
  CHECK(map.occupiedVoxelCount() == 1);
}

TEST_CASE("VolumetricMap: ranges, strides, float depth and pessimistic unknown space") {
  VolumetricMapConfig c;
  c.max_range = 2.0;
  c.pixel_stride = 2;
  VolumetricMap map(c);
  const PinholeIntrinsics k = smallCamera();
  const auto pose = cameraPose(Eigen::Vector3d::Zero(), 0.0);
  const auto d16 = renderDepth({kWall}, k, pose);
  std::vector<float> metres(d16.begin(), d16.end());
  for (auto& m : metres) m = m / 1000.0f;
  metres[0] = std::numeric_limits<float>::quiet_NaN();
  const InsertStats st =
      map.insertDepth(DepthImageView::fromFloat(metres.data(), k.width, k.height), k, pose);
  CHECK(st.pixels_visited == 80 * 60);
  CHECK(st.invalid == 1);
  CHECK(st.beyond_range == st.used);  // the wall is beyond 2 m: only free space
  CHECK(st.hit_voxels == 0);
  CHECK(map.state({1.5, 0, 0}) == VoxelState::Free);
  CHECK(map.state({3.05, 0, 0}) == VoxelState::Unknown);

  VolumetricMapConfig pessimistic;
  pessimistic.unknown_is_free = false;
  VolumetricMap careful(pessimistic);
  careful.insertDepth(d16, 1000.0, k, pose);
  CHECK(careful.isFree({1.5, 0, 0}));       // inside the observed free frustum
  CHECK_FALSE(careful.isFree({-1, 0, 0}));  // behind the camera: unknown
  CHECK_FALSE(careful.isFree({5, 0, 0}));

  VolumetricMapConfig bounded;
  bounded.bounds = AxisAlignedBox{Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1)};
  VolumetricMap small(bounded);
  CHECK(small.isFree({0.5, 0, 0}));
  CHECK_FALSE(small.isFree({1.5, 0, 0}));
  CHECK(small.bounds().max.isApprox(Eigen::Vector3d(1, 1, 1)));
}

TEST_CASE("VolumetricMap: .bt round trip keeps the glass layer as occupied") {
  VolumetricMap map;
  const PinholeIntrinsics k = smallCamera();
  const auto pose = cameraPose(Eigen::Vector3d::Zero(), 0.0);
  map.insertDepth(renderDepth({kWall}, k, pose), 1000.0, k, pose);
  map.insertConfirmedGlass(pane(2.0, 0.5));
  const auto dir = std::filesystem::temp_directory_path() / "glassnav_test_volumetric_map";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "map.bt").string();
  map.save(path);
  const VolumetricMap loaded = VolumetricMap::load(path);
  CHECK(loaded.config().resolution == Approx(0.1));
  CHECK(loaded.state({2.0, 0, 0}) == VoxelState::Occupied);
  CHECK(loaded.state({3.05, 0, 0}) == VoxelState::Occupied);
  CHECK(loaded.state({1.0, 0, 0}) == VoxelState::Free);
  for (double x = 0.5; x < 3.5; x += 0.07) CHECK(loaded.isFree({x, 0.1, 0.0}) == map.isFree({x, 0.1, 0.0}));
  CHECK(loaded.glassVoxelCount() == 0);  // .bt has no separate layer
  std::filesystem::remove_all(dir);
  CHECK_THROWS_WITH(VolumetricMap::load((dir / "missing.bt").string()),
                    Catch::Contains("cannot read an OctoMap .bt file"));
}

TEST_CASE("VolumetricMap: invalid input and configuration name the problem") {
  VolumetricMap map;
  const PinholeIntrinsics k = smallCamera();
  std::vector<std::uint16_t> depth(10, 0);
  CHECK_THROWS_WITH(map.insertDepth(depth, 1000.0, k, Eigen::Isometry3d::Identity()),
                    Catch::Contains("depth vector has 10 values, the intrinsics need 160x120 = 19200"));
  depth.assign(160 * 120, 0);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  CHECK_THROWS_WITH(map.insertDepth(depth, 1000.0, k, bad), Catch::Contains("T_world_camera is not finite"));
  CHECK_THROWS_WITH(map.insertDepth(depth, 0.0, k, Eigen::Isometry3d::Identity()),
                    Catch::Contains("depth_scale must be finite and > 0 units/m (got 0)"));
  VolumetricMapConfig c;
  c.resolution = 0;
  CHECK_THROWS_WITH(VolumetricMap{c},
                    Catch::Contains("VolumetricMapConfig.resolution must be in [0.01, 10] m (got 0)"));
  c = VolumetricMapConfig{};
  c.min_range = 6;
  CHECK_THROWS_WITH(VolumetricMap{c}, Catch::Contains("VolumetricMapConfig.min_range"));
  GlassSurface empty;
  CHECK_THROWS_WITH(map.insertConfirmedGlass(empty), Catch::Contains("neither a polygon nor a cloud"));
}

TEST_CASE("VolumetricMap: the replanner flies round a wall seen in depth frames") {
  VolumetricMapConfig c;
  c.bounds = AxisAlignedBox{Eigen::Vector3d(-1, -4, 0), Eigen::Vector3d(7, 4, 3)};
  VolumetricMap map(c);
  const Box wall{{3.0, -1.5, 0.0}, {3.2, 1.5, 3.0}};
  const PinholeIntrinsics k = smallCamera();
  for (double yaw : {-0.6, 0.0, 0.6}) {
    const auto pose = cameraPose(Eigen::Vector3d(0, 0, 1.5), yaw);
    map.insertDepth(renderDepth({wall}, k, pose), 1000.0, k, pose);
  }
  PlanningConfig pc;
  pc.search.resolution = 0.2;
  Replanner planner(map, pc);
  VehicleState start;
  start.position = {0, 0, 1.5};
  const auto r = planner.plan(start, {6, 0, 1.5});
  REQUIRE(r.ok());
  for (double t = 0; t <= r.trajectory.duration(); t += 0.02) REQUIRE(map.isFree(r.trajectory.position(t)));
  // Round the wall's end: it passes beyond |y| = 1.5.
  double widest = 0;
  for (double t = 0; t <= r.trajectory.duration(); t += 0.05)
    widest = std::max(widest, std::abs(r.trajectory.position(t).y()));
  CHECK(widest > 1.5);
}

TEST_CASE("FlatHashSet and FlatKeySet agree with std::set over a seeded sweep of inserts and erases") {
  std::mt19937_64 rng(31);
  std::uniform_int_distribution<std::uint64_t> key(0, 5000);  // small range: many collisions and re-inserts
  FlatHashSet set;
  std::set<std::uint64_t> reference;
  for (int i = 0; i < 60000; ++i) {
    const std::uint64_t k = key(rng) * 0x10001;
    if (rng() % 3 == 0) {
      CHECK(set.erase(k) == (reference.erase(k) == 1));
    } else {
      CHECK(set.insert(k) == reference.insert(k).second);
    }
    if (i % 997 == 0) {
      REQUIRE(set.size() == reference.size());
      for (std::uint64_t q = 0; q <= 5000; q += 7)
        REQUIRE(set.contains(q * 0x10001) == (reference.count(q * 0x10001) == 1));
    }
  }
  size_t seen = 0;
  set.forEach([&](std::uint64_t k) {
    ++seen;
    CHECK(reference.count(k) == 1);
  });
  CHECK(seen == reference.size());

  FlatKeySet frame;
  for (int round = 0; round < 3; ++round) {
    std::set<std::uint64_t> inserted;
    for (int i = 0; i < 3000; ++i) {
      const std::uint64_t k = key(rng);
      CHECK(frame.insert(k) == inserted.insert(k).second);
    }
    CHECK(frame.size() == inserted.size());
    for (std::uint64_t q = 0; q <= 5000; ++q) REQUIRE(frame.contains(q) == (inserted.count(q) == 1));
    frame.clear();
    CHECK(frame.size() == 0);
    CHECK_FALSE(frame.contains(*inserted.begin()));
  }
}

TEST_CASE("InflationCache: counts release exactly, dense mirror agrees with the bricks") {
  InflationCache sparse(0.1, 0.25), dense(0.1, 0.25);
  dense.enableDense(octomap::OcTreeKey(32700, 32700, 32700), octomap::OcTreeKey(32800, 32800, 32800),
                    1u << 24, 0);
  const octomap::OcTreeKey a(32750, 32750, 32750), b(32752, 32750, 32751);
  for (auto* c : {&sparse, &dense}) {
    c->add(a);
    c->add(b);
    c->remove(a);
  }
  for (int dx = -5; dx <= 5; ++dx)
    for (int dz = -4; dz <= 4; ++dz) {
      const octomap::OcTreeKey q(static_cast<octomap::key_type>(32751 + dx), 32750,
                                 static_cast<octomap::key_type>(32751 + dz));
      const int ox = q[0] - b[0], oz = q[2] - b[2];
      const bool expect = (ox * ox + oz * oz) <= 3.0 * 3.0 + 1e-9;  // radius/res + 1/2 = 3 voxels
      CHECK(sparse.blocked(q) == expect);
      CHECK(dense.blocked(q) == expect);
    }
}

TEST_CASE("InflationCache: dense counts, the dense mirror and bricks agree, also across the dense border") {
  // Random adds and removes of keys inside, outside and straddling a small dense region: every variant
  // must block the same voxels as the brick-only cache.
  const octomap::OcTreeKey lo(32740, 32740, 32740), hi(32760, 32756, 32750);
  InflationCache bricks(0.1, 0.25), mirror(0.1, 0.25), counts(0.1, 0.25);
  mirror.enableDense(lo, hi, 1u << 24, 0);
  counts.enableDense(lo, hi, 1u << 24, 1u << 24);
  std::mt19937_64 rng(41);
  std::uniform_int_distribution<int> coord(32734, 32766);
  std::vector<octomap::OcTreeKey> added;
  for (int i = 0; i < 4000; ++i) {
    if (!added.empty() && rng() % 3 == 0) {
      const size_t j = rng() % added.size();
      for (auto* c : {&bricks, &mirror, &counts}) c->remove(added[j]);
      added.erase(added.begin() + static_cast<long>(j));
    } else {
      const octomap::OcTreeKey k(static_cast<octomap::key_type>(coord(rng)),
                                 static_cast<octomap::key_type>(coord(rng)),
                                 static_cast<octomap::key_type>(coord(rng)));
      for (auto* c : {&bricks, &mirror, &counts}) c->add(k);
      added.push_back(k);
    }
  }
  long blocked = 0, compared = 0;
  for (int x = 32730; x <= 32770; ++x)
    for (int y = 32730; y <= 32770; ++y)
      for (int z = 32730; z <= 32770; ++z) {
        const octomap::OcTreeKey q(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                   static_cast<octomap::key_type>(z));
        const bool expect = bricks.blocked(q);
        if (mirror.blocked(q) != expect || counts.blocked(q) != expect)
          FAIL_CHECK("voxel (" << x << ", " << y << ", " << z << "): bricks " << expect << ", mirror "
                               << mirror.blocked(q) << ", counts " << counts.blocked(q));
        blocked += expect;
        ++compared;
      }
  CHECK(blocked > compared / 10);      // the test means something: many voxels blocked,
  CHECK(blocked < compared * 9 / 10);  // many not
}

TEST_CASE("VolumetricMap: a confirmed pane seen in part is extended in its plane up to its frame") {
  // A 3 × 2 m pane in the plane x = 5 (y ∈ [-1.5, 1.5], z ∈ [-1, 1]) with a frame on three sides; the
  // +y side has no frame (open space). The touch saw only y ∈ [-0.5, 0.5].
  VolumetricMapConfig c;
  c.unknown_is_free = true;
  VolumetricMap map(c);
  std::vector<Eigen::Vector3d> frame;
  for (double z = -1.05; z <= 1.05; z += 0.02) frame.emplace_back(5.0, -1.55, z);  // -y bar
  for (double y = -1.55; y <= 1.5; y += 0.02) {
    frame.emplace_back(5.0, y, -1.05);  // bottom
    frame.emplace_back(5.0, y, 1.05);   // top
  }
  map.insertPointCloud(frame, {3.0, 0.0, 0.0});  // seen from 2 m, within the insertion range
  REQUIRE(map.occupiedVoxelCount() > 0);
  GlassSurface seen = pane(5.0, 0.5);
  map.insertConfirmedGlass(seen);
  CHECK(map.isGlass({5.0, 0.0, 0.0}));
  CHECK_FALSE(map.isGlass({5.0, -1.2, 0.3}));
  CHECK(map.extendGlassToFrame(seen, 0.0) == 0);
  CHECK(map.extendGlassToFrame(seen, 0.6) > 0);  // up to the top and bottom bars (0.55 m away)
  CHECK(map.isGlass({5.0, 0.0, 0.8}));
  CHECK(map.isGlass({5.0, 0.0, -0.8}));
  CHECK_FALSE(map.isGlass({5.0, -1.2, 0.0}));  // the -y bar is 1.05 m away: out of reach
  CHECK(map.extendGlassToFrame(seen, 1.2) > 0);
  CHECK(map.isGlass({5.0, -1.2, 0.0}));
  CHECK_FALSE(map.isGlass({5.0, -1.8, 0.0}));     // never past the frame
  CHECK_FALSE(map.isGlass({5.0, 1.0, 0.0}));      // no frame on +y: no glass there
  CHECK(map.extendGlassToFrame(seen, 1.2) == 0);  // idempotent
  CHECK_THROWS_WITH(map.extendGlassToFrame(seen, -1.0), Catch::Contains("reach"));
}

TEST_CASE("VolumetricMap: a pane's outline reaching into its frame post does not bridge the opening beside it") {
  // A pane in the plane x = 5 whose detected outline ends at y = 0.53, inside the voxel of its +y frame
  // post (y = 0.55, seen by depth); beyond the post an opening up to a wall at y = 1.55 (l-corner soak
  // seed 5106). The post's voxel is in the glass layer too: the march must stop there, not at the wall.
  VolumetricMapConfig c;
  c.unknown_is_free = true;
  VolumetricMap map(c);
  std::vector<Eigen::Vector3d> solid;
  for (double z = -1.05; z <= 1.05; z += 0.02) {
    solid.emplace_back(5.0, 0.55, z);  // the post
    solid.emplace_back(5.0, 1.55, z);  // the wall across the opening
  }
  map.insertPointCloud(solid, {3.0, 0.0, 0.0});
  GlassSurface seen = pane(5.0, 0.5);
  seen.polygon = counterClockwise(seen.frame.to2d(std::vector<Eigen::Vector3d>{
      {5.0, -0.5, -0.5}, {5.0, 0.53, -0.5}, {5.0, 0.53, 0.5}, {5.0, -0.5, 0.5}}));
  map.insertConfirmedGlass(seen);
  REQUIRE(map.isGlass({5.0, 0.55, 0.0}));  // the post's voxel holds the outline's edge
  double reach_y = -1e9;
  for (const Eigen::Vector2d& q : map.framedPolygon(seen, 1.2))
    reach_y = std::max(reach_y, seen.frame.to3d(q).y());
  CHECK(reach_y > 0.54);  // into the post
  CHECK(reach_y < 0.65);  // and no further: not across the opening to the wall
  map.extendGlassToFrame(seen, 1.2);
  CHECK_FALSE(map.isGlass({5.0, 1.0, 0.0}));
  CHECK_FALSE(map.isGlass({5.0, 1.4, 0.3}));
}

TEST_CASE("VolumetricMap: revision grows with every change of occupancy, and only then") {
  VolumetricMap map;
  const PinholeIntrinsics k = smallCamera();
  const auto pose = cameraPose(Eigen::Vector3d::Zero(), 0.0);
  CHECK(map.revision() == 0);
  const std::vector<std::uint16_t> depth = renderDepth({kWall}, k, pose);
  const InsertStats first = map.insertDepth(depth, 1000.0, k, pose);
  REQUIRE(first.changed_voxels > 0);
  const long r1 = map.revision();
  CHECK(r1 > 0);
  // The same frame again: the revision moves exactly when voxels flipped.
  const InsertStats again = map.insertDepth(depth, 1000.0, k, pose);
  CHECK((map.revision() == r1) == (again.changed_voxels == 0));
  const long r1b = map.revision();
  // A frame seeing nothing (no valid depth) changes nothing.
  map.insertDepth(std::vector<std::uint16_t>(depth.size(), 0), 1000.0, k, pose);
  CHECK(map.revision() == r1b);
  // Glass points: new voxels count, known ones do not.
  CHECK(map.insertGlassPoints({{1.0, 0.0, 0.0}}) == 1);
  const long r2 = map.revision();
  CHECK(r2 > r1b);
  CHECK(map.insertGlassPoints({{1.0, 0.0, 0.0}}) == 0);
  CHECK(map.revision() == r2);
  CHECK(map.insertConfirmedGlass(pane(1.5, 0.3)) > 0);
  CHECK(map.revision() > r2);
}

TEST_CASE("VolumetricMap: a 16-bit view must carry its depth scale") {
  VolumetricMap map;
  const PinholeIntrinsics k = smallCamera();
  const auto pose = cameraPose(Eigen::Vector3d::Zero(), 0.0);
  const std::vector<std::uint16_t> depth = renderDepth({kWall}, k, pose);
  DepthImageView v;
  v.data16 = depth.data();
  v.width = k.width;
  v.height = k.height;  // no depth_scale given
  CHECK_THROWS_WITH(map.insertDepth(v, k, pose), Catch::Contains("depth_scale") && Catch::Contains("got 0"));
  v.depth_scale = 1000.0;
  CHECK(map.insertDepth(v, k, pose).hit_voxels > 0);
}

TEST_CASE("VolumetricMap: a clear limit bounds the space each reading clears, and marks nothing beyond it") {
  const PinholeIntrinsics k = smallCamera();
  const auto pose = cameraPose(Eigen::Vector3d::Zero(), 0.0);  // optical z = world x; image left = world +y
  const auto depth = renderDepth({kWall}, k, pose);
  // The left half of the image looks through glass 1.5 m ahead; one column has a bound below min_range;
  // NaN and +inf bound nothing.
  std::vector<float> limit(static_cast<size_t>(k.width * k.height), std::numeric_limits<float>::infinity());
  long expected = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      float& l = limit[static_cast<size_t>(v * k.width + u)];
      if (u < k.width / 2) l = 1.5f, ++expected;
      if (u == k.width / 2) l = std::numeric_limits<float>::quiet_NaN();
      if (u == 0) l = 0.05f;
    }
  VolumetricMap map;
  DepthImageView view = DepthImageView::fromU16(depth.data(), k.width, k.height, 1000.0);
  view.clear_limit = limit.data();
  const InsertStats st = map.insertDepth(view, k, pose);
  CHECK(st.bounded == expected);
  CHECK(st.used + st.invalid + st.too_close + st.skipped_outside == st.pixels_visited);
  // Left (world +y): free up to the glass, unknown behind it, the wall behind it not marked.
  CHECK(map.state({1.0, 0.4, 0.0}) == VoxelState::Free);
  CHECK(map.state({2.3, 0.8, 0.0}) == VoxelState::Unknown);
  CHECK(map.state({3.05, 1.0, 0.0}) == VoxelState::Unknown);
  // Right: the plain frame.
  CHECK(map.state({2.3, -0.8, 0.0}) == VoxelState::Free);
  CHECK(map.state({3.05, -1.0, 0.0}) == VoxelState::Occupied);

  // Without a limit the same frame clears the left half too: the bound, not the frame, made it unknown.
  VolumetricMap plain;
  plain.insertDepth(depth, 1000.0, k, pose);
  CHECK(plain.state({2.3, 0.8, 0.0}) == VoxelState::Free);
  CHECK(plain.state({3.05, 1.0, 0.0}) == VoxelState::Occupied);

  // A later unbounded look clears what the bounded one left.
  map.insertDepth(depth, 1000.0, k, pose);
  CHECK(map.state({2.3, 0.8, 0.0}) == VoxelState::Free);
}

TEST_CASE("VolumetricMap: the change journal reports changes in a box and nowhere else") {
  VolumetricMap map;
  const Eigen::Vector3d origin(0, 0, 0);
  const Eigen::AlignedBox3d near_wall(Eigen::Vector3d(1.8, -0.3, -0.3), Eigen::Vector3d(2.2, 0.3, 0.3));
  const Eigen::AlignedBox3d elsewhere(Eigen::Vector3d(-3, 2, -1), Eigen::Vector3d(-2, 3, 1));
  const long s0 = map.changeStamp();
  CHECK_FALSE(map.changedSince(s0, near_wall));
  map.insertPointCloud({{2.0, 0.0, 0.0}}, origin);  // the voxel turns occupied
  CHECK(map.changedSince(s0, near_wall));
  CHECK_FALSE(map.changedSince(s0, elsewhere));
  const long s1 = map.changeStamp();
  CHECK(s1 > s0);
  // Seen free again until it is released: recorded; seen occupied again while occupied: not.
  map.insertPointCloud({{2.0, 0.0, 0.0}}, origin);
  CHECK_FALSE(map.changedSince(s1, near_wall));
  for (int i = 0; i < 8; ++i) map.insertPointCloud({{4.0, 0.0, 0.0}}, origin);
  CHECK(map.changedSince(s1, near_wall));
  CHECK_FALSE(map.changedSince(s1, elsewhere));
  // Glass added is a change; a stamp from the future, or before the journal's start, is "changed".
  const long s2 = map.changeStamp();
  map.insertGlassPoints({{-2.5, 2.5, 0.0}});
  CHECK(map.changedSince(s2, elsewhere));
  CHECK_FALSE(map.changedSince(s2, near_wall));
  CHECK(map.changedSince(map.changeStamp() + 1, elsewhere));
  CHECK(map.changedSince(-1, elsewhere));
  CHECK_FALSE(map.changedSince(map.changeStamp(), near_wall));
}

TEST_CASE("VolumetricMap: the change journal stays bounded and answers changed for stamps it dropped") {
  VolumetricMap map;
  const Eigen::Vector3d origin(0, 0, 0);
  const long s0 = map.changeStamp();
  const Eigen::AlignedBox3d far(Eigen::Vector3d(-30, -30, -30), Eigen::Vector3d(-29, -29, -29));
  // Growing shells round the sensor: every shell's voxels turn occupied, and the next shell's rays
  // clear them again.
  std::vector<Eigen::Vector3d> directions;
  for (int i = 0; i < 200; ++i)
    for (int j = 1; j < 100; ++j) {
      const double az = 2 * M_PI * i / 200, el = M_PI * j / 100;
      directions.emplace_back(std::sin(el) * std::cos(az), std::sin(el) * std::sin(az), std::cos(el));
    }
  for (double r = 1.0;
       map.changeStamp() - s0 < static_cast<long>(VolumetricMap::Impl::kJournalCapacity) + 1000; r += 0.1) {
    REQUIRE(r < 4.9);
    std::vector<Eigen::Vector3d> shell;
    for (const auto& d : directions) shell.push_back(r * d);
    map.insertPointCloud(shell, origin);
  }
  CHECK(map.changedSince(s0, far));  // dropped: cannot tell
  const long s1 = map.changeStamp();
  map.insertGlassPoints({{0.35, 0.35, 0.35}});
  CHECK(map.changeStamp() > s1);
  CHECK_FALSE(map.changedSince(s1, far));
}

namespace {

// The share of voxel [c − res/2, c + res/2]³ inside box `b`.
double shareInside(const Eigen::Vector3d& c, double res, const Box& b) {
  double share = 1.0;
  for (int a = 0; a < 3; ++a)
    share *= std::max(0.0, std::min(c[a] + res / 2, b.max[a]) - std::max(c[a] - res / 2, b.min[a])) / res;
  return share;
}

// Voxels at least half inside a solid box that the map holds free, after a head-on frame of a duct whose
// face is 1.3 cm into a voxel layer, then frames that look along that face from beside it, from seeded
// poses up to 2.3 cm in front of it: readings run through the layer's outer 1.3 cm on their way to the far
// wall. (Since rays end at the mean of their readings, not at far voxels' centres, a camera 6 cm off the
// face no longer carves it even with OctoMap's rule, so the poses moved closer, stop 45.)
long grazedSolidVoxelsFreed(bool conservative, std::uint64_t seed) {
  const Box duct{{3.013, -0.6, 0.513}, {3.6, 0.6, 0.887}};
  const Box far_wall{{-2, 6.0, -4}, {9, 6.2, 4}};
  const Box back_wall{{-2, -6.2, -4}, {9, -6.0, 4}};
  const std::vector<Box> scene{duct, far_wall, back_wall, kWall};
  VolumetricMapConfig c;
  c.max_range = 12.0;
  c.conservative_clearing = conservative;
  VolumetricMap map(c);
  const PinholeIntrinsics k = smallCamera();
  const Eigen::Isometry3d head_on = cameraPose({0.5, 0.0, 0.7}, 0.0);
  map.insertDepth(renderDepth(scene, k, head_on), 1000.0, k, head_on);
  std::vector<Eigen::Vector3d> solid;  // at least half inside the duct and occupied after the head-on frames
  for (double vx = 3.05; vx < 3.6; vx += 0.1)
    for (double vy = -0.55; vy < 0.6; vy += 0.1)
      for (double vz = 0.55; vz < 0.9; vz += 0.1) {
        const Eigen::Vector3d v(vx, vy, vz);
        if (shareInside(v, c.resolution, duct) >= 0.5 && map.state(v) == VoxelState::Occupied) solid.push_back(v);
      }
  REQUIRE(solid.size() >= 20);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(2.99, 3.012), y(-3.5, -1.5), z(0.55, 0.85), yaw(-0.08, 0.08);
  for (int i = 0; i < 16; ++i) {
    const Eigen::Isometry3d grazing = cameraPose({x(rng), y(rng), z(rng)}, M_PI / 2 + yaw(rng));
    map.insertDepth(renderDepth(scene, k, grazing), 1000.0, k, grazing);
  }
  long freed = 0;
  for (const Eigen::Vector3d& v : solid) freed += map.state(v) == VoxelState::Free;
  return freed;
}

}  // namespace

TEST_CASE("VolumetricMap: a solid surface seen edge-on keeps the voxels it fills in part occupied") {
  long control = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    CAPTURE(seed);
    CHECK(grazedSolidVoxelsFreed(true, seed) == 0);
    control += grazedSolidVoxelsFreed(false, seed);
  }
  // OctoMap's rule carves the duct's face layer away from the side: what the rule above prevents.
  INFO("control " << control);
  CHECK(control > 0);
}

TEST_CASE("VolumetricMap: nearestOccupied is the distance to the nearest occupied voxel centre within a radius") {
  VolumetricMap map;
  // One point: its voxel (centre (1.05, 0.45, 1.55)) is occupied, every other voxel unknown.
  map.insertPointCloud({Eigen::Vector3d(1.02, 0.42, 1.52)}, Eigen::Vector3d(-1.0, 0.0, 1.5));
  const Eigen::Vector3d centre(1.05, 0.45, 1.55);
  REQUIRE(map.state(centre) == VoxelState::Occupied);
  CHECK(map.nearestOccupied(centre, 0.01) == Approx(0.0).margin(1e-6));
  const Eigen::Vector3d p(1.05, 0.35, 1.5);
  CHECK(map.nearestOccupied(p, 0.2) == Approx(std::hypot(0.1, 0.05)).margin(1e-6));
  CHECK(std::isinf(map.nearestOccupied(p, 0.1)));  // 0.112 m away: outside the radius
  CHECK(std::isinf(map.nearestOccupied(Eigen::Vector3d(2.0, 0.0, 1.5), 0.5)));
  CHECK(std::isinf(map.nearestOccupied(Eigen::Vector3d(std::nan(""), 0.0, 1.5), 0.5)));
  // The glass layer counts as occupied.
  map.insertGlassPoints({Eigen::Vector3d(1.02, 0.22, 1.52)});
  CHECK(map.nearestOccupied(p, 0.2) == Approx(std::hypot(0.1, 0.05)).margin(1e-6));  // (1.05, 0.25, 1.55)
  CHECK(map.nearestOccupied(Eigen::Vector3d(1.05, 0.25, 1.55), 0.05) == Approx(0.0).margin(1e-6));
}
