#pragma once
/// @file
/// Trajectories in the TUM groundtruth.txt format: `timestamp tx ty tz qx qy qz qw` per line, `#`
/// comments, the pose of the camera's optical frame in the world.

#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <vector>

namespace glassnav {

/// A timestamped pose.
struct StampedPose {
  double timestamp = 0.0;                                            ///< [s]
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< optical frame → world [m]
};

/// Largest deviation of a quaternion's norm from 1 that is accepted (and then normalised) [-].
inline constexpr double kQuaternionNormTolerance = 0.01;

/// Parses one trajectory line (no comment). Throws glassnav::Error "`where`: ..." for a bad line.
StampedPose parseTrajectoryLine(const std::string& line, const std::string& where);
/// Reads a trajectory file. Blank lines and `#` comments are skipped; any other unparsable line, a
/// non-finite value or a quaternion whose norm is off 1 by more than kQuaternionNormTolerance throws
/// glassnav::Error naming the file and line (`traj.txt:7: expected 8 numbers ...`).
std::vector<StampedPose> readTrajectory(const std::filesystem::path& file);
/// Parses trajectory text; errors read `source:line: ...`.
std::vector<StampedPose> parseTrajectory(const std::string& text, const std::string& source = "<trajectory>");
/// Writes a trajectory: timestamps with 6 decimals (µs, as TUM), poses with round-trip precision.
void writeTrajectory(const std::filesystem::path& file, const std::vector<StampedPose>& poses);
/// One trajectory line (no newline), as writeTrajectory writes it.
std::string formatTrajectoryLine(const StampedPose& pose);
/// A timestamp as written in TUM index files and file names: 6 decimals [s].
std::string formatTimestamp(double timestamp);

}  // namespace glassnav
