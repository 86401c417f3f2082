// Depth integration is an optimised form of the plain OctoMap one (OcTree::computeRayKeys for every ray,
// a non-lazy updateNode for every voxel): the octree it builds must be the same, node for node and value
// for value, over frames that saturate voxels, prune space and clip rays at max_range.
#include "glassnav/map/volumetric_map.hpp"

#include <octomap/OcTree.h>
#include <catch2/catch.hpp>

#include <random>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "../../src/map/volumetric_internal.hpp"

using namespace glassnav;

namespace {

octomap::point3d toPoint(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}

// The integration as OctoMap's own calls write it, with VolumetricMap's discretised rays (one per voxel
// that readings end in, cast to the mean of their end points moved a thousandth toward the voxel's
// centre) and order.
void referenceInsert(octomap::OcTree& tree, const VolumetricMapConfig& c,
                     const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin) {
  const octomap::point3d o = toPoint(origin);
  std::vector<octomap::OcTreeKey> hits, ends, free_cells;
  std::unordered_set<std::uint64_t> hit_set, end_set, free_set;
  // End points per voxel, readings within range and clipped ones apart.
  std::unordered_map<std::uint64_t, std::pair<Eigen::Vector3d, int>> hit_sums, end_sums;
  for (const Eigen::Vector3d& p : points) {
    const double range = (p - origin).norm();
    if (range < c.min_range) continue;
    const Eigen::Vector3d q =
        range > c.max_range ? Eigen::Vector3d(origin + (p - origin) * (c.max_range / range)) : p;
    octomap::OcTreeKey k;
    if (!tree.coordToKeyChecked(
            octomap::point3d(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())),
            k))
      continue;
    if (range > c.max_range) {
      if (end_set.insert(packKey(k)).second) ends.push_back(k);
    } else if (hit_set.insert(packKey(k)).second) {
      hits.push_back(k);
    }
    auto& sums = range > c.max_range ? end_sums : hit_sums;
    auto& sum = sums.emplace(packKey(k), std::make_pair(Eigen::Vector3d::Zero().eval(), 0)).first->second;
    sum.first += q;
    ++sum.second;
  }
  octomap::KeyRay ray;
  const auto cast = [&](const octomap::OcTreeKey& k, const auto& sums) {
    const auto& sum = sums.at(packKey(k));
    const octomap::point3d centre = tree.keyToCoord(k);
    const Eigen::Vector3d mean = sum.first / static_cast<double>(sum.second);
    const Eigen::Vector3d to_centre = Eigen::Vector3d(centre.x(), centre.y(), centre.z()) - mean;
    octomap::point3d end = toPoint(mean + 1e-3 * to_centre);
    octomap::OcTreeKey end_key;
    if (!tree.coordToKeyChecked(end, end_key) || !(end_key == k)) end = centre;
    if (!tree.computeRayKeys(o, end, ray)) return;
    for (const auto& r : ray)
      if (free_set.insert(packKey(r)).second) free_cells.push_back(r);
  };
  for (const auto& h : hits) cast(h, hit_sums);
  for (const auto& e : ends) {
    cast(e, end_sums);
    if (free_set.insert(packKey(e)).second) free_cells.push_back(e);
  }
  for (const auto& f : free_cells)
    if (!hit_set.count(packKey(f))) tree.updateNode(f, false, false);
  for (const auto& h : hits) tree.updateNode(h, true, false);
}

std::string serialise(const octomap::OcTree& tree) {
  std::ostringstream os;
  tree.write(os);  // the .ot format: structure and every node's log-odds
  return os.str();
}

// A room with a wall, a pillar and free space beyond max_range, seen from `origin`: points on the
// surfaces a ray toward each of `n` random directions meets first, or far away when it meets none.
std::vector<Eigen::Vector3d> view(const Eigen::Vector3d& origin, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d(1.0, 0.8 * u(rng), 0.5 * u(rng));
    d.normalize();
    double t = 12.0;                                                // open: beyond max_range
    if (d.x() > 1e-6) t = std::min(t, (6.0 - origin.x()) / d.x());  // wall x = 6 m
    if (d.z() < -1e-6) t = std::min(t, -origin.z() / d.z());        // floor
    // Pillar x ∈ [3, 3.4], y ∈ [0.5, 0.9] (slab test).
    double t0 = 0.0, t1 = t;
    for (int a = 0; a < 2; ++a) {
      const double lo = a == 0 ? 3.0 : 0.5, hi = a == 0 ? 3.4 : 0.9;
      if (std::abs(d[a]) < 1e-12) {
        if (origin[a] < lo || origin[a] > hi) t1 = -1;
        continue;
      }
      double ta = (lo - origin[a]) / d[a], tb = (hi - origin[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    if (t0 <= t1 && t0 > 0) t = t0;
    points.push_back(origin + d * (t + noise(rng)));
  }
  return points;
}

}  // namespace

TEST_CASE("VolumetricMap: depth integration builds exactly the octree of OctoMap's per-ray updates") {
  VolumetricMapConfig c;
  // 5 m: rays clipped at max_range; 15 m: rays longer than the dense cube (LocalKeySet::kMaxRadius).
  c.max_range = GENERATE(5.0, 15.0);
  // Bounded: dense saturation flags over part of the scene (the rest in hash sets); unbounded: hash sets.
  if (GENERATE(false, true))
    c.bounds = AxisAlignedBox{Eigen::Vector3d(-1, -3, -0.5), Eigen::Vector3d(4, 3, 3)};
  VolumetricMap map(c);
  octomap::OcTree reference(c.resolution);
  reference.setProbHit(c.prob_hit);
  reference.setProbMiss(c.prob_miss);
  reference.setClampingThresMin(c.clamp_min);
  reference.setClampingThresMax(c.clamp_max);
  reference.setOccupancyThres(c.occupancy_threshold);

  std::mt19937_64 rng(2024);
  for (int frame = 0; frame < 40; ++frame) {
    // A slow pass along y with the same views repeated, so that voxels saturate and free space prunes.
    const Eigen::Vector3d origin(0.5 + 0.01 * frame, -1.0 + 0.05 * (frame / 2), 1.2 + 0.03 * (frame % 3));
    const auto points = view(origin, 4000, rng);
    map.insertPointCloud(points, origin);
    referenceInsert(reference, c, points, origin);
    INFO("max_range " << c.max_range << ", bounded " << c.bounds.bounded() << ", frame " << frame);
    REQUIRE(map.octree().size() == reference.size());
    REQUIRE(serialise(map.octree()) == serialise(reference));
  }
  // The test means something: the frames saturated voxels both ways, and the tree was pruned.
  std::size_t saturated_free = 0, saturated_occupied = 0;
  for (auto it = reference.begin_leafs(); it != reference.end_leafs(); ++it) {
    saturated_free += it->getLogOdds() <= reference.getClampingThresMinLog();
    saturated_occupied += it->getLogOdds() >= reference.getClampingThresMaxLog();
  }
  CHECK(saturated_free > 1000);
  CHECK(saturated_occupied > 100);
  CHECK(reference.getNumLeafNodes() < reference.calcNumNodes());
  octomap::OcTree unpruned(reference);
  unpruned.expand();
  CHECK(unpruned.getNumLeafNodes() > reference.getNumLeafNodes());
}

TEST_CASE("LocalKeySet: forEachFree visits each key passed and not hit once, inside and outside its cube") {
  std::mt19937_64 rng(7);
  LocalKeySet set;
  for (int round = 0; round < 4; ++round) {
    const octomap::OcTreeKey centre(32768 + 10 * round, 32768, 32768 - 5 * round);
    const int radius = round == 3 ? 40 : 6;  // 40: rows of two words (81 cells) padded to 128
    set.reset(centre, radius);
    std::unordered_set<std::uint64_t> passed, hits;
    std::uniform_int_distribution<int> off(-radius - 3, radius + 3);  // some keys fall outside the cube
    for (int i = 0; i < 5000; ++i) {
      const octomap::OcTreeKey k(static_cast<octomap::key_type>(centre[0] + off(rng)),
                                 static_cast<octomap::key_type>(centre[1] + off(rng)),
                                 static_cast<octomap::key_type>(centre[2] + off(rng)));
      const long index = set.index(k);
      if (index >= 0 && i % 2 == 0)
        set.setAt(index);  // the ray walk's path
      else
        set.insert(k);
      passed.insert(packKey(k));
      if (i % 7 == 0) {
        set.markHit(packKey(k));
        hits.insert(packKey(k));
      }
    }
    std::unordered_set<std::uint64_t> expected;
    for (std::uint64_t k : passed)
      if (!hits.count(k)) expected.insert(k);
    std::vector<std::uint64_t> visited;
    set.forEachFree([&](std::uint64_t k) { visited.push_back(k); });
    CHECK(visited.size() == expected.size());
    CHECK(std::unordered_set<std::uint64_t>(visited.begin(), visited.end()) == expected);
  }
}

// A pane that depth cannot see, met at a grazing angle where it joins its frame: the readings end on the
// near side of its plane, and so must every ray the map casts for them. A voxel wholly behind the plane
// was never in view; cleared, it lets the committed-safe rule verify a stop through the pane (held-out
// enclosure seeds 5063 and 5159, before rays ended at the mean of their readings).
TEST_CASE("VolumetricMap: rays seen along an unseen plane clear no voxel wholly behind it") {
  const double theta = GENERATE(0.31, 0.52, 0.87);  // the plane's heading off the grid's x axis [rad]
  const Eigen::Vector3d along(std::cos(theta), std::sin(theta), 0.0);
  const Eigen::Vector3d normal(-std::sin(theta), std::cos(theta), 0.0);  // toward "behind"
  const Eigen::Vector3d p0(0.53, 0.47, 1.2);                             // a point of the plane
  const Eigen::Vector3d origin = p0 - 0.12 * normal;                     // the camera, 12 cm in front
  std::mt19937_64 rng(static_cast<std::uint64_t>(theta * 1000));
  std::uniform_real_distribution<double> s(2.0, 4.5), depth(0.001, 0.15), z(-0.25, 0.25);
  std::vector<Eigen::Vector3d> points;  // the frame's face beside the pane, in front of the plane
  for (int i = 0; i < 6000; ++i)
    points.push_back(p0 + s(rng) * along - depth(rng) * normal + Eigen::Vector3d(0, 0, z(rng)));
  VolumetricMapConfig c;
  VolumetricMap map(c);
  map.insertPointCloud(points, origin);
  const double h = 0.5 * c.resolution;
  long behind = 0, straddling = 0, free_voxels = 0;
  const octomap::OcTree& tree = map.octree();
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const int n = static_cast<int>(std::lround(size / c.resolution));
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d centre =
              Eigen::Vector3d(it.getX(), it.getY(), it.getZ()) +
              (Eigen::Vector3d(a, b, k) - Eigen::Vector3d::Constant(0.5 * (n - 1))) * c.resolution;
          ++free_voxels;
          // The voxel's nearest corner to the camera's side of the plane.
          const double nearest = normal.dot(centre - p0) - h * (std::abs(normal.x()) + std::abs(normal.y()));
          const double farthest = normal.dot(centre - p0) + h * (std::abs(normal.x()) + std::abs(normal.y()));
          behind += nearest > 1e-9;
          straddling += nearest < 0 && farthest > 0;
        }
  }
  INFO("heading " << theta << " rad: " << free_voxels << " free voxels, " << straddling
                  << " across the plane");
  CHECK(free_voxels > 100);
  CHECK(straddling > 20);  // the rays run along the plane through the voxels it cuts
  CHECK(behind == 0);
}
