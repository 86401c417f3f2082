#include "nav_fixtures.hpp"

#include "glassnav/planning/touch_action.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace glassnav::test {

GlassSurface makePane(const std::vector<Eigen::Vector3d>& corners, double confidence) {
  const Eigen::Vector3d n = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalized();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : corners) mean += c;
  mean /= static_cast<double>(corners.size());
  GlassSurface s;
  s.frame = PlaneFrame::fromPlane(Plane::fromPointNormal(mean, n), mean);
  s.normal = s.frame.normal;
  s.polygon = counterClockwise(s.frame.to2d(corners));
  s.centroid = s.frame.to3d(areaCentroid(s.polygon));
  s.cloud = samplePolygonCloud(s.frame, s.polygon, 0.1);
  s.confidence = confidence;
  return s;
}

GlassSurface paneAtX(double x, double y0, double y1, double z0, double z1, double confidence) {
  return makePane({{x, y0, z0}, {x, y1, z0}, {x, y1, z1}, {x, y0, z1}}, confidence);
}

PinholeIntrinsics testIntrinsics() {
  PinholeIntrinsics k;
  k.width = 80;
  k.height = 60;
  k.fx = k.fy = 50.0;
  k.cx = 39.5;
  k.cy = 29.5;
  return k;
}

NavigatorConfig testConfig(const AxisAlignedBox& bounds, TouchPolicy policy) {
  NavigatorConfig c;
  c.policy = policy;
  c.planning.touch.target = defaultTouchTarget(policy);
  c.volumetric.bounds = bounds;
  c.volumetric.max_range = 12.0;
  // These flights test the decisions with detections alone: without depth every voxel stays unknown and
  // the committed-safe rule (rightly) keeps the vehicle where it is. The rule's own flights, with depth,
  // are in test_committed_safety.cpp (safeTestConfig).
  c.safety.enabled = false;
  return c;
}

Flight::Flight(Navigator& navigator, const Eigen::Vector3d& start, double yaw) : nav(navigator) {
  state.position = start;
  state.yaw = yaw;
}

Eigen::Isometry3d Flight::bodyPose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(state.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = state.position;
  return T;
}

void Flight::once() {
  if (before_step) before_step(*this);
  command = nav.step(t, state);
  positions.push_back(state.position);
  modes.push_back(command.mode);
  if (command.new_trajectory) reasons.push_back(command.reason);
  for (const auto& g : glass)
    min_glass_distance =
        std::min(min_glass_distance, distanceToSurfacePolygon(g.frame, g.polygon, state.position));
  if (after_step) after_step(*this);
  t += dt;
  if (!command.trajectory) return;
  const double tau = t - command.start_time;
  const auto& traj = *command.trajectory;
  VehicleState next;
  next.position = traj.position(tau);
  next.velocity = tau < traj.duration() ? traj.velocity(tau) : Eigen::Vector3d::Zero();
  next.acceleration = tau < traj.duration() ? traj.acceleration(tau) : Eigen::Vector3d::Zero();
  next.yaw = traj.yaw(tau);
  next.yaw_rate = tau < traj.duration() ? traj.yawRate(tau) : 0.0;
  if (command.touching) {
    const VehicleState before = state;
    state = next;
    const Eigen::Isometry3d T = bodyPose();
    const ContactGeometry geometry(nav.config().contact);
    for (const auto& g : glass) {
      const Plane plane = g.plane();
      for (int m = 0; m < geometry.modules(); ++m) {
        const Eigen::Vector3d tip_before =
            geometry.contactPoint(TouchActionPlanner::bodyPose(before.position, before.yaw), m);
        const Eigen::Vector3d tip = geometry.contactPoint(T, m);
        const double d0 = plane.signedDistance(tip_before), d1 = plane.signedDistance(tip);
        if ((d0 > 0) == (d1 > 0) && d1 != 0) continue;
        if (!contains(g.polygon, g.frame.to2d(tip))) continue;
        ContactEvent e;
        e.t = t;
        e.type = ContactEventType::Contact;
        e.module = m;
        nav.addContactEvent(e, T);
        ++contacts;
        // The executor stops the touch at the first contact.
        state.velocity.setZero();
        state.acceleration.setZero();
        state.yaw_rate = 0.0;
        return;
      }
    }
    return;
  }
  state = next;
}

bool Flight::runUntil(const std::function<bool(const Flight&)>& done, double max_time) {
  const double end = t + max_time;
  while (t < end) {
    once();
    if (done(*this)) return true;
  }
  return false;
}

bool Flight::runToEnd(double max_time) {
  return runUntil(
      [](const Flight& f) {
        return (f.command.mode == NavigatorMode::Reached || f.command.mode == NavigatorMode::Hovering) &&
               f.state.velocity.norm() < 1e-6;
      },
      max_time);
}

bool Flight::visited(NavigatorMode m) const {
  return std::find(modes.begin(), modes.end(), m) != modes.end();
}

std::vector<float> boxDepth(const PinholeIntrinsics& k, const Eigen::Isometry3d& T_world_camera,
                            const Eigen::Vector3d& min, const Eigen::Vector3d& max, double max_range) {
  std::vector<float> depth(static_cast<size_t>(k.width * k.height), 0.0f);
  const Eigen::Vector3d o = T_world_camera.translation();
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = T_world_camera.linear() * k.backProject(u, v, 1.0);  // z = 1 along the axis
      const auto t = AxisAlignedBox{min, max}.rayEntry(o, d, max_range);
      if (t && *t > 0) depth[static_cast<size_t>(v * k.width + u)] = static_cast<float>(*t);
    }
  return depth;
}

Eigen::Isometry3d cameraLookingAlongX(const Eigen::Vector3d& position) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();  // image x
  R.col(1) = -Eigen::Vector3d::UnitZ();  // image y
  R.col(2) = Eigen::Vector3d::UnitX();   // optical axis
  T.linear() = R;
  T.translation() = position;
  return T;
}

std::vector<Eigen::Vector3d> boxSurfacePoints(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                                              double spacing) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector3d size = max - min;
  Eigen::Vector3i n;
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(size[a] / spacing)));
  for (int i = 0; i <= n.x(); ++i)
    for (int j = 0; j <= n.y(); ++j)
      for (int k = 0; k <= n.z(); ++k) {
        if (i != 0 && i != n.x() && j != 0 && j != n.y() && k != 0 && k != n.z()) continue;
        out.push_back(min +
                      Eigen::Vector3d(size.x() * i / n.x(), size.y() * j / n.y(), size.z() * k / n.z()));
      }
  return out;
}

RinglessGlass ringlessGlass() {
  const PinholeIntrinsics k = testIntrinsics();
  RinglessGlass g;
  g.frame.depth_scale = 5000.0;
  g.frame.depth = cv::Mat(k.height, k.width, CV_16UC1, cv::Scalar(3.0 * 5000.0));
  g.frame.T_world_camera =
      TouchActionPlanner::bodyPose({0.0, 0.0, 1.2}, 0.0) * TouchActionConfig::defaultBodyCamera();
  const cv::Rect inside(30, 20, 20, 20);
  g.frame.depth(cv::Rect(inside.x - 6, inside.y - 6, inside.width + 12, inside.height + 12)).setTo(0);
  g.frame.depth(inside).setTo(3.0 * 5000.0);
  g.instance.mask = cv::Mat::zeros(k.height, k.width, CV_8UC1);
  g.instance.mask(inside).setTo(255);
  g.instance.box = inside;
  g.instance.label = 1;
  g.instance.confidence = 0.95;
  return g;
}

}  // namespace glassnav::test
