#pragma once
/// @file
/// Scene files (docs/SCENES.md): opaque boxes, glass panes and openings with frames, the flyable volume,
/// a start and a sequence of goals. Metres, z up. The JSON schema is a public contract: loading checks
/// every key and value and reports errors as glassnav::Error naming the file and the JSON path, e.g.
/// `corridor.json: panes[2].corners: not coplanar (0.07 m off)`.

#include "glassnav/geometry/plane.hpp"
#include "glassnav/geometry/polygon.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace glassnav {

/// Thickness of a pane's frame band, centred on the pane's plane [m] ("a few cm deep").
inline constexpr double kPaneFrameDepth = 0.04;
/// Largest distance of a pane corner from the pane's plane that still counts as coplanar [m].
inline constexpr double kPaneCoplanarTolerance = 0.005;

/// An opaque axis-aligned box (wall, floor, furniture). It may extend beyond the scene bounds.
struct SceneBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();           ///< lower corner [m]
  Eigen::Vector3d max = Eigen::Vector3d::Ones();           ///< upper corner, > min on every axis [m]
  Eigen::Vector3d color = Eigen::Vector3d::Constant(0.7);  ///< RGB, each in [0, 1] [-]
};

/// A planar convex polygon that a segmenter reports as glass: real glass (`glass` true) or an empty
/// opening (`glass` false, a false positive). `corners` outline the glass or opening itself; the frame
/// is an opaque band of width `frame` outside them.
struct ScenePane {
  std::vector<Eigen::Vector3d> corners;  ///< ≥ 3 coplanar corners of a convex polygon, in order [m]
  bool glass = true;                     ///< true: glass (blocks flight, invisible to depth); false: opening
  double frame = 0.05;                   ///< width of the opaque frame band outside the corners, ≥ 0 [m]
  double confidence = 0.9;               ///< confidence the simulated segmenter reports, in [0, 1] [-]
};

/// Geometry derived from a ScenePane (see paneGeometry()).
struct PaneGeometry {
  /// Frame on the pane's plane: origin at the area centroid, normal = `normal`, u horizontal where the
  /// pane is not horizontal (PlaneFrame::fromPlane).
  PlaneFrame plane_frame;
  Polygon2 polygon;        ///< corners in plane_frame, counter-clockwise [m]
  Polygon2 frame_outline;  ///< outer edge of the frame band, CCW; == polygon if frame is 0 [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< area centroid of the corners [m]
  Eigen::Vector3d normal =
      Eigen::Vector3d::UnitX();  ///< unit normal, right-hand rule on the corner order [-]
  double area = 0.0;             ///< area of the glass/opening [m²]
  double frame_width = 0.0;      ///< ScenePane::frame [m]

  Plane plane() const { return Plane::fromPointNormal(centroid, normal); }
  /// Corners in the world, in the order of `polygon` [m].
  std::vector<Eigen::Vector3d> cornersWorld() const { return plane_frame.to3d(polygon); }
  /// The frame band as convex quadrilaterals in the pane's plane, one per edge (inner edge i→i+1, then
  /// the outer edge back), in the world [m]. Each is extruded ±kPaneFrameDepth/2 along the normal to
  /// form the opaque frame. Empty when the frame width is 0.
  std::vector<std::array<Eigen::Vector3d, 4>> frameQuads() const;
};

/// Validates one pane and derives its geometry. Throws glassnav::Error with a message relative to the
/// pane (`corners: not coplanar (0.07 m off)`, `frame: must be finite and >= 0 m (got -1)`).
PaneGeometry paneGeometry(const ScenePane& pane);

/// A scene: what the simulated camera renders and the simulated vehicle flies in.
struct Scene {
  std::string name;                                                              ///< scene name (free text)
  Eigen::AlignedBox3d bounds{Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()};  ///< flyable volume [m]
  std::vector<SceneBox> boxes;                                                   ///< opaque boxes
  std::vector<ScenePane> panes;                     ///< glass panes and openings; pane i has mask label i + 1
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< start position, inside bounds [m]
  std::vector<Eigen::Vector3d> goals;               ///< goals visited in order, inside bounds [m]

  /// Throws glassnav::Error naming the JSON path of the first invalid value (`boxes[3].max: ...`).
  void validate() const;
  /// paneGeometry() of every pane, in order (index i ↔ label i + 1).
  std::vector<PaneGeometry> paneGeometries() const;
};

/// Parses and validates a scene from JSON text. `source` prefixes every error message (a file name).
Scene parseScene(const std::string& json_text, const std::string& source = "<scene>");
/// Reads and validates a scene file. Errors name the file: `scene.json: bounds: missing required key`.
Scene loadScene(const std::filesystem::path& file);
/// The scene as JSON text in the schema of docs/SCENES.md (parseScene(sceneToJson(s)) == s).
std::string sceneToJson(const Scene& scene);
/// Writes sceneToJson() to `file`; throws glassnav::Error if it cannot be written.
void saveScene(const Scene& scene, const std::filesystem::path& file);

}  // namespace glassnav
