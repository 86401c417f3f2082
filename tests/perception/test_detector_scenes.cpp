// GlassDetector on views rendered by the simulator's camera (scenes with floors and ceilings, which the
// analytic views of synthetic_views.hpp do not have). Built where the io and sim parts are.
#include "glassnav/io/scene.hpp"
#include "glassnav/perception/glass_detector.hpp"
#include "glassnav/sim/rgbd_camera.hpp"
#include "synthetic_views.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

using namespace glassnav;

namespace {

PinholeIntrinsics simulatorIntrinsics() {
  return PinholeIntrinsics{168.6, 168.6, 159.5, 119.5, 320, 240};  // 320x240, 87 deg horizontal
}

}  // namespace

TEST_CASE("detector: a blob on a cabinet in front of a wall is a solid surface") {
  // A segmenter fires on a cabinet standing 0.5 m in front of a wall; its mask spills onto the wall
  // round it, so the ring lies on the wall and fits its plane. The cabinet's depth is in front of that
  // plane: glass would show depth behind it (or none), so the proposal is solid.
  Scene scene;
  scene.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(4, 3, 2.5));
  scene.boxes.push_back({{4.0, -3, 0}, {4.2, 3, 2.5}, Eigen::Vector3d::Constant(0.7)});
  scene.boxes.push_back({{3.3, -0.45, 0.4}, {3.5, 0.45, 1.8}, Eigen::Vector3d::Constant(0.4)});
  RgbdCameraConfig cc;
  cc.intrinsics = simulatorIntrinsics();
  cc.render_rgb = false;
  const RgbdCamera camera(scene, cc);
  const Eigen::Isometry3d T = test::lookAtPose({0.5, 0, 1.1}, {4, 0, 1.1});
  const RgbdFrame f = camera.render(T);
  // The cabinet's front face in the image, grown by 20 % of its size onto the wall.
  const Eigen::Vector3d a = T.inverse() * Eigen::Vector3d(3.3, 0.45, 1.8);
  const Eigen::Vector3d b = T.inverse() * Eigen::Vector3d(3.3, -0.45, 0.4);
  const PinholeIntrinsics& K = cc.intrinsics;
  const double u0 = K.fx * a.x() / a.z() + K.cx, v0 = K.fy * a.y() / a.z() + K.cy;
  const double u1 = K.fx * b.x() / b.z() + K.cx, v1 = K.fy * b.y() / b.z() + K.cy;
  const double mu = 0.1 * (u1 - u0), mv = 0.1 * (v1 - v0);
  GlassInstance blob;
  blob.mask = cv::Mat::zeros(f.depth.size(), CV_8UC1);
  blob.box = cv::Rect(cv::Point(static_cast<int>(u0 - mu), static_cast<int>(v0 - mv)),
                      cv::Point(static_cast<int>(u1 + mu), static_cast<int>(v1 + mv)));
  blob.mask(blob.box).setTo(255);
  blob.confidence = 0.95;
  blob.label = 3;
  GlassDetector det{K};
  const auto out = det.detect(f, {blob});
  CHECK(out.surfaces.empty());
  REQUIRE(out.rejected.size() == 1);
  CHECK(out.rejected[0].reason == DetectionRejection::SolidSurface);
  INFO(out.rejected[0].detail);
  // On the ring's plane alone the interior would pass (< 60 %): the cabinet in front decides.
  int on = 0, valid = 0, front = 0;
  REQUIRE(std::sscanf(out.rejected[0].detail.c_str(),
                      "%d of %d interior depth samples on the ring's plane and %d in front of it", &on, &valid,
                      &front) == 3);
  CHECK(static_cast<double>(on) / valid < det.config().max_on_plane_share);
  CHECK(static_cast<double>(front) / valid > 0.5);
}

TEST_CASE("detector: glass filling the view with a mask short of the image border gives no plane") {
  // A pane 0.5 m ahead fills the view; through it: a floor, a ceiling and a far wall. A mask that stops
  // 2 px short of the border leaves a strip of glass pixels as its "ring": their depth (floor and
  // ceiling rows) fits a plane at a depth that moves with the camera, which must not become a surface.
  Scene scene;
  scene.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -6, 0), Eigen::Vector3d(8, 6, 2.5));
  scene.boxes.push_back({{-1, -6, -0.1}, {8, 6, 0}, Eigen::Vector3d::Constant(0.5)});
  scene.boxes.push_back({{-1, -6, 2.5}, {8, 6, 2.6}, Eigen::Vector3d::Constant(0.9)});
  scene.boxes.push_back({{7, -6, 0}, {7.2, 6, 2.5}, Eigen::Vector3d::Constant(0.7)});
  ScenePane pane;
  pane.corners = {{1.5, -5, 0.05}, {1.5, 5, 0.05}, {1.5, 5, 2.45}, {1.5, -5, 2.45}};
  scene.panes.push_back(pane);
  RgbdCameraConfig cc;
  cc.intrinsics = simulatorIntrinsics();
  cc.render_rgb = false;
  const RgbdCamera camera(scene, cc);
  const RgbdFrame f = camera.render(test::lookAtPose({1.0, 0, 1.2}, {2.0, 0, 1.2}));
  MaskSegmenter seg;
  std::vector<GlassInstance> inst = seg.segment(f);
  REQUIRE(inst.size() == 1);
  REQUIRE(cv::countNonZero(inst[0].mask) == f.depth.rows * f.depth.cols);
  const cv::Rect inner(2, 2, f.depth.cols - 4, f.depth.rows - 4);
  cv::Mat shrunk = cv::Mat::zeros(f.depth.size(), CV_8UC1);
  inst[0].mask(inner).copyTo(shrunk(inner));
  inst[0].mask = shrunk;
  inst[0].box = inner;
  GlassDetector det{cc.intrinsics};
  const auto out = det.detect(f, inst);
  CHECK(out.surfaces.empty());
  REQUIRE(out.rejected.size() == 1);
  CHECK(out.rejected[0].reason == DetectionRejection::TooFewBoundaryPoints);
}
