#include "glassnav/planning/safety_check.hpp"

#include "planning_helpers.hpp"

#include <catch2/catch.hpp>

using namespace glassnav;
using glassnav::test::verticalPane;

namespace {

// Straight constant-velocity flight from `a` for `t` seconds at `v`.
MinSnapTrajectory line(const Eigen::Vector3d& a, const Eigen::Vector3d& v, double t) {
  return MinSnapTrajectory::constantVelocity(a, v, t);
}

}  // namespace

TEST_CASE("Safety check: finds a pane crossing with id, time and point") {
  const std::vector<GlassSurface> panes{verticalPane(7, 5.0, -1.0, 1.0, 0.0, 2.0)};
  const auto traj = line({0, 0.3, 1.2}, {1, 0, 0}, 10);
  const auto c = findFirstGlassCrossing(traj, panes);
  REQUIRE(c);
  CHECK(c->surface_id == 7);
  CHECK(c->surface_index == 0);
  CHECK(c->time == Approx(5.0).margin(1e-6));
  CHECK((c->point - Eigen::Vector3d(5, 0.3, 1.2)).norm() < 1e-6);
}

TEST_CASE("Safety check: ignores a pass beside the pane, counts a pass within the vehicle radius") {
  const std::vector<GlassSurface> panes{verticalPane(1, 5.0, -1.0, 1.0, 0.0, 2.0)};
  PlanningConfig config;  // vehicle radius 0.25 m
  CHECK_FALSE(findFirstGlassCrossing(line({0, 1.3, 1.0}, {1, 0, 0}, 10), panes, config));
  CHECK_FALSE(findFirstGlassCrossing(line({0, 0.0, 2.4}, {1, 0, 0}, 10), panes, config));
  CHECK(findFirstGlassCrossing(line({0, 1.2, 1.0}, {1, 0, 0}, 10), panes, config));
  config.vehicle_radius = 0.1;
  CHECK_FALSE(findFirstGlassCrossing(line({0, 1.2, 1.0}, {1, 0, 0}, 10), panes, config));
  // Flying parallel to the pane never crosses it.
  CHECK_FALSE(findFirstGlassCrossing(line({4.5, -3, 1.0}, {0, 1, 0}, 6), panes));
  // Stopping short of it is safe too.
  CHECK_FALSE(findFirstGlassCrossing(line({0, 0, 1.0}, {1, 0, 0}, 4.9), panes));
}

TEST_CASE("Safety check: only potential and unresolved surfaces block, the first crossing wins") {
  const auto traj = line({0, 0, 1.0}, {1, 0, 0}, 10);
  std::vector<GlassSurface> panes{verticalPane(1, 7.0, -1, 1, 0, 2), verticalPane(2, 3.0, -1, 1, 0, 2)};
  auto c = findFirstGlassCrossing(traj, panes);
  REQUIRE(c);
  CHECK(c->surface_id == 2);
  CHECK(c->time == Approx(3.0).margin(1e-6));
  panes[1].state = SurfaceState::Invalidated;
  c = findFirstGlassCrossing(traj, panes);
  REQUIRE(c);
  CHECK(c->surface_id == 1);
  panes[0].state = SurfaceState::Confirmed;
  CHECK_FALSE(findFirstGlassCrossing(traj, panes));
  panes[0].state = SurfaceState::Unresolved;
  CHECK(findFirstGlassCrossing(traj, panes));
  // Starting the check after the crossing finds nothing.
  CHECK_FALSE(findFirstGlassCrossing(traj, panes, {}, 7.5));
  CHECK(blocksTrajectory(SurfaceState::Potential));
  CHECK_FALSE(blocksTrajectory(SurfaceState::Invalidated));
}

TEST_CASE("Safety check: a curved min-snap trajectory crossing a slanted pane") {
  GlassSurface pane = verticalPane(3, 0, -1, 1, 0, 2);
  // Rotate the pane by 30 degrees about z around its centroid and move it to x = 4.
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pane.normal = rot * pane.normal;
  pane.centroid = Eigen::Vector3d(4, 0, 1);
  pane.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(pane.centroid, pane.normal), pane.centroid);
  const auto traj = MinSnapTrajectory::solve({{0, -0.5, 1}, {3, 0.5, 1.2}, {8, 0, 1}}, {3, 3});
  const auto c = findFirstGlassCrossing(traj, {pane});
  REQUIRE(c);
  CHECK(std::abs(pane.plane().signedDistance(traj.position(c->time))) < 1e-6);
  CHECK(std::abs(pane.plane().signedDistance(c->point)) < 1e-9);
}
