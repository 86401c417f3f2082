#include "glassnav/geometry/plane.hpp"

#include "glassnav/error.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace glassnav;

TEST_CASE("Plane: signed distance and projection") {
  const Plane p = Plane::fromPointNormal({0, 0, 2}, {0, 0, 3});
  CHECK(p.normal.isApprox(Eigen::Vector3d::UnitZ()));
  CHECK(p.offset == Approx(-2.0));
  CHECK(p.signedDistance({5, -1, 3}) == Approx(1.0));
  CHECK(p.signedDistance({5, -1, 0}) == Approx(-2.0));
  CHECK(p.project({5, -1, 7}).isApprox(Eigen::Vector3d(5, -1, 2)));
  CHECK(p.flipped().signedDistance({0, 0, 3}) == Approx(-1.0));
}

TEST_CASE("Plane: zero normal is invalid input") {
  CHECK_THROWS_WITH(Plane::fromPointNormal({0, 0, 0}, {0, 0, 0}),
                    Catch::Contains("normal must be finite and non-zero"));
}

TEST_CASE("unsignedAngle ignores the sign of normals") {
  CHECK(unsignedAngle({1, 0, 0}, {-1, 0, 0}) == Approx(0.0).margin(1e-12));
  CHECK(unsignedAngle({1, 0, 0}, {0, 1, 0}) == Approx(M_PI / 2));
  CHECK(unsignedAngle({1, 0, 0}, {1, 1, 0}) == Approx(M_PI / 4));
}

TEST_CASE("PlaneFrame: round trip, orthonormal, right-handed, over random planes") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d n(g(rng), g(rng), g(rng));
    const Eigen::Vector3d o(g(rng), g(rng), g(rng));
    const PlaneFrame f = PlaneFrame::fromPlane(Plane::fromPointNormal(o, n), o + n);
    CHECK(f.u.norm() == Approx(1.0));
    CHECK(f.v.norm() == Approx(1.0));
    CHECK(std::abs(f.u.dot(f.v)) < 1e-12);
    CHECK(f.u.cross(f.v).isApprox(f.normal));
    CHECK(f.plane().signedDistance(o) == Approx(0.0).margin(1e-9));
    const Eigen::Vector2d q(g(rng), g(rng));
    CHECK(f.to2d(f.to3d(q)).isApprox(q, 1e-9));
  }
}

TEST_CASE("PlaneFrame: horizontal u on a vertical plane, and a horizontal plane works") {
  const PlaneFrame wall = PlaneFrame::fromPlane(Plane::fromPointNormal({0, 0, 0}, {1, 0, 0}), {0, 0, 0});
  CHECK(std::abs(wall.u.z()) < 1e-12);
  const PlaneFrame floor = PlaneFrame::fromPlane(Plane::fromPointNormal({0, 0, 1}, {0, 0, 1}), {3, 4, 9});
  CHECK(floor.origin.isApprox(Eigen::Vector3d(3, 4, 1)));
  CHECK(floor.u.cross(floor.v).isApprox(Eigen::Vector3d::UnitZ()));
}
