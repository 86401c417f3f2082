#include "temp_dir.hpp"
#include "glassnav/error.hpp"
#include "glassnav/io/truth.hpp"
#include "glassnav/io/tum_sequence.hpp"
#include "glassnav/sim/raycast.hpp"
#include "sim_scenes.hpp"

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include <random>

using namespace glassnav;

TEST_CASE("raycast: boxes, frames and panes along single rays") {
  const SceneRaycaster rc(test::paneScene(true));
  REQUIRE(rc.solids().size() == 1 + 4);  // the wall and 4 frame bars
  CHECK(rc.solids()[1].axis_aligned);    // bars of an axis-aligned pane take the slab path
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  auto hit = rc.castOpaque(o, Eigen::Vector3d::UnitX());
  CHECK(hit.kind == SurfaceKind::Box);
  CHECK(hit.t == Approx(3.0));
  CHECK(rc.hitNormal(hit, Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitX()));
  const auto pane = rc.castPane(o, Eigen::Vector3d::UnitX());
  REQUIRE(pane);
  CHECK(pane->t == Approx(2.0));
  CHECK(pane->pane == 0);
  hit = rc.castOpaque(o, Eigen::Vector3d(1.98, 0.52, 0).normalized());
  CHECK(hit.kind == SurfaceKind::Frame);
  CHECK(hit.t == Approx(Eigen::Vector3d(1.98, 0.52, 0).norm()));
  CHECK_FALSE(rc.castPane(o, Eigen::Vector3d(2, 0.52, 0)));
  CHECK_FALSE(rc.castOpaque(o, -Eigen::Vector3d::UnitX()).hit());
  CHECK_FALSE(rc.castOpaque(o, Eigen::Vector3d::UnitX(), 0, 2.5).hit());
  // A ray starting inside a box is blocked at once.
  hit = rc.castOpaque(Eigen::Vector3d(3.1, 0, 0), Eigen::Vector3d::UnitX(), 0.0);
  CHECK(hit.hit());
  CHECK(hit.t == 0.0);
  CHECK(hit.face == -1);
}

TEST_CASE("raycast: the camera agrees with single rays for tilted panes and frames") {
  Scene s = test::wallScene(4.0);
  ScenePane p;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * M_PI * k / 5;
    p.corners.push_back(Eigen::Vector3d(2.5, 0, 0) +
                        R * Eigen::Vector3d(0, 0.6 * std::cos(a), 0.6 * std::sin(a)));
  }
  p.frame = 0.1;
  s.panes.push_back(p);
  const RgbdCameraConfig c = test::noiseless();
  const RgbdCamera cam(s, c);
  CHECK_FALSE(cam.raycaster().solids()[1].axis_aligned);
  const auto T = test::lookingAlongX();
  const cv::Mat z = cam.renderTrueDepth(T);
  const RgbdFrame f = cam.render(T);
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> U(0, 639), V(0, 479);
  int frame_hits = 0, pane_hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const int u = U(rng), v = V(rng);
    const Eigen::Vector3d d = test::pixelRay(c, T, u, v);
    const auto hit = cam.raycaster().castOpaque(T.translation(), d);
    REQUIRE(hit.hit());
    CHECK(z.at<float>(v, u) == Approx(hit.t).margin(1e-5));
    frame_hits += hit.kind == SurfaceKind::Frame;
    const auto pane = cam.raycaster().castPane(T.translation(), d, 0.0, hit.t);
    CHECK(f.mask.at<std::uint16_t>(v, u) == (pane ? pane->pane + 1 : 0));
    pane_hits += pane.has_value();
  }
  CHECK(frame_hits > 20);
  CHECK(pane_hits > 100);
}

TEST_CASE("camera paths: look-at, line and orbit poses") {
  const auto T = lookAt(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 6, 3));
  CHECK(T.linear().determinant() == Approx(1.0));
  CHECK((T.linear().transpose() * T.linear()).isIdentity(1e-12));
  CHECK(T.linear().col(2).isApprox(Eigen::Vector3d(0.6, 0.8, 0)));
  CHECK(T.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ()));  // image down is world down
  CHECK_THROWS_WITH(lookAt(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2)),
                    "lookAt: view direction is vertical");
  const auto line = lineTrajectory({0, 0, 1}, {4, 0, 1}, 5, 10.0, 2.0);
  REQUIRE(line.size() == 5);
  CHECK(line[4].timestamp == Approx(2.4));
  CHECK(line[2].T_world_camera.translation().isApprox(Eigen::Vector3d(2, 0, 1)));
  CHECK(line[2].T_world_camera.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
  const auto orbit = orbitTrajectory({1, 1, 0}, 2.0, 1.0, 8);
  REQUIRE(orbit.size() == 8);
  for (const auto& p : orbit) {
    const Eigen::Vector3d to_center = Eigen::Vector3d(1, 1, 0) - p.T_world_camera.translation();
    CHECK(p.T_world_camera.linear().col(2).isApprox(to_center.normalized()));
    CHECK(p.T_world_camera.translation().z() == Approx(1.0));
  }
  CHECK_THROWS_WITH(orbitTrajectory({0, 0, 0}, 0.0, 1.0, 8),
                    "orbitTrajectory radius must be finite and > 0 m (got 0)");
}

TEST_CASE("render -> write -> read of the corridor is lossless") {
  const Scene corridor = loadScene(std::string(GLASSNAV_SOURCE_DIR) + "/data/scenes/corridor.json");
  const auto poses = readTrajectory(std::string(GLASSNAV_SOURCE_DIR) + "/data/scenes/corridor.traj.txt");
  REQUIRE(poses.size() >= 100);
  RgbdCameraConfig c;
  c.intrinsics = {131.25, 131.25, 79.5, 59.5, 160, 120};
  c.mask_edge_noise = 1.0;
  const RgbdCamera cam(corridor, c);
  test::TempDir dir;
  std::vector<RgbdFrame> frames;
  {
    TumSequenceWriter w(dir.path(), {c.intrinsics, c.depth_scale});
    for (std::size_t i = 0; i < poses.size(); i += 20) {
      RgbdFrame f = cam.render(poses[i].T_world_camera, i);
      f.timestamp = poses[i].timestamp;
      w.write(f);
      frames.push_back(f);
    }
  }
  writeTruthJson(dir / "truth.json", sceneTruth(corridor));
  TumSequenceReader r(dir.path());
  int with_glass = 0;
  for (const auto& f : frames) {
    const auto g = r.next();
    REQUIRE(g);
    CHECK(cv::norm(f.rgb, g->rgb, cv::NORM_INF) == 0);
    CHECK(cv::norm(f.depth, g->depth, cv::NORM_INF) == 0);
    CHECK(cv::norm(f.mask, g->mask, cv::NORM_INF) == 0);
    CHECK(g->confidence == f.confidence);
    CHECK((g->T_world_camera->matrix() - f.T_world_camera->matrix()).norm() < 1e-14);
    with_glass += !f.confidence.empty();
  }
  CHECK(with_glass >= 5);
  CHECK_FALSE(r.next());
  const auto truth = readTruthJson(dir / "truth.json");
  REQUIRE(truth.size() == corridor.panes.size());
  CHECK(truth[3].glass == corridor.panes[3].glass);
}
