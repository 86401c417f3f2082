#pragma once
/// @file
/// Ray casting against a Scene: opaque solids (boxes and the pieces of pane frames) and panes (glass or
/// openings, zero thickness). Used by the simulated RGB-D camera and by whoever needs a line of sight.
///
/// Rays are `origin + t·direction`; `direction` need not be unit length, t is in units of |direction|
/// (the camera uses directions with optical-axis component 1, so t is the depth z).

#include "glassnav/geometry/plane.hpp"
#include "glassnav/io/scene.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <limits>
#include <optional>
#include <vector>

namespace glassnav {

/// What an opaque ray hit.
enum class SurfaceKind { None, Box, Frame };

/// A convex opaque solid with 6 faces and 8 vertices: a scene box, or a piece of a pane frame band
/// extruded ±kPaneFrameDepth/2 along the pane normal. Vertices 0–3 and 4–7 are two opposite quads with
/// edges (i, i+1 mod 4) and (i, i+4), so its silhouette can be clipped and projected.
struct ConvexSolid {
  std::array<Eigen::Vector3d, 6> normals;   ///< outward unit face normals [-]
  std::array<double, 6> offsets{};          ///< inside ⇔ normals[i]·x + offsets[i] ≤ 0 for all i [m]
  std::array<Eigen::Vector3d, 8> vertices;  ///< corners [m]
  Eigen::AlignedBox3d aabb;                 ///< world bounds [m]
  bool axis_aligned = false;                ///< true: equals `aabb` (fast slab test)
  SurfaceKind kind = SurfaceKind::Box;
  int index = -1;  ///< box index (Box) or pane index (Frame) in the scene
  Eigen::Vector3d color = Eigen::Vector3d::Constant(0.7);  ///< RGB in [0, 1] [-]
};

/// A pane prepared for ray casting: its plane and its convex polygon as 2D half-planes.
struct PanePrimitive {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< unit normal [-]
  double offset = 0.0;                                ///< plane n·x + offset = 0 [m]
  PlaneFrame plane_frame;                             ///< 2D frame of the polygon
  /// Edge half-planes in plane_frame: inside ⇔ a·x + b·y + c ≥ -eps for every (a, b, c) [m].
  std::vector<Eigen::Vector3d> edges;
  std::vector<Eigen::Vector3d> vertices;  ///< corners in the world [m]
  Eigen::AlignedBox3d aabb;               ///< world bounds [m]
  bool glass = true;                      ///< ScenePane::glass
  double confidence = 0.9;                ///< ScenePane::confidence [-]
  int index = -1;                         ///< pane index in the scene (label index + 1)

  /// True when the in-plane point with 2D coordinates (x, y) lies in the polygon (boundary included).
  bool contains2d(double x, double y) const {
    for (const auto& e : edges)
      if (e.x() * x + e.y() * y + e.z() < -1e-12) return false;
    return true;
  }
};

/// The nearest opaque surface along a ray.
struct OpaqueHit {
  double t = std::numeric_limits<double>::infinity();  ///< ray parameter of the hit
  SurfaceKind kind = SurfaceKind::None;                ///< None: nothing within t_max
  int solid = -1;                                      ///< index into SceneRaycaster::solids()
  int face = -1;                                       ///< face index of the solid (normals[face])
  bool hit() const { return kind != SurfaceKind::None; }
};

/// The nearest pane crossing along a ray.
struct PaneHit {
  double t = 0.0;  ///< ray parameter of the crossing
  int pane = -1;   ///< index into SceneRaycaster::panes() (= scene pane index)
};

/// Ray–solid intersection: entering parameter in [t_min, t_max) and the entering face, or nothing. A ray
/// starting inside the solid hits it at t_min (a blocked sensor), face −1.
inline bool intersectSolid(const ConvexSolid& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                           double t_min, double t_max, double& t_hit, int& face) {
  double t_enter = -std::numeric_limits<double>::infinity();
  double t_exit = std::numeric_limits<double>::infinity();
  int enter_face = -1;
  for (int i = 0; i < 6; ++i) {
    const double denom = s.normals[i].dot(d);
    const double dist = s.normals[i].dot(o) + s.offsets[i];  // > 0: outside this face
    if (denom == 0.0) {
      if (dist > 0) return false;
      continue;
    }
    const double t = -dist / denom;
    if (denom < 0) {
      if (t > t_enter) t_enter = t, enter_face = i;
    } else if (t < t_exit) {
      t_exit = t;
    }
  }
  if (t_enter > t_exit || t_exit < t_min) return false;
  if (t_enter < t_min) {
    t_enter = t_min;
    enter_face = -1;
  }
  if (!(t_enter < t_max)) return false;
  t_hit = t_enter;
  face = enter_face;
  return true;
}

/// Scene geometry prepared for ray casting. Brute force over bounding boxes: fine for single rays; the
/// camera bins primitives into image tiles instead (see RgbdCamera).
class SceneRaycaster {
 public:
  /// Validates the scene (glassnav::Error) and builds its solids and panes.
  explicit SceneRaycaster(const Scene& scene);

  /// Nearest opaque surface with t in [t_min, t_max).
  OpaqueHit castOpaque(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min = 0.0,
                       double t_max = std::numeric_limits<double>::infinity()) const;
  /// Nearest pane (glass or opening) crossed with t in (t_min, t_max).
  std::optional<PaneHit> castPane(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  double t_min = 0.0,
                                  double t_max = std::numeric_limits<double>::infinity()) const;
  /// Ray parameter where the ray crosses `pane` inside its polygon, if it does with t in (t_min, t_max).
  static std::optional<double> intersectPane(const PanePrimitive& pane, const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction, double t_min, double t_max);

  const std::vector<ConvexSolid>& solids() const { return solids_; }
  const std::vector<PanePrimitive>& panes() const { return panes_; }
  /// Outward unit normal of the face a hit entered; −direction for a ray that started inside.
  Eigen::Vector3d hitNormal(const OpaqueHit& hit, const Eigen::Vector3d& direction) const;

 private:
  std::vector<ConvexSolid> solids_;
  std::vector<PanePrimitive> panes_;
};

/// The opaque solid of an axis-aligned box.
ConvexSolid makeBoxSolid(const Eigen::Vector3d& min, const Eigen::Vector3d& max);
/// The opaque solid of a convex planar quad (in order) extruded ±half_depth along `normal` [m].
ConvexSolid makeQuadPrism(const std::array<Eigen::Vector3d, 4>& quad, const Eigen::Vector3d& normal,
                          double half_depth);

}  // namespace glassnav
