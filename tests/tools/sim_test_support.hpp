#pragma once
// Helpers of the simulator tests: small analytic scenes, the bundled scenes, a temporary directory.

#include "glassnav/io/scene.hpp"
#include "temp_dir.hpp"

#include <filesystem>
#include <string>

namespace glassnav::test {

/// Path of a bundled scene file.
inline std::filesystem::path bundledScene(const std::string& name) {
  return std::filesystem::path(GLASSNAV_SOURCE_DIR) / "data" / "scenes" / (name + ".json");
}

/// A 6 × 4 × 3 m room (bounds only, no walls) with one 1 × 1 m glass pane in the plane x = 3
/// (y ∈ [-0.5, 0.5], z ∈ [1, 2], frame 0.05 m) and one opening of the same size at y ∈ [1, 2].
inline Scene paneRoom() {
  Scene s;
  s.name = "pane_room";
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(0, -2, 0), Eigen::Vector3d(6, 2, 3));
  s.boxes.push_back({Eigen::Vector3d(0, -2, -0.1), Eigen::Vector3d(6, 2, 0), Eigen::Vector3d::Constant(0.5)});
  ScenePane glass;
  glass.corners = {{3, -0.5, 1}, {3, 0.5, 1}, {3, 0.5, 2}, {3, -0.5, 2}};
  glass.glass = true;
  glass.confidence = 0.9;
  ScenePane opening = glass;
  opening.corners = {{3, 1, 1}, {3, 2, 1}, {3, 2, 2}, {3, 1, 2}};
  opening.glass = false;
  s.panes = {glass, opening};
  s.start = Eigen::Vector3d(1, 0, 1.5);
  s.goals = {Eigen::Vector3d(5, 0, 1.5)};
  return s;
}

/// The simulator tests' temporary directory is the shared one.
using SimTempDir = TempDir;

}  // namespace glassnav::test
