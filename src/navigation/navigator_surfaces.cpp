// The navigator's maps and the surface lists its checks use: depth and detections in, confirmed glass
// into the glass layer, the obstacle sets of the policy, and the light surface lists of the safety check
// and the committed-safe rule.
#include "glass_depth_bounds.hpp"
#include "navigator_impl.hpp"

#include <algorithm>

namespace glassnav {

void Navigator::Impl::insertDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera,
                                  const std::vector<GlassInstance>* instances,
                                  const FrameDetections* detections) {
  InsertStats s;
  {
    const ScopedTimer insertion(stats.timing.depth_insertion);
    DepthImageView bounded = depth;
    bounds_pose.reset();
    const bool masks = instances && detections && !instances->empty();
    if (config.safety.enabled && config.safety.glass_bounds_depth && (masks || !smap.surfaces().empty())) {
      const std::vector<GlassSurface> known = knownSurfaces();
      const navigation_detail::GlassDepthBoundsInput in{intrinsics,
                                                        T_world_camera,
                                                        vmap.config().pixel_stride,
                                                        vmap.config().max_range,
                                                        vmap.config().resolution,
                                                        known,
                                                        masks ? instances : nullptr,
                                                        masks ? detections : nullptr};
      if (navigation_detail::glassDepthBounds(in, depth_bounds, depth_known_by) > 0) {
        bounded.clear_limit = depth_bounds.ptr<float>();
        bounds_pose = T_world_camera;
        // Kept for the surfaces a touch may still find open; the others' sets are dropped.
        for (auto it = seen_through.begin(); it != seen_through.end();)
          it = smap.contains(it->first) && blocksTrajectory(smap.surface(it->first).state) &&
                       smap.surface(it->first).state != SurfaceState::Confirmed
                   ? std::next(it)
                   : seen_through.erase(it);
        for (const GlassSurface& g : known)
          if (blocksTrajectory(g.state) && g.state != SurfaceState::Confirmed) seen_through[g.id];
        navigation_detail::collectSeenThrough(in, depth, depth_bounds, depth_known_by,
                                              config.safety.unresolved_pixel_stride,
                                              config.safety.seen_through_depth,
                                              static_cast<std::size_t>(config.safety.seen_through_max_voxels),
                                              seen_through);
      }
    }
    s = vmap.insertDepth(bounded, intrinsics, T_world_camera);
    stats.glass_bounded_readings += s.bounded;
  }
  // The frame of a confirmed pane may be mapped only now (it was outside the image at the touch).
  if (s.changed_voxels > 0 && config.confirmed_glass_extension > 0)
    for (const GlassSurface* g : smap.withState(SurfaceState::Confirmed)) extendToFrame(*g);
}

void Navigator::Impl::integrateDetections(const std::vector<GlassSurface>& detections) {
  if (detections.empty()) return;
  {
    const ScopedTimer fusion(stats.timing.surface_map);
    smap.integrate(detections);
  }
  ++surface_version;
  refreshConfirmedGlass();
}

bool Navigator::Impl::actionable(const GlassSurface& s) const {
  return blocksTrajectory(s.state) && (s.observations >= config.min_observations || sightings_acted_on) &&
         !isDegenerate(s.polygon);
}

bool Navigator::Impl::keepsSightings() const {
  return config.safety.enabled && safety.keepsOrigin();
}

bool Navigator::Impl::sighting(const GlassSurface& s) const {
  return blocksTrajectory(s.state) && s.observations < config.min_observations && !sightings_acted_on &&
         !isDegenerate(s.polygon);
}

ObstacleSet Navigator::Impl::obstacleIds() const {
  ObstacleSet ids;
  const bool all = !policy->touches() || faulted();
  const bool sightings = keepsSightings();
  for (const GlassSurface& s : smap.surfaces()) {
    // A pane seen too few times to be touched is avoided: the committed-safe rule keeps clear of it, and a
    // plan through it would have no verified backup (and the vehicle dither in front of it).
    if (sightings && sighting(s)) {
      ids.insert(s.id);
      continue;
    }
    if (!actionable(s)) continue;
    if (all || unreachable.count(s.id) || detoured.count(s.id)) ids.insert(s.id);
  }
  return ids;
}

ObstacleSet Navigator::Impl::withAllActionable(ObstacleSet ids) const {
  for (const GlassSurface& s : smap.surfaces())
    if (actionable(s)) ids.insert(s.id);
  return ids;
}

ObstacleSet Navigator::Impl::withConfirmed(ObstacleSet ids) const {
  if (!config.safety.enabled) return ids;
  for (const GlassSurface& s : smap.surfaces())
    if (s.state == SurfaceState::Confirmed && !isDegenerate(s.polygon)) ids.insert(s.id);
  return ids;
}

ObstacleSet Navigator::Impl::withoutSurfacesAt(ObstacleSet ids, const Eigen::Vector3d& position) const {
  for (auto it = ids.begin(); it != ids.end();) {
    const GlassSurface& s = smap.surface(*it);
    if (distanceToSurfacePolygon(s.frame, framedPolygon(s), position) < planning.clearance())
      it = ids.erase(it);
    else
      ++it;
  }
  return ids;
}

std::vector<GlassSurface> Navigator::Impl::safetyList(const ObstacleSet& exclude) const {
  std::vector<GlassSurface> out;
  for (const GlassSurface& s : smap.surfaces()) {
    if (!actionable(s) || exclude.count(s.id)) continue;
    GlassSurface light = s.withoutCloud();
    light.polygon = framedPolygon(s);
    out.push_back(std::move(light));
  }
  return out;
}

namespace {

// Every voxel centre the march to the frame (VolumetricMap::framedPolygon, extendGlassToFrame) can probe
// lies in this box: the polygon's in-plane box grown by the march's reach.
Eigen::AlignedBox3d marchBox(const GlassSurface& s, double reach) {
  const Eigen::AlignedBox2d box2 = boundingBox(s.polygon);
  Eigen::Vector2d lo = box2.min(), hi = box2.max();
  lo.array() -= reach;
  hi.array() += reach;
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector2d& q : {lo, Eigen::Vector2d(hi.x(), lo.y()), hi, Eigen::Vector2d(lo.x(), hi.y())})
    box.extend(s.frame.to3d(q));
  return box;
}

bool sameGeometry(const GlassSurface& s, const Polygon2& polygon, const PlaneFrame& frame) {
  return s.polygon == polygon && s.frame.origin == frame.origin && s.frame.u == frame.u &&
         s.frame.v == frame.v && s.frame.normal == frame.normal;
}

}  // namespace

const Polygon2& Navigator::Impl::framedPolygon(const GlassSurface& s) const {
  Framed& f = framed[s.id];
  if (f.observations == s.observations && f.map_version == mapVersion()) return f.polygon;
  const double reach = config.confirmed_glass_extension;
  if (f.observations == s.observations && f.stamp >= 0 && !s.polygon.empty() &&
      sameGeometry(s, f.source, f.frame) && !vmap.changedSince(f.stamp, marchBox(s, reach))) {
    f.map_version = mapVersion();  // the march would meet the same voxels
    f.stamp = vmap.changeStamp();
    return f.polygon;
  }
  f.polygon = vmap.framedPolygon(s, reach);
  f.map_version = mapVersion();
  f.observations = s.observations;
  f.stamp = vmap.changeStamp();
  f.source = s.polygon;
  f.frame = s.frame;
  return f.polygon;
}

std::vector<GlassSurface> Navigator::Impl::ruleSurfaces(const Eigen::Vector3d& position,
                                                        const Exemption& exemption) const {
  const int keep = exemption.id;
  std::vector<GlassSurface> out;
  // A second surface of the touch target's pane is the target too: the tips meet their common plane
  // first, and keeping clear of it would stop every touch of either short of the plane.
  const std::vector<int> same =
      keep >= 0 && !exemption.line && smap.contains(keep) ? smap.lyingOn(keep) : std::vector<int>{};
  for (const GlassSurface& s : smap.surfaces()) {
    if (std::find(same.begin(), same.end(), s.id) != same.end()) continue;
    // Every blocking surface seen at least once: a pane seen once is not yet acted on (obstacleIds
    // avoids it), but where the vehicle could be before it could stop must stay clear of it.
    const bool kept = keepsSightings() ? blocksTrajectory(s.state) || s.state == SurfaceState::Confirmed
                                       : actionable(s) || s.state == SurfaceState::Confirmed;
    if (!kept || isDegenerate(s.polygon)) continue;
    GlassSurface light = s.withoutCloud();
    light.polygon = framedPolygon(s);
    // Without an origin a surface the vehicle is already within the radius of is left out (it may only
    // leave); with one, the rule itself lets a check that starts near a surface only leave it. The touch
    // target stays: the rule exempts it, and what lies across its plane, itself.
    if (!safety.keepsOrigin() && s.id != keep &&
        distanceToSurfacePolygon(light.frame, light.polygon, position) < config.planning.vehicle_radius)
      continue;
    out.push_back(std::move(light));
  }
  return out;
}

bool Navigator::Impl::behindGlass(const Eigen::Vector3d& p) const {
  if (!bounds_pose || depth_bounds.empty()) return false;
  const Eigen::Vector3d c = bounds_pose->inverse() * p;
  const std::optional<Eigen::Vector2d> px = c.z() > 0 ? intrinsics.project(c) : std::nullopt;
  if (!px) return false;
  // The pixel at the map's stride nearest to p's projection: only those carry a bound.
  const int step = std::max(1, vmap.config().pixel_stride);
  const int u = static_cast<int>(std::lround(px->x() / step)) * step;
  const int v = static_cast<int>(std::lround(px->y() / step)) * step;
  if (u < 0 || v < 0 || u >= depth_bounds.cols || v >= depth_bounds.rows) return false;
  return depth_bounds.at<float>(v, u) < c.norm();
}

std::vector<GlassSurface> Navigator::Impl::knownSurfaces() const {
  std::vector<GlassSurface> out;
  for (const GlassSurface& s : smap.surfaces()) {
    if (isDegenerate(s.polygon)) continue;
    GlassSurface light = s.withoutCloud();
    light.polygon = framedPolygon(s);
    out.push_back(std::move(light));
  }
  return out;
}

long Navigator::Impl::insertConfirmed(const GlassSurface& s) {
  return vmap.insertConfirmedGlass(s) + extendToFrame(s);
}

long Navigator::Impl::extendToFrame(const GlassSurface& s) {
  const double reach = config.confirmed_glass_extension;
  Extended& e = extended[s.id];
  // The last march put every voxel it found into the glass layer; the same march over the same voxels
  // would find them all there.
  if (e.stamp >= 0 && !s.polygon.empty() && sameGeometry(s, e.source, e.frame) &&
      !vmap.changedSince(e.stamp, marchBox(s, reach)))
    return 0;
  const long added = vmap.extendGlassToFrame(s, reach);
  e.stamp = vmap.changeStamp();
  e.source = s.polygon;
  e.frame = s.frame;
  return added;
}

void Navigator::Impl::refreshConfirmedGlass() {
  confirmed_observations.resize(smap.size(), 0);
  for (const GlassSurface& s : smap.surfaces()) {
    if (s.state != SurfaceState::Confirmed) continue;
    const auto idx = static_cast<size_t>(s.id);
    if (s.observations == confirmed_observations[idx]) continue;
    insertConfirmed(s);
    confirmed_observations[idx] = s.observations;
  }
}

}  // namespace glassnav
