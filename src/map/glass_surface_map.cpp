// GlassSurfaceMap: association (τ_n, τ_c, IoU τ_i, overlap share of partial views) and update (eq:union).
#include "glassnav/map/glass_surface_map.hpp"

#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon_ops.hpp"
#include "glassnav/geometry/ransac.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

void GlassSurfaceMapConfig::validate() const {
  require(normal_threshold > 0 && normal_threshold <= M_PI / 2, "GlassSurfaceMapConfig.normal_threshold",
          normal_threshold, "must be in (0, pi/2] rad");
  require(std::isfinite(centroid_threshold) && centroid_threshold > 0,
          "GlassSurfaceMapConfig.centroid_threshold", centroid_threshold, "must be > 0 m");
  require(iou_threshold > 0 && iou_threshold <= 1, "GlassSurfaceMapConfig.iou_threshold", iou_threshold,
          "must be in (0, 1]");
  require(partial_overlap_threshold > 0 && partial_overlap_threshold <= 1,
          "GlassSurfaceMapConfig.partial_overlap_threshold", partial_overlap_threshold, "must be in (0, 1]");
  require(std::isfinite(resolution) && resolution > 0, "GlassSurfaceMapConfig.resolution", resolution,
          "must be > 0 m");
  require(std::isfinite(duplicate_plane_distance) && duplicate_plane_distance >= 0,
          "GlassSurfaceMapConfig.duplicate_plane_distance", duplicate_plane_distance, "must be >= 0 m");
}

const char* toString(AssociationKind kind) {
  return kind == AssociationKind::Created ? "created" : "updated";
}

namespace {

struct Bounds {
  Eigen::Vector2d lo, hi;
  bool overlaps(const Bounds& o) const {
    return lo.x() <= o.hi.x() && o.lo.x() <= hi.x() && lo.y() <= o.hi.y() && o.lo.y() <= hi.y();
  }
};

Bounds bounds(const Polygon2& p) {
  const Eigen::AlignedBox2d box = boundingBox(p);
  return Bounds{box.min(), box.max()};
}

// area(a ∩ b) without the Boolean backend whenever one side is convex (detections are convex hulls).
double overlapArea(const Polygon2& a, const Polygon2& b) {
  if (isConvex(a)) return area(clipConvex(b, a));
  if (isConvex(b)) return area(clipConvex(a, b));
  return intersectionArea(a, b);
}

Polygon2 projectTo(const PlaneFrame& frame, const std::vector<Eigen::Vector3d>& world) {
  Polygon2 out;
  out.reserve(world.size());
  for (const auto& p : world) out.push_back(frame.to2d(p));
  return counterClockwise(std::move(out));
}

// Areas of an outline (world vertices) projected onto a surface's plane, of the surface, and of their
// intersection there; nullopt when they do not overlap.
struct PlaneOverlap {
  double inter, a_outline, a_surface;  // [m²]
};
std::optional<PlaneOverlap> overlapOnPlane(const GlassSurface& g, const std::vector<Eigen::Vector3d>& world) {
  const Polygon2 p = projectTo(g.frame, world);
  if (isDegenerate(p) || !bounds(p).overlaps(bounds(g.polygon))) return std::nullopt;
  const double inter = overlapArea(p, g.polygon);
  if (!(inter > 0)) return std::nullopt;
  return PlaneOverlap{inter, area(p), area(g.polygon)};
}

void checkDetection(const GlassSurface& d) {
  if (!d.centroid.allFinite() || !d.normal.allFinite() || !(d.normal.norm() > 0.5))
    fail("GlassSurfaceMap::integrate: detection centroid/normal must be finite with a unit normal (centroid ",
         d.centroid.transpose(), ", normal ", d.normal.transpose(), ")");
  if (!d.frame.origin.allFinite() || !d.frame.u.allFinite() || !d.frame.v.allFinite())
    fail("GlassSurfaceMap::integrate: detection plane frame is not finite");
  for (const auto& q : d.polygon)
    if (!q.allFinite()) fail("GlassSurfaceMap::integrate: detection polygon has a non-finite vertex");
  if (isDegenerate(d.polygon))
    fail("GlassSurfaceMap::integrate: detection polygon is degenerate (", d.polygon.size(),
         " vertices, area ", area(d.polygon), " m^2)");
}

}  // namespace

GlassSurfaceMap::GlassSurfaceMap(GlassSurfaceMapConfig config) : config_(config) {
  config_.validate();
}

IntegrationResult GlassSurfaceMap::integrate(const GlassSurface& detection) {
  checkDetection(detection);
  ++stats_.integrated;
  const std::vector<Eigen::Vector3d> world_i = detection.polygonWorld();
  IntegrationResult best;
  double best_score = -1.0;
  bool best_by_share = false;
  for (std::size_t j = 0; j < surfaces_.size(); ++j) {
    const GlassSurface& g = surfaces_[j];
    if (unsignedAngle(detection.normal, g.normal) > config_.normal_threshold) continue;
    if ((detection.centroid - g.centroid).norm() > config_.centroid_threshold) continue;
    ++best.candidates;
    // ʲP_i: the detection's polygon on G_j's plane.
    const auto o = overlapOnPlane(g, world_i);
    if (!o) continue;
    const double inter = o->inter, a_i = o->a_outline, a_j = o->a_surface;
    const double iou = std::clamp(inter / (a_i + a_j - inter), 0.0, 1.0);
    double share = 0.0;
    if (detection.truncated) share = inter / a_i;
    if (extra_[j].partial) share = std::max(share, inter / a_j);
    share = std::min(share, 1.0);
    const bool by_iou = iou >= config_.iou_threshold;
    const bool by_share = share >= config_.partial_overlap_threshold;
    if (!by_iou && !by_share) continue;
    const double score = std::max(iou, share);
    if (score > best_score) {
      best_score = score;
      best.id = static_cast<int>(j);
      best.iou = iou;
      best.overlap_share = share;
      best_by_share = !by_iou;
    }
  }
  if (best.id >= 0) {
    best.kind = AssociationKind::Updated;
    update(static_cast<std::size_t>(best.id), detection);
    ++stats_.updated;
    if (best_by_share) ++stats_.updated_by_overlap;
    resolveDuplicates(static_cast<std::size_t>(best.id));
    return best;
  }
  GlassSurface s = detection;
  s.id = static_cast<int>(surfaces_.size());
  s.state = SurfaceState::Potential;
  s.observations = 1;
  s.truncated = false;
  s.polygon = counterClockwise(s.polygon);
  s.cloud = samplePolygonCloud(s.frame, s.polygon, config_.resolution);
  surfaces_.push_back(std::move(s));
  extra_.push_back({detection.truncated, std::nullopt});
  ++stats_.created;
  resolveDuplicates(surfaces_.size() - 1);
  best.kind = AssociationKind::Created;
  best.id = surfaces_.back().id;
  best.iou = 0.0;
  best.overlap_share = 0.0;
  return best;
}

std::vector<IntegrationResult> GlassSurfaceMap::integrate(const std::vector<GlassSurface>& detections) {
  std::vector<IntegrationResult> out;
  out.reserve(detections.size());
  for (const auto& d : detections) out.push_back(integrate(d));
  return out;
}

void GlassSurfaceMap::update(std::size_t k, const GlassSurface& detection) {
  GlassSurface& g = surfaces_[k];
  Extra& extra = extra_[k];
  std::vector<Eigen::Vector3d> world_i = detection.polygonWorld();
  const std::vector<Eigen::Vector3d> world_k = g.polygonWorld();
  if (extra.contact) {
    // A touch fixed the plane's offset; vision's offset (it sees the frame, not the glass) would only
    // tilt the refit, so the detection is moved onto the surface's plane before it.
    const Eigen::Vector3d shift = g.normal.dot(g.centroid - detection.centroid) * g.normal;
    for (auto& p : world_i) p += shift;
  }
  // π_k': least squares through the vertices of P_i and P_k.
  std::vector<Eigen::Vector3d> pts = world_i;
  pts.insert(pts.end(), world_k.begin(), world_k.end());
  const PlaneFit fit = fitPlaneLeastSquares(pts);
  // Outlines stacked along their normal further apart than they are wide (panes one behind the other,
  // both within τ_c) make the least-squares plane stand *across* them, where both project to segments.
  // A refit beyond τ_n from the surface is such a plane: keep the surface's normal through the mean.
  const bool refit = fit.ok() && unsignedAngle(fit.plane.normal, g.normal) <= config_.normal_threshold;
  Eigen::Vector3d normal = refit ? fit.plane.normal : g.normal;
  if (normal.dot(g.normal) < 0) normal = -normal;  // the sign of the first observation
  Eigen::Vector3d point = g.centroid;
  if (refit) {
    point = -fit.plane.offset * fit.plane.normal;
  } else if (fit.ok()) {
    point = Eigen::Vector3d::Zero();
    for (const auto& p : pts) point += p;
    point /= static_cast<double>(pts.size());
  }
  if (extra.contact) point = *extra.contact;  // a touch fixed where the glass is
  PlaneFrame frame = PlaneFrame::fromPlane(Plane::fromPointNormal(point, normal), g.centroid);
  // eq:union on the new plane, simplified at the map resolution.
  Polygon2 poly = polygonUnion(projectTo(frame, world_i), projectTo(frame, world_k));
  // Nearly collinear vertices (the seams of a union) go first, so that merging vertices closer than the
  // resolution cannot drop a corner next to a seam.
  poly = counterClockwise(simplify(simplify(poly, 0.1 * config_.resolution), config_.resolution));
  if (isDegenerate(poly)) {
    // Never replace a valid outline by a degenerate one; the observation still counts.
    ++g.observations;
    g.confidence = std::max(g.confidence, detection.confidence);
    extra.partial = extra.partial && detection.truncated;
    return;
  }
  const Eigen::Vector2d c2 = areaCentroid(poly);
  frame.origin = frame.to3d(c2);
  for (auto& q : poly) q -= c2;
  g.frame = frame;
  g.centroid = frame.origin;
  g.normal = frame.normal;
  g.polygon = std::move(poly);
  g.cloud = samplePolygonCloud(g.frame, g.polygon, config_.resolution);
  g.support_points = detection.support_points;
  ++g.observations;
  g.confidence = std::max(g.confidence, detection.confidence);
  extra.partial = extra.partial && detection.truncated;
}

void GlassSurfaceMap::checkId(int id, const char* what) const {
  if (!contains(id))
    fail("GlassSurfaceMap::", what, ": no surface with id ", id, " (the map has ", size(), ")");
}

void GlassSurfaceMap::confirm(int id, const Eigen::Vector3d& contact_point) {
  checkId(id, "confirm");
  if (!contact_point.allFinite())
    fail("GlassSurfaceMap::confirm: contact point of surface ", id, " is not finite (",
         contact_point.transpose(), ")");
  GlassSurface& g = surfaces_[static_cast<std::size_t>(id)];
  const Eigen::Vector3d shift = g.normal.dot(contact_point - g.centroid) * g.normal;
  g.centroid += shift;
  g.frame.origin += shift;
  for (auto& p : g.cloud) p += shift;
  g.state = SurfaceState::Confirmed;
  extra_[static_cast<std::size_t>(id)].contact = contact_point;
  resolveDuplicates(static_cast<std::size_t>(id));
}

void GlassSurfaceMap::invalidate(int id) {
  checkId(id, "invalidate");
  surfaces_[static_cast<std::size_t>(id)].state = SurfaceState::Invalidated;
  resolveDuplicates(static_cast<std::size_t>(id));
}

bool GlassSurfaceMap::isDuplicate(const GlassSurface& potential, const GlassSurface& touched) const {
  if (unsignedAngle(potential.normal, touched.normal) > config_.normal_threshold) return false;
  if (std::abs(touched.normal.dot(potential.centroid - touched.centroid)) > config_.duplicate_plane_distance)
    return false;
  const auto o = overlapOnPlane(touched, potential.polygonWorld());
  if (!o) return false;
  // The association test without τ_c: the share is that of the smaller outline (either may be the part).
  return o->inter / (o->a_outline + o->a_surface - o->inter) >= config_.iou_threshold ||
         o->inter / std::min(o->a_outline, o->a_surface) >= config_.partial_overlap_threshold;
}

void GlassSurfaceMap::resolveDuplicates(std::size_t k) {
  // A wide pane seen in parts farther apart than τ_c starts several surfaces that grow over each other;
  // association never merges them afterwards. A touch decides the pane, so its outcome is copied onto
  // the potential duplicates (touched → potential only, so this terminates). Unresolved surfaces neither
  // give nor take an outcome: they still need a touch.
  const auto touched = [](SurfaceState s) {
    return s == SurfaceState::Confirmed || s == SurfaceState::Invalidated;
  };
  const auto adopt = [this](std::size_t p, std::size_t t) {
    ++stats_.duplicates_resolved;
    const GlassSurface& from = surfaces_[t];
    if (from.state == SurfaceState::Confirmed)
      confirm(static_cast<int>(p), from.plane().project(surfaces_[p].centroid));
    else
      invalidate(static_cast<int>(p));
  };
  if (surfaces_[k].state == SurfaceState::Potential) {
    for (std::size_t j = 0; j < surfaces_.size(); ++j)
      if (j != k && touched(surfaces_[j].state) && isDuplicate(surfaces_[k], surfaces_[j])) {
        adopt(k, j);
        return;
      }
    return;
  }
  if (!touched(surfaces_[k].state)) return;
  for (std::size_t j = 0; j < surfaces_.size(); ++j)
    if (j != k && surfaces_[j].state == SurfaceState::Potential && isDuplicate(surfaces_[j], surfaces_[k]))
      adopt(j, k);
}

std::vector<int> GlassSurfaceMap::lyingOn(int id) const {
  checkId(id, "lyingOn");
  std::vector<int> out;
  const GlassSurface& target = surfaces_[static_cast<std::size_t>(id)];
  for (const GlassSurface& s : surfaces_)
    if (s.id != id && (s.state == SurfaceState::Potential || s.state == SurfaceState::Unresolved) &&
        isDuplicate(s, target))
      out.push_back(s.id);
  return out;
}

void GlassSurfaceMap::markUnresolved(int id) {
  checkId(id, "markUnresolved");
  surfaces_[static_cast<std::size_t>(id)].state = SurfaceState::Unresolved;
}

const GlassSurface& GlassSurfaceMap::surface(int id) const {
  checkId(id, "surface");
  return surfaces_[static_cast<std::size_t>(id)];
}

std::vector<const GlassSurface*> GlassSurfaceMap::withState(SurfaceState state) const {
  std::vector<const GlassSurface*> out;
  for (const auto& s : surfaces_)
    if (s.state == state) out.push_back(&s);
  return out;
}

std::optional<Eigen::Vector3d> GlassSurfaceMap::contactPoint(int id) const {
  checkId(id, "contactPoint");
  return extra_[static_cast<std::size_t>(id)].contact;
}

bool GlassSurfaceMap::isPartial(int id) const {
  checkId(id, "isPartial");
  return extra_[static_cast<std::size_t>(id)].partial;
}

}  // namespace glassnav
