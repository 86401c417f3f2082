#pragma once
/// @file
/// Ground truth of a scene for the closed-loop simulator: what the vehicle's safety sphere touches, how
/// far a contact-sensing module is pushed into something, and which panes a path crosses. It answers from
/// the scene itself, never from a map, so that the metrics of a run (collisions, contacts, openings
/// crossed) judge the navigator instead of repeating it.

#include "glassnav/io/scene.hpp"
#include "glassnav/sim/raycast.hpp"

#include <Eigen/Geometry>

#include <vector>

namespace glassnav {

/// What a ground-truth query found.
enum class TruthKind {
  None,     ///< nothing
  Box,      ///< an opaque scene box
  Frame,    ///< a piece of a pane's opaque frame
  Glass,    ///< a real glass pane (ScenePane::glass)
  Opening,  ///< an empty opening (a pane that is not glass): never an obstacle
};
/// "none", "box", "frame", "glass", "opening".
const char* toString(TruthKind kind);

/// The nearest obstacle to a point within a search radius.
struct Proximity {
  TruthKind kind = TruthKind::None;                 ///< None: nothing within the radius
  int index = -1;                                   ///< box index, or pane index for Frame and Glass
  double distance = 0.0;                            ///< distance from the point (0 inside a solid) [m]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< closest point of that obstacle [m]
  bool hit() const { return kind != TruthKind::None; }
};

/// How far a straight module (root → tip) reaches into an obstacle.
struct Penetration {
  TruthKind kind = TruthKind::None;  ///< Box, Frame or Glass; None when the module is free
  int index = -1;                    ///< box or pane index
  double depth = 0.0;                ///< length of the module beyond the first obstacle surface [m]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< where the module meets that surface [m]
};

/// The point of the convex solid `s` closest to `p` (`p` itself inside it) [m].
Eigen::Vector3d closestPointOnSolid(const ConvexSolid& s, const Eigen::Vector3d& p);
/// The point of the convex polygon of `pane` (zero thickness) closest to `p` [m].
Eigen::Vector3d closestPointOnPane(const PanePrimitive& pane, const Eigen::Vector3d& p);

/// Scene ground truth for one run. Immutable after construction, so one instance may be shared by threads.
class SceneTruth {
 public:
  /// Validates the scene (glassnav::Error) and prepares its solids and panes.
  explicit SceneTruth(const Scene& scene);

  /// The nearest box, frame piece or glass pane within `radius` [m] of `p` [m] (openings are ignored),
  /// by the exact point-to-geometry distance; `radius` may be +∞ (everything). The glass of pane
  /// `skip_glass` is ignored too (−1: none); its frame is not.
  Proximity nearestObstacle(const Eigen::Vector3d& p, double radius, int skip_glass = -1) const;
  /// The pane (glass or opening) whose polygon lies nearest to `point` [m], within `max_distance` [m] and
  /// with an unsigned normal angle below `max_angle` [rad] to `normal`; −1 if none. Finds the pane a
  /// touch aims at from its aim point, which a partial detection's centroid (matchPane) would not.
  int paneNear(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double max_distance = 0.3,
               double max_angle = 0.5) const;
  /// The first box, frame or glass pane that the segment `root` → `tip` [m] meets, and how much of the
  /// segment lies beyond it.
  Penetration penetration(const Eigen::Vector3d& root, const Eigen::Vector3d& tip) const;
  /// Indices of the panes (glass or openings) whose polygon the segment `a` → `b` [m] crosses, in order.
  std::vector<int> panesCrossed(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  /// The pane closest to a detected surface: unsigned normal angle below `max_angle` [rad] and the
  /// smallest centroid distance below `max_distance` [m]; −1 if none.
  int matchPane(const Eigen::Vector3d& centroid, const Eigen::Vector3d& normal, double max_angle = 0.5,
                double max_distance = 1.0) const;

  const Scene& scene() const { return scene_; }
  const SceneRaycaster& raycaster() const { return raycaster_; }

 private:
  Scene scene_;
  SceneRaycaster raycaster_;
  std::vector<Eigen::Vector3d> pane_centroids_;
};

}  // namespace glassnav
