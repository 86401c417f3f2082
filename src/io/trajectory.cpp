// TUM groundtruth.txt trajectories.
#include "glassnav/io/trajectory.hpp"

#include "glassnav/error.hpp"
#include "text_util.hpp"

#include <array>
#include <charconv>
#include <cstdio>
#include <fstream>

namespace glassnav {

namespace {
// Shortest text that parses back to the same double.
std::string roundTrip(double v) {
  std::array<char, 32> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return ec == std::errc() ? std::string(buf.data(), ptr) : std::to_string(v);
}
}  // namespace

StampedPose parseTrajectoryLine(const std::string& line, const std::string& where) {
  const auto f = io_detail::fields(line);
  if (f.size() != 8)
    fail(where, ": expected 8 numbers 'timestamp tx ty tz qx qy qz qw' (got ", f.size(), " fields)");
  std::array<double, 8> v{};
  for (std::size_t i = 0; i < 8; ++i) {
    const auto x = io_detail::toNumber(f[i]);
    if (!x) fail(where, ": '", std::string(f[i]), "' is not a finite number");
    v[i] = *x;
  }
  Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) fail(where, ": quaternion norm ", norm, " is not 1");
  StampedPose pose;
  pose.timestamp = v[0];
  pose.T_world_camera.linear() = q.normalized().toRotationMatrix();
  pose.T_world_camera.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
  return pose;
}

std::vector<StampedPose> parseTrajectory(const std::string& text, const std::string& source) {
  std::vector<StampedPose> out;
  io_detail::forEachLine(text, [&](std::string_view line, std::size_t number) {
    if (io_detail::isCommentOrBlank(line)) return;
    out.push_back(parseTrajectoryLine(std::string(line), source + ":" + std::to_string(number)));
  });
  return out;
}

std::vector<StampedPose> readTrajectory(const std::filesystem::path& file) {
  return parseTrajectory(io_detail::readText(file), file.string());
}

std::string formatTimestamp(double timestamp) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", timestamp);
  return buf;
}

std::string formatTrajectoryLine(const StampedPose& pose) {
  const Eigen::Quaterniond q(pose.T_world_camera.linear());
  const Eigen::Vector3d t = pose.T_world_camera.translation();
  std::string s = formatTimestamp(pose.timestamp);
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) s += " " + roundTrip(v);
  return s;
}

void writeTrajectory(const std::filesystem::path& file, const std::vector<StampedPose>& poses) {
  std::ofstream out(file, std::ios::trunc);
  if (!out) fail(file.string(), ": cannot write");
  out << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : poses) out << formatTrajectoryLine(p) << "\n";
  out.flush();
  if (!out) fail(file.string(), ": cannot write");
}

}  // namespace glassnav
