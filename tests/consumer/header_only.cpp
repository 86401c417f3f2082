// Uses a header-only part with no glassnav library linked: the pose history an autopilot keeps for
// events that arrive on another clock.
#include <glassnav/geometry/pose_buffer.hpp>

#include <cstdio>

int main() {
  glassnav::PoseBuffer poses;
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  b.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
  poses.add(0.0, a);
  poses.add(0.05, b);
  const auto mid = poses.at(0.025);
  std::printf("header-only: pose at 0.025 s x = %.3f m\n", mid ? mid->translation().x() : -1.0);
  return mid && std::abs(mid->translation().x() - 0.5) < 1e-12 ? 0 : 1;
}
