#pragma once
/// @file
/// Seeded random glass scenes for the randomized soak (docs/RELIABILITY.md), in families:
///
/// - `room` (the default, and the soak's original generator): a walled room split by a wall carrying
///   panes of both kinds (glass and openings that the segmenter reports as glass) and sometimes a
///   doorway, low furniture, a start and goals on alternating sides. Fair by construction: every pane
///   has a frame of at least `min_frame` and a confidence of at least τ_s, the far side is reachable
///   without passing glass (a doorway or an opening), and the straight line from the start to the first
///   goal crosses a pane, so a pane lies on the oracle's way.
/// - `enclosure`: 4–5 floor-to-ceiling panes meeting at shared frame posts; goals inside (through a pane
///   that is an opening) and beyond (round it).
/// - `glass-corridor`: a corridor walled in glass panes, seen only at grazing angles from inside; goals at
///   its far end and beside it (the straight line crosses a side pane at a shallow angle).
/// - `l-corner`: an L-shaped corridor with a wall (sometimes glass) hidden behind the corner.
/// - `overhang`: a tall room with a mezzanine slab and hanging beams above the flight level and a low
///   barrier to climb over; goals under and on the mezzanine.
/// - `high-goal`: a goal above a tall shelf, above the camera's vertical field of view from the start (a
///   climb), a duct over the start, and a low goal.
///
/// Every family but `room` is checked fair on the ground truth before it is returned: the start and the
/// goals keep `clearance` from every box, frame and glass pane, and every goal is reachable from the start
/// along such a path (reachableGoals); a draw that fails is drawn again.

#include "glassnav/io/scene.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace glassnav {

/// A family of generated scenes (see the file comment).
enum class SceneFamily { Room, Enclosure, GlassCorridor, LCorner, Overhang, HighGoal };
/// "room", "enclosure", "glass-corridor", "l-corner", "overhang", "high-goal".
const char* toString(SceneFamily family);
/// Parses the names of toString(SceneFamily); throws glassnav::Error listing them otherwise.
SceneFamily sceneFamilyFromString(const std::string& text);
/// Every family, in the order above.
std::vector<SceneFamily> sceneFamilies();

/// Shape of the generated scenes.
struct RandomSceneConfig {
  SceneFamily family = SceneFamily::Room;  ///< which generator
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
  /// Room height of the overhang and high-goal families, which need room to climb [m].
  double tall_height = 3.6;
  /// Fairness of the families but room: the start, the goals and a ground-truth path between them keep
  /// this far from geometry (the 0.25 m safety sphere plus the planner's 0.30 m collision radius and
  /// half a voxel, rounded up) [m].
  double clearance = 0.45;
  double reach_resolution = 0.1;  ///< grid of the ground-truth reachability check [m]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// The scene of `config.family` for `seed`; the same seed and config give the same scene. Validated
/// (Scene::validate); throws glassnav::Error when no fair scene is found in 200 draws.
Scene randomScene(std::uint64_t seed, const RandomSceneConfig& config = {});

/// Ground-truth reachability of each goal from the scene's start: a 6-connected path over the centres of
/// a `resolution` grid inside the bounds, every centre at least `clearance` [m] from every box, frame and
/// glass pane (openings are free; between centres the clearance may dip by resolution/2). The start and a
/// goal join the grid through the free centres within `resolution` of them; a goal itself closer than
/// `clearance` to geometry is unreachable.
std::vector<bool> reachableGoals(const Scene& scene, double clearance, double resolution = 0.1);

/// Whether the segment a→b crosses the inside of pane `pane` (its corners, not the frame).
bool segmentCrossesPane(const ScenePane& pane, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace glassnav
