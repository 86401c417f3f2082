// Uses the header-only parts with no glassnav library linked (include/ and Eigen only): the pose history an
// autopilot keeps for events that arrive on another clock (core), a RANSAC plane with its polygon and glass
// surface (core), a minimum-snap trajectory through waypoints (min_snap), and ADC lines parsed and run
// through the flex detector to a contact point (contact_core). Returns nonzero when a result is wrong.
#include <glassnav/contact/contact_geometry.hpp>
#include <glassnav/contact/flex_detector.hpp>
#include <glassnav/contact/line_protocol.hpp>
#include <glassnav/error.hpp>
#include <glassnav/geometry/collision_checker.hpp>
#include <glassnav/geometry/glass_surface.hpp>
#include <glassnav/geometry/plane.hpp>
#include <glassnav/geometry/polygon.hpp>
#include <glassnav/geometry/pose_buffer.hpp>
#include <glassnav/geometry/ransac.hpp>
#include <glassnav/planning/min_snap.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::printf("header-only: FAILED %s\n", what);
    ++failures;
  }
}

void poseBuffer() {
  glassnav::PoseBuffer poses;
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  b.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
  poses.add(0.0, a);
  poses.add(0.05, b);
  const auto mid = poses.at(0.025);
  std::printf("header-only: pose at 0.025 s x = %.3f m\n", mid ? mid->translation().x() : -1.0);
  check(mid && std::abs(mid->translation().x() - 0.5) < 1e-12, "pose buffer interpolation");
}

// A 1 m × 0.9 m pane in the plane x = 2 with two outliers: RANSAC, hull in the plane frame, glass surface.
void planeAndPolygon() {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 9; ++j) pts.emplace_back(2.0, 0.1 * i, 1.0 + 0.1 * j);
  pts.emplace_back(3.0, 0.5, 1.5);
  pts.emplace_back(1.2, 0.2, 1.1);
  const glassnav::PlaneFit fit = glassnav::fitPlaneRansac(pts);
  check(fit.ok() && fit.inliers.size() == 110, "RANSAC finds the 110 inliers");
  check(std::abs(std::abs(fit.plane.normal.x()) - 1.0) < 1e-9 &&
            std::abs(fit.plane.signedDistance({2, 7, 3})) < 1e-9,
        "RANSAC plane is x = 2");
  glassnav::GlassSurface s;
  s.frame = glassnav::PlaneFrame::fromPlane(fit.plane, Eigen::Vector3d(2.0, 0.5, 1.45));
  std::vector<Eigen::Vector3d> inliers;
  for (int i : fit.inliers) inliers.push_back(pts[static_cast<std::size_t>(i)]);
  s.polygon = glassnav::convexHull(s.frame.to2d(inliers));
  s.normal = s.frame.normal;
  s.centroid = s.frame.to3d(glassnav::areaCentroid(s.polygon));
  s.cloud = glassnav::samplePolygonCloud(s.frame, s.polygon, 0.05);
  std::printf("header-only: plane normal (%.2f %.2f %.2f), %zu inliers, pane %.3f m^2, %zu cloud points\n",
              fit.plane.normal.x(), fit.plane.normal.y(), fit.plane.normal.z(), fit.inliers.size(), s.area(),
              s.cloud.size());
  check(std::abs(s.area() - 0.9) < 1e-9 && glassnav::isConvex(glassnav::counterClockwise(s.polygon)),
        "pane hull is the 0.9 m^2 rectangle");
  check((s.centroid - Eigen::Vector3d(2.0, 0.5, 1.45)).norm() < 1e-9, "pane centroid");
  check(s.cloud.size() > 300 && std::string(glassnav::toString(s.state)) == "potential",
        "pane cloud and state");
  glassnav::BoxWorld world(glassnav::AxisAlignedBox{Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(5, 5, 3)});
  world.addBox(Eigen::Vector3d(1.9, -1, 0), Eigen::Vector3d(2.1, 2, 3));
  check(!world.isFree({2.0, 0.5, 1.5}) && !world.isFree({1.7, 0.5, 1.5}) && world.isFree({1.6, 0.5, 1.5}),
        "box world: the wall and the vehicle radius");
  bool threw = false;
  try {
    glassnav::RansacConfig bad;
    bad.inlier_threshold = -1.0;
    glassnav::fitPlaneRansac(pts, bad);
  } catch (const glassnav::Error&) {
    threw = true;
  }
  check(threw, "an invalid RansacConfig raises glassnav::Error");
}

// Through four waypoints, from rest to rest: positions met, start at rest, limits evaluated.
void minSnap() {
  const std::vector<Eigen::Vector3d> waypoints{{0, 0, 1}, {1, 0, 1}, {2, 1, 1}, {3, 1, 2}};
  const glassnav::MinSnapTrajectory traj = glassnav::MinSnapTrajectory::solve(waypoints, {1.5, 1.5, 1.5});
  double worst = 0.0;
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    worst = std::max(worst, (traj.position(1.5 * static_cast<double>(i)) - waypoints[i]).norm());
  const double straight = (waypoints[1] - waypoints[0]).norm() + (waypoints[2] - waypoints[1]).norm() +
                          (waypoints[3] - waypoints[2]).norm();
  std::printf(
      "header-only: min-snap %zu segments, %.2f s, %.3f m (polyline %.3f m), max speed %.3f m/s, "
      "snap cost %.3f\n",
      traj.segments().size(), traj.duration(), traj.length(), straight, traj.maxVelocity(), traj.snapCost());
  check(traj.segments().size() == 3 && std::abs(traj.duration() - 4.5) < 1e-12, "min-snap segments");
  check(worst < 1e-9, "min-snap meets the waypoints");
  check(traj.velocity(0.0).norm() < 1e-9 && traj.velocity(4.5).norm() < 1e-9,
        "min-snap starts and ends at rest");
  check(traj.length() > straight - 1e-9 && traj.maxVelocity() > straight / 4.5 && traj.snapCost() > 0,
        "min-snap length, speed and cost");
}

// ADC lines through the line protocol into the flex detector: calibration at rest, then module 0 bends.
void flexContact() {
  std::vector<std::int64_t> counts;
  check(glassnav::parseCountLine("512, 498\r", 2, 4095, counts) == glassnav::LineError::None &&
            counts.size() == 2 && counts[0] == 512 && counts[1] == 498,
        "parseCountLine reads one ADC line");
  check(glassnav::parseCountLine("512;498", 2, 4095, counts) == glassnav::LineError::BadToken,
        "garbage is rejected");
  glassnav::LineParser parser;  // 2 modules, 12 bit, 3.3 V
  glassnav::FlexContactDetector detector(2);
  std::vector<glassnav::ContactSample> samples;
  std::vector<glassnav::ContactEvent> events;
  for (int k = 0; k < 40; ++k) {
    const std::string line = k < 30 ? (k % 2 ? "2050,2046\n" : "2046,2050\n") : "3000,2048\n";
    parser.feed(line.data(), line.size() / 2, 0.05 * k, samples);  // lines arrive split across reads
    parser.feed(line.data() + line.size() / 2, line.size() - line.size() / 2, 0.05 * k, samples);
  }
  parser.feed("noise\n", 6, 2.0, samples);
  for (const auto& s : samples) detector.process(s, events);
  const glassnav::ContactGeometry geometry;
  const Eigen::Vector3d p = geometry.contactPoint(Eigen::Isometry3d::Identity(), 0);
  std::printf(
      "header-only: %zu samples, %llu skipped, baseline %.3f V, %zu event(s): %s module %d at t = %.2f s, "
      "contact point (%.2f %.2f %.2f)\n",
      samples.size(), static_cast<unsigned long long>(parser.skipped().total()), detector.state(0).baseline,
      events.size(), events.empty() ? "-" : std::string(glassnav::toString(events[0].type)).c_str(),
      events.empty() ? -1 : events[0].module, events.empty() ? -1.0 : events[0].t, p.x(), p.y(), p.z());
  check(samples.size() == 40 && parser.skipped().bad_token == 1, "line parser samples and skips");
  check(detector.calibrated() && std::abs(detector.state(0).baseline - 2048 * 3.3 / 4095) < 1e-3,
        "flex detector calibrates at rest");
  check(events.size() == 1 && events[0].type == glassnav::ContactEventType::Contact &&
            events[0].module == 0 && std::abs(events[0].t - 0.05 * 32) < 1e-9,
        "flex detector reports module 0's contact after the debounce");
  check((p - Eigen::Vector3d(0.35, 0.10, 0.0)).norm() < 1e-12, "contact point of module 0");
}

}  // namespace

int main() {
  poseBuffer();
  planeAndPolygon();
  minSnap();
  flexContact();
  std::printf("header-only: %s\n", failures == 0 ? "all checks passed" : "FAILED");
  return failures == 0 ? 0 : 1;
}
