// Camera trajectories for rendering: look-at, orbit and line.
#include "glassnav/sim/camera_paths.hpp"

#include "glassnav/error.hpp"

#include <cmath>

namespace glassnav {

Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  if (!eye.allFinite() || !target.allFinite()) fail("lookAt: eye and target must be finite");
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm() > 1e-9)) fail("lookAt: eye and target coincide");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x_raw = z.cross(Eigen::Vector3d::UnitZ());  // image right, with image up toward +z
  if (!(x_raw.norm() > 1e-9)) fail("lookAt: view direction is vertical");
  const Eigen::Vector3d x = x_raw.normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);  // image down
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

std::vector<StampedPose> orbitTrajectory(const Eigen::Vector3d& center, double radius, double height,
                                         int count, double rate, double start) {
  require(count >= 1, "orbitTrajectory count", count, "must be >= 1");
  require(std::isfinite(radius) && radius > 0, "orbitTrajectory radius", radius, "must be finite and > 0 m");
  require(std::isfinite(rate) && rate > 0, "orbitTrajectory rate", rate, "must be finite and > 0 Hz");
  std::vector<StampedPose> out;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * M_PI * i / count;
    const Eigen::Vector3d eye = center + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), height);
    out.push_back({start + i / rate, lookAt(eye, center)});
  }
  return out;
}

std::vector<StampedPose> lineTrajectory(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int count,
                                        double rate, double start) {
  require(count >= 1, "lineTrajectory count", count, "must be >= 1");
  require(std::isfinite(rate) && rate > 0, "lineTrajectory rate", rate, "must be finite and > 0 Hz");
  const Eigen::Vector3d step = to - from;
  std::vector<StampedPose> out;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d eye =
        count == 1 ? from : Eigen::Vector3d(from + step * (static_cast<double>(i) / (count - 1)));
    out.push_back({start + i / rate, lookAt(eye, eye + step)});
  }
  return out;
}

}  // namespace glassnav
