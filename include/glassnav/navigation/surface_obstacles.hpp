#pragma once
/// @file
/// A CollisionChecker that adds glass surfaces to a base checker as obstacles: the vehicle centred at p
/// collides with a surface when p lies within `clearance` of the surface's 3D polygon. The navigator
/// plans on it to treat chosen surfaces (unreachable ones, detours, every potential surface for the
/// non-contact policy, unresolved ones while the contact sensor is faulted) as walls without writing
/// them into the volumetric map, so that a later touch or invalidation can lift them again.

#include "glassnav/geometry/glass_surface.hpp"
#include "glassnav/planning/collision_checker.hpp"
#include "glassnav/planning/min_snap.hpp"

#include <optional>
#include <vector>

namespace glassnav {

/// Base checker ∪ a list of glass polygons grown by a clearance. Keeps `base` by reference (it must
/// outlive this object and may change between calls, e.g. a growing VolumetricMap).
class SurfaceObstacles : public CollisionChecker {
 public:
  /// `clearance` [m] ≥ 0: distance from a polygon below which the vehicle centre is not free (the
  /// safety sphere plus a margin). Throws glassnav::Error for a negative or non-finite clearance.
  SurfaceObstacles(const CollisionChecker& base, double clearance);

  /// Removes every surface obstacle.
  void clear();
  /// Adds `surface` as an obstacle (its polygon in its frame; state and cloud are ignored). Throws
  /// glassnav::Error for a degenerate polygon or a non-finite frame.
  void add(const GlassSurface& surface);
  /// Number of surface obstacles [-].
  size_t size() const { return obstacles_.size(); }
  /// Ids of the surface obstacles, in the order they were added.
  std::vector<int> ids() const;
  /// True when a surface with `id` is an obstacle here.
  bool containsId(int id) const;

  /// Distance from `p` to the nearest surface polygon [m] (+∞ without surfaces).
  double surfaceDistance(const Eigen::Vector3d& p) const;
  /// True when `p` is within the clearance of a surface polygon.
  bool blockedBySurface(const Eigen::Vector3d& p) const;

  /// Shrinks the region offered to the planner (bounds()) by `margin` [m] ≥ 0 on every side, while
  /// isFree() still accepts the base bounds: A* then keeps that far from the boundary, so a smooth
  /// trajectory through its waypoints does not overshoot out of the bounds. 0 turns it off. (The
  /// navigator's MotionPlanner applies its margin with a BoundsMarginChecker instead, over any checker.)
  void setBoundsMargin(double margin);
  double boundsMargin() const { return bounds_margin_; }

  bool isFree(const Eigen::Vector3d& p) const override;
  /// The base checker's segment test, and every sample (spaced `step`) at least clearance + step/2
  /// from each polygon: the distance changes no faster than the position, so the whole segment is
  /// free wherever the samples say so (a chord that passes is free at every point isFree() is asked).
  bool isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) const override;
  /// The base bounds, shrunk by the bounds margin where they are finite.
  AxisAlignedBox bounds() const override;

  const CollisionChecker& base() const { return base_; }
  double clearance() const { return clearance_; }

 private:
  struct Obstacle {
    int id = -1;
    PlaneFrame frame;
    Polygon2 polygon;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // bounding sphere of the polygon [m]
    double radius = 0.0;                               // [m]
  };
  double distanceTo(const Obstacle& o, const Eigen::Vector3d& p) const;

  const CollisionChecker& base_;
  double clearance_;
  double bounds_margin_ = 0.0;
  std::vector<Obstacle> obstacles_;
};

/// Distance from `p` to the 3D polygon `polygon` lying in `frame` [m]: the plane distance combined with
/// the in-plane distance to the polygon (0 inside it).
double distanceToSurfacePolygon(const PlaneFrame& frame, const Polygon2& polygon, const Eigen::Vector3d& p);

/// distanceToSurfacePolygon(frame, polygon, p) < d, without the in-plane distance when the plane
/// distance alone is at least d (hypot never falls below either side, so the answer is the same).
bool nearerThanSurfacePolygon(const PlaneFrame& frame, const Polygon2& polygon, const Eigen::Vector3d& p,
                              double d);

/// Where a trajectory first comes within a clearance of a surface polygon.
struct SurfaceApproach {
  int surface_id = -1;    ///< GlassSurface::id
  double time = 0.0;      ///< trajectory time of the first such sample [s]
  double distance = 0.0;  ///< distance of that sample from the polygon [m]
};

/// The first sample (every `interval` [s] from `t_begin` [s], and the end) of `trajectory` closer than
/// `clearance` [m] to one of the polygons of `surfaces`. The safety check (findFirstGlassCrossing) finds
/// plane crossings inside the polygon grown by the vehicle radius; a path that passes a pane's edge
/// obliquely, or runs alongside it, comes closer than that without such a crossing: this finds it.
/// With `not_closer_than_start`, a surface the trajectory starts within the clearance of only counts
/// where the trajectory comes closer to it than at `t_begin` (a vehicle already there may leave).
std::optional<SurfaceApproach> firstSurfaceApproach(const MinSnapTrajectory& trajectory,
                                                    const std::vector<GlassSurface>& surfaces,
                                                    double clearance, double interval, double t_begin = 0.0,
                                                    bool not_closer_than_start = false);

}  // namespace glassnav
