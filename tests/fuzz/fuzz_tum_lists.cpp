// TUM list files: rgb.txt / depth.txt (`timestamp filename`) and groundtruth.txt (8 numbers a line).
#include "fuzz_harness.hpp"
#include "glassnav/io/trajectory.hpp"
#include "glassnav/io/tum_sequence.hpp"

#include <cmath>
#include <cstdlib>

GLASSNAV_FUZZ_TARGET({
  try {
    for (const auto& [t, name] : glassnav::parseIndexFile(input, "rgb.txt"))
      if (!std::isfinite(t) || name.empty() || name.find_first_of(" \t\n\r") != std::string::npos) std::abort();
  } catch (const glassnav::Error&) {
  }
  for (const auto& pose : glassnav::parseTrajectory(input, "groundtruth.txt")) {
    const Eigen::Matrix3d R = pose.T_world_camera.linear();
    if (!std::isfinite(pose.timestamp) || !pose.T_world_camera.matrix().allFinite() ||
        !(R * R.transpose()).isIdentity(1e-9) || !(std::abs(R.determinant() - 1.0) < 1e-9))
      std::abort();
    // What the writer writes must read back (an Error here is a bug, not bad input).
    try {
      glassnav::parseTrajectory(glassnav::formatTrajectoryLine(pose), "roundtrip.txt");
    } catch (const glassnav::Error&) {
      std::abort();
    }
  }
})
