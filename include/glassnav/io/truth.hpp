#pragma once
/// @file
/// truth.json of a rendered sequence (docs/SEQUENCES.md): the ground-truth panes, whose `id` is the
/// mask label (pane index + 1), for accuracy tests of detection and mapping.

#include "glassnav/io/scene.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <vector>

namespace glassnav {

/// One ground-truth pane of truth.json.
struct PaneTruth {
  int id = 0;                                          ///< mask label = scene pane index + 1
  std::vector<Eigen::Vector3d> corners;                ///< glass/opening outline, as in the scene [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< area centroid [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();   ///< unit normal, right-hand rule on the corners [-]
  bool glass = true;                                   ///< false: an opening that is segmented as glass
};

/// Ground truth of every pane of `scene`, in order.
std::vector<PaneTruth> sceneTruth(const Scene& scene);
/// Writes `{"panes": [{"id", "corners", "centroid", "normal", "glass"}]}`; throws glassnav::Error on I/O.
void writeTruthJson(const std::filesystem::path& file, const std::vector<PaneTruth>& panes);
/// Reads truth.json; throws glassnav::Error naming the file and JSON path of a bad value.
std::vector<PaneTruth> readTruthJson(const std::filesystem::path& file);

}  // namespace glassnav
