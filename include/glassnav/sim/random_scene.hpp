#pragma once
/// @file
/// Seeded random glass scenes for the randomized soak (docs/RELIABILITY.md): a walled room split by
/// a wall carrying panes of both kinds (glass and openings that the segmenter reports as glass) and
/// sometimes a doorway, low furniture, a start and goals on alternating sides. Every scene is fair:
/// every pane has a frame of at least `min_frame` and a confidence of at least τ_s, the far side is
/// reachable without passing glass (a doorway or an opening), and the straight line from the start
/// to the first goal crosses a pane, so a pane lies on the oracle's way.

#include "glassnav/io/scene.hpp"

#include <cstdint>

namespace glassnav {

/// Shape of the generated scenes.
struct RandomSceneConfig {
  double length = 8.0;            ///< room extent along x; the dividing wall is at x = length/2 [m]
  double width = 6.0;             ///< room extent along y [m]
  double height = 2.5;            ///< room height [m]
  int min_panes = 1;              ///< panes in the dividing wall at least [-]
  int max_panes = 3;              ///< panes at most [-]
  double min_frame = 0.03;        ///< narrowest frame band [m]
  double max_frame = 0.08;        ///< widest frame band [m]
  double min_confidence = 0.75;   ///< lowest reported confidence: τ_s of tab:params [-]
  int goals = 2;                  ///< goals, alternating between the far and the near side [-]
  int max_furniture = 2;          ///< low boxes per side at most [-]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// The scene for `seed`; the same seed and config give the same scene. Validated (Scene::validate).
Scene randomScene(std::uint64_t seed, const RandomSceneConfig& config = {});

/// Whether the segment a→b crosses the inside of pane `pane` (its corners, not the frame).
bool segmentCrossesPane(const ScenePane& pane, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace glassnav
