// The navigator's maps and the surface lists its checks use: depth and detections in, confirmed glass
// into the glass layer, the obstacle sets of the policy, and the light surface lists of the safety check
// and the committed-safe rule.
#include "navigator_impl.hpp"

namespace glassnav {

void Navigator::Impl::insertDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera) {
  InsertStats s;
  {
    const ScopedTimer insertion(stats.timing.depth_insertion);
    s = vmap.insertDepth(depth, intrinsics, T_world_camera);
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
  return blocksTrajectory(s.state) && s.observations >= config.min_observations && !isDegenerate(s.polygon);
}

ObstacleSet Navigator::Impl::obstacleIds() const {
  ObstacleSet ids;
  const bool all = !policy->touches() || faulted();
  for (const GlassSurface& s : smap.surfaces()) {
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

ObstacleSet Navigator::Impl::withoutSurfacesAt(ObstacleSet ids, const Eigen::Vector3d& position) const {
  for (auto it = ids.begin(); it != ids.end();) {
    const GlassSurface& s = smap.surface(*it);
    if (distanceToSurfacePolygon(s.frame, s.polygon, position) < planning.clearance())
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

const Polygon2& Navigator::Impl::framedPolygon(const GlassSurface& s) const {
  Framed& f = framed[s.id];
  if (f.map_version != mapVersion() || f.observations != s.observations) {
    f.polygon = vmap.framedPolygon(s, config.confirmed_glass_extension);
    f.map_version = mapVersion();
    f.observations = s.observations;
  }
  return f.polygon;
}

std::vector<GlassSurface> Navigator::Impl::ruleSurfaces(const Eigen::Vector3d& position) const {
  const bool strict = config.safety.strict_glass;
  std::vector<GlassSurface> out;
  for (const GlassSurface& s : smap.surfaces()) {
    // Strict: every blocking surface seen at least once: a pane seen once is not yet acted on, but where
    // the vehicle could be before it could stop must stay clear of it.
    const bool kept = strict ? blocksTrajectory(s.state) || s.state == SurfaceState::Confirmed
                             : actionable(s) || s.state == SurfaceState::Confirmed;
    if (!kept || isDegenerate(s.polygon)) continue;
    GlassSurface light = s.withoutCloud();
    light.polygon = framedPolygon(s);
    // Not strict: a surface the vehicle is already within the radius of is left out (it may only
    // leave); strict, the rule itself lets a check that starts near one only leave it.
    if (!strict && distanceToSurfacePolygon(light.frame, light.polygon, position) < config.planning.vehicle_radius)
      continue;
    out.push_back(std::move(light));
  }
  return out;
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
  return vmap.extendGlassToFrame(s, config.confirmed_glass_extension);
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
