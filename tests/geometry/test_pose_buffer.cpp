#include "glassnav/error.hpp"
#include "glassnav/geometry/pose_buffer.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace glassnav;

namespace {

Eigen::Isometry3d pose(double x, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, 2.0 * x, 1.0);
  return T;
}

double yawOf(const Eigen::Isometry3d& T) {
  return std::atan2(T.linear()(1, 0), T.linear()(0, 0));
}

}  // namespace

TEST_CASE("PoseBuffer: exact at stored times, linear and slerp in between") {
  PoseBuffer b;
  b.add(0.00, pose(0.0, 0.0));
  b.add(0.05, pose(1.0, 1.0));
  b.add(0.10, pose(3.0, -0.5));
  REQUIRE(b.size() == 3);
  CHECK(b.at(0.05)->isApprox(pose(1.0, 1.0)));
  const auto mid = b.at(0.025);
  REQUIRE(mid);
  CHECK(mid->translation().isApprox(Eigen::Vector3d(0.5, 1.0, 1.0)));
  CHECK(yawOf(*mid) == Approx(0.5));  // slerp about one axis: the angle halves
  const auto q = b.at(0.0875);        // 3/4 of the way from 0.05 to 0.10
  CHECK(q->translation().x() == Approx(2.5));
  CHECK(yawOf(*q) == Approx(1.0 - 0.75 * 1.5));
  // Rotations stay rotations.
  CHECK((mid->linear().transpose() * mid->linear()).isIdentity(1e-12));
}

TEST_CASE("PoseBuffer: nothing outside its span or across a gap") {
  PoseBufferConfig c;
  c.max_gap = 0.1;
  PoseBuffer b(c);
  CHECK_FALSE(b.at(0.0));
  b.add(1.0, pose(0, 0));
  b.add(1.05, pose(1, 0));
  b.add(1.5, pose(2, 0));  // a 0.45 s gap
  CHECK_FALSE(b.at(0.99));
  CHECK_FALSE(b.at(1.51));
  CHECK(b.at(1.02));
  CHECK_FALSE(b.at(1.2));
  CHECK(b.at(1.5));
  CHECK_FALSE(b.at(std::nan("")));
}

TEST_CASE("PoseBuffer: bounded memory drops the oldest; repeated and bad input") {
  PoseBufferConfig c;
  c.capacity = 4;
  PoseBuffer b(c);
  for (int i = 0; i < 10; ++i) b.add(0.01 * i, pose(i, 0));
  CHECK(b.size() == 4);
  CHECK(*b.oldest() == Approx(0.06));
  CHECK(*b.newest() == Approx(0.09));
  CHECK_FALSE(b.at(0.05));
  b.add(0.09, pose(42, 0));  // the same time replaces the newest
  CHECK(b.size() == 4);
  CHECK(b.at(0.09)->translation().x() == Approx(42));
  CHECK_THROWS_WITH(b.add(0.05, pose(0, 0)), Catch::Contains("older than the newest"));
  CHECK_THROWS_AS(b.add(std::nan(""), pose(0, 0)), Error);
  Eigen::Isometry3d bad = pose(0, 0);
  bad.translation().x() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(b.add(1.0, bad), Error);
  c.capacity = 1;
  CHECK_THROWS_WITH(PoseBuffer(c), Catch::Contains("capacity"));
  b.clear();
  CHECK(b.empty());
  CHECK_FALSE(b.oldest());
}
