#pragma once
/// @file
/// The glass surface data structure G_i of tab:glass_data (c_i, n_i, P_i, C_i), shared by perception
/// (which produces single-frame detections), map (which fuses them) and planning (which touches them).

#include "glassnav/geometry/plane.hpp"
#include "glassnav/geometry/polygon.hpp"

#include <string>
#include <vector>

namespace glassnav {

/// Life cycle of a surface (subsec:touch_action): detected by vision (potential), then touched.
enum class SurfaceState {
  Potential,    ///< seen by vision, not touched yet: an obstacle for the safety check
  Confirmed,    ///< a touch made contact: glass, joins the confirmed-glass layer
  Invalidated,  ///< a touch reached its end without contact: an opening, ignored from now on
  Unresolved    ///< a touch could not decide (sensor fault): an obstacle until resolved
};

const char* toString(SurfaceState state);
/// Parses "potential" | "confirmed" | "invalidated" | "unresolved"; throws glassnav::Error otherwise.
SurfaceState surfaceStateFromString(const std::string& text);

/// One glass surface. The polygon lives in `frame` (whose normal is the surface normal); world-frame
/// quantities are derived from it.
struct GlassSurface {
  int id = -1;                                         ///< stable id in a GlassSurfaceMap; -1 for a detection
  SurfaceState state = SurfaceState::Potential;        ///< see SurfaceState
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< c_i, area centroid of the polygon [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();   ///< n_i, unit; sign of the first observation [-]
  PlaneFrame frame;                                    ///< 2D frame on the surface's plane
  Polygon2 polygon;                                    ///< P_i in `frame`, counter-clockwise [m]
  std::vector<Eigen::Vector3d> cloud;                  ///< C_i, sampled inside the polygon [m]
  int support_points = 0;                              ///< plane-fit inliers (|Q̄_i|) of the last update [-]
  int observations = 1;                                ///< detections fused into this surface [-]
  double confidence = 0.0;                             ///< best segmentation confidence seen [-]
  bool truncated = false;                              ///< detection only: mask touched the image border

  Plane plane() const { return Plane::fromPointNormal(centroid, normal); }
  /// Polygon vertices in the world [m].
  std::vector<Eigen::Vector3d> polygonWorld() const { return frame.to3d(polygon); }
  /// Polygon area [m²].
  double area() const;
  /// Normal flipped, if needed, to point toward `viewpoint` (touch planning, safety check).
  Eigen::Vector3d normalToward(const Eigen::Vector3d& viewpoint) const;
  /// This surface without its point cloud: every other field, for checks that need the outline only
  /// (the safety check, the committed-safe rule) without copying C_i.
  GlassSurface withoutCloud() const;
};

/// Points on a grid of spacing `resolution` [m] inside `polygon` (in `frame`), plus its vertices, so that
/// even a small polygon yields a non-empty cloud. This is samplePointCloud of alg:window_detection.
std::vector<Eigen::Vector3d> samplePolygonCloud(const PlaneFrame& frame, const Polygon2& polygon,
                                                double resolution);

}  // namespace glassnav

#include "glassnav/geometry/detail/glass_surface_impl.hpp"
