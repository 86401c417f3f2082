#pragma once
/// @file
/// GlassSurfaceMap: the update part of alg:window_detection (subsec:glass_update, eq:union). Fuses
/// single-frame detections G_i into the list 𝒢 of glass surfaces with stable ids and the touch life cycle
/// of subsec:touch_action (potential → confirmed / invalidated / unresolved).
///
/// Association of a detection G_i with each G_j: unsigned normal angle > τ_n or centroid distance > τ_c →
/// different surfaces; otherwise P_i is projected onto G_j's plane and scored by 2D IoU (convex clipping,
/// no Boolean backend). A partial view (a detection whose mask was cut by the image border, or a surface
/// seen only in such views) is also scored by the share of its own area that overlaps, so that a thin
/// strip of a known pane updates it instead of starting a duplicate. The best-scoring k is updated if
/// its IoU ≥ τ_i or its overlap share ≥ partial_overlap_threshold; otherwise G_i becomes a new surface.
///
/// Update of G_k: plane refitted (least squares) on the vertices of P_i ∪ P_k, both projected onto it and
/// united (glassnav::polygonUnion, the only Boolean operation, run only on accept), simplified at the map
/// resolution; centroid (area centroid) and cloud recomputed. The stored normal keeps the sign of the
/// first observation.
///
/// Beyond the paper: a wide pane seen in parts farther apart than τ_c becomes several surfaces that later
/// grow over each other. When a surface is confirmed or invalidated, every potential surface lying on it
/// (GlassSurfaceMapConfig::duplicate_*) takes the same outcome, so the pane is touched once.

#include "glassnav/geometry/glass_surface.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <vector>

namespace glassnav {

/// Parameters of GlassSurfaceMap (paper tab:params).
struct GlassSurfaceMapConfig {
  double normal_threshold = 0.65;   ///< τ_n: larger unsigned normal angle → different surfaces [rad]
  double centroid_threshold = 1.0;  ///< τ_c: larger centroid distance → different surfaces [m]
  double iou_threshold = 0.1;       ///< τ_i: smaller best IoU → a new surface [-]
  /// A partial view whose overlapping share of its own area reaches this updates the surface even when
  /// its IoU is below τ_i [-].
  double partial_overlap_threshold = 0.5;
  double resolution = 0.1;  ///< map resolution: simplification tolerance of P_k and spacing of C_k [m]
  /// Beyond the paper: a potential surface that passes the association test with a touched one except
  /// for τ_c (normals within τ_n, IoU ≥ τ_i or overlap share ≥ partial_overlap_threshold) and whose
  /// centroid lies this close to its plane is the same pane seen as a second surface: it takes the
  /// touched one's outcome [m].
  double duplicate_plane_distance = 0.15;

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// What integrate() did with a detection.
enum class AssociationKind {
  Created,  ///< a new surface
  Updated,  ///< fused into an existing surface
};
const char* toString(AssociationKind kind);

/// Outcome of integrating one detection.
struct IntegrationResult {
  AssociationKind kind = AssociationKind::Created;
  int id = -1;       ///< id of the surface created or updated
  double iou = 0.0;  ///< IoU with the updated surface (0 when created) [-]
  double overlap_share =
      0.0;             ///< share of the partial polygon's area inside the other (0 if none partial) [-]
  int candidates = 0;  ///< surfaces that passed the τ_n and τ_c gates [-]
};

/// Counters of a GlassSurfaceMap.
struct GlassSurfaceMapStats {
  std::size_t integrated = 0;          ///< detections integrated [-]
  std::size_t created = 0;             ///< of which started a surface [-]
  std::size_t updated = 0;             ///< of which updated one [-]
  std::size_t updated_by_overlap = 0;  ///< of the updates, those accepted by overlap share, not IoU [-]
  std::size_t duplicates_resolved = 0;  ///< potential surfaces that took a touched duplicate's outcome [-]
};

/// The incremental glass surface list 𝒢. Ids are 0, 1, 2, … in order of creation and never reused;
/// surfaces are never removed (an invalidated surface stays, so that it keeps absorbing detections of
/// the same opening instead of reappearing as a new potential surface).
class GlassSurfaceMap {
 public:
  /// Validates `config` (glassnav::Error).
  explicit GlassSurfaceMap(GlassSurfaceMapConfig config = {});

  /// Associates and fuses one detection (id and state of the input are ignored). An update never changes
  /// a surface's state: invalidated stays invalidated, confirmed keeps growing (with its plane kept
  /// through the contact point). Throws glassnav::Error for a detection with a non-finite centroid or
  /// normal or a degenerate polygon.
  IntegrationResult integrate(const GlassSurface& detection);
  /// integrate() for each detection of a frame, in order.
  std::vector<IntegrationResult> integrate(const std::vector<GlassSurface>& detections);

  /// A touch made contact at `contact_point` [m] (world): the surface, its cloud and polygon are shifted
  /// along the normal so that the contact point lies on its plane (subsec:touch_action); state Confirmed.
  /// Throws glassnav::Error for an unknown id or a non-finite point.
  void confirm(int id, const Eigen::Vector3d& contact_point);
  /// A touch reached its end without contact: state Invalidated. Throws for an unknown id.
  void invalidate(int id);
  /// A touch could not decide (e.g. the sensor failed): state Unresolved. Throws for an unknown id.
  void markUnresolved(int id);

  /// The surface with `id`; throws glassnav::Error for an unknown id.
  const GlassSurface& surface(int id) const;
  bool contains(int id) const { return id >= 0 && static_cast<std::size_t>(id) < surfaces_.size(); }
  /// All surfaces, index == id.
  const std::vector<GlassSurface>& surfaces() const { return surfaces_; }
  /// Surfaces in `state`, in id order.
  std::vector<const GlassSurface*> withState(SurfaceState state) const;
  std::size_t size() const { return surfaces_.size(); }
  /// The contact point of a confirmed surface, if any. Throws for an unknown id.
  std::optional<Eigen::Vector3d> contactPoint(int id) const;
  /// True while every observation of the surface was a partial (truncated) view. Throws for an unknown id.
  bool isPartial(int id) const;
  /// Potential and unresolved surfaces that lie on surface `id` by the duplicate test
  /// (GlassSurfaceMapConfig::duplicate_*): the same pane seen as a second surface, which a touch of `id`
  /// decides too. Throws for an unknown id.
  std::vector<int> lyingOn(int id) const;

  const GlassSurfaceMapConfig& config() const { return config_; }
  const GlassSurfaceMapStats& stats() const { return stats_; }

 private:
  struct Extra {
    bool partial = false;                    ///< all observations truncated
    std::optional<Eigen::Vector3d> contact;  ///< confirm()'s contact point
  };
  void checkId(int id, const char* what) const;
  void update(std::size_t k, const GlassSurface& detection);
  // Potential surfaces lying on a confirmed or invalidated one (or `k` itself on one) take its outcome.
  void resolveDuplicates(std::size_t k);
  bool isDuplicate(const GlassSurface& potential, const GlassSurface& touched) const;

  GlassSurfaceMapConfig config_;
  std::vector<GlassSurface> surfaces_;
  std::vector<Extra> extra_;
  GlassSurfaceMapStats stats_;
};

}  // namespace glassnav
