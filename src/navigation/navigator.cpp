#include "glassnav/error.hpp"
#include "navigator_impl.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

namespace {

NavigatorConfig validated(NavigatorConfig config) {
  config.validate();
  // The policy decides where a touch aims (subsec:navigation for Paper; the crossing for Smart).
  config.planning.touch.target =
      config.policy == TouchPolicy::Smart ? TouchTarget::Crossing : TouchTarget::Centroid;
  return config;
}

bool finiteState(const VehicleState& s) {
  return s.position.allFinite() && s.velocity.allFinite() && s.acceleration.allFinite() &&
         std::isfinite(s.yaw) && std::isfinite(s.yaw_rate);
}

}  // namespace

Navigator::Impl::Impl(PinholeIntrinsics intrinsics_, NavigatorConfig config_)
    : config(validated(std::move(config_))),
      intrinsics((intrinsics_.validate(), intrinsics_)),
      vmap(config.volumetric),
      smap(config.surfaces),
      detector(intrinsics, config.detector),
      contact(config.contact),
      touch_planner(config.planning),
      obstacles(vmap, config.planning.vehicle_radius + config.surface_clearance_margin),
      planner(obstacles, config.motionPlanner()),
      safety(vmap, config.planning, config.safety, config.rest_speed) {}

bool Navigator::Impl::actionable(const GlassSurface& s) const {
  return blocksTrajectory(s.state) && s.observations >= config.min_observations && !isDegenerate(s.polygon);
}

std::set<int> Navigator::Impl::obstacleIds() const {
  std::set<int> ids;
  const bool all = config.policy == TouchPolicy::NoContact || faulted();
  for (const GlassSurface& s : smap.surfaces()) {
    if (!actionable(s)) continue;
    if (all || unreachable.count(s.id) || detoured.count(s.id)) ids.insert(s.id);
  }
  return ids;
}

std::set<int> Navigator::Impl::withAllActionable(std::set<int> ids) const {
  for (const GlassSurface& s : smap.surfaces())
    if (actionable(s)) ids.insert(s.id);
  return ids;
}

void Navigator::Impl::configureObstacles(const std::set<int>& ids) {
  obstacles.clear();
  for (int id : ids) obstacles.add(smap.surface(id));
}

std::vector<GlassSurface> Navigator::Impl::safetyList(const std::set<int>& exclude) const {
  std::vector<GlassSurface> out;
  for (const GlassSurface& s : smap.surfaces()) {
    if (!actionable(s) || exclude.count(s.id)) continue;
    GlassSurface light;
    light.id = s.id;
    light.state = s.state;
    light.centroid = s.centroid;
    light.normal = s.normal;
    light.frame = s.frame;
    light.polygon = framedPolygon(s);
    light.observations = s.observations;
    light.confidence = s.confidence;
    out.push_back(std::move(light));
  }
  return out;
}

const Polygon2& Navigator::Impl::framedPolygon(const GlassSurface& s) const {
  Framed& f = framed[s.id];
  if (f.map_version != map_version || f.observations != s.observations) {
    f.polygon = vmap.framedPolygon(s, config.confirmed_glass_extension);
    f.map_version = map_version;
    f.observations = s.observations;
  }
  return f.polygon;
}

std::vector<GlassSurface> Navigator::Impl::ruleSurfaces(const Eigen::Vector3d& position) const {
  std::vector<GlassSurface> out;
  for (const GlassSurface& s : smap.surfaces()) {
    if (!(actionable(s) || (s.state == SurfaceState::Confirmed && !isDegenerate(s.polygon)))) continue;
    GlassSurface light;
    light.id = s.id;
    light.state = s.state;
    light.frame = s.frame;
    light.polygon = framedPolygon(s);
    if (distanceToSurfacePolygon(light.frame, light.polygon, position) < config.planning.vehicle_radius) continue;
    out.push_back(std::move(light));
  }
  return out;
}

int Navigator::Impl::exemptId(NavigatorMode m) const {
  return touch && (m == NavigatorMode::Approaching || m == NavigatorMode::Touching) ? touch->surface_id : -1;
}

VehicleState Navigator::Impl::plannable(const VehicleState& state) const {
  return planner.plannable(state);
}

void Navigator::Impl::setTrajectory(MinSnapTrajectory t_new, double t0, NavigatorMode new_mode,
                                    const std::string& why) {
  trajectory = std::make_shared<const MinSnapTrajectory>(std::move(t_new));
  start_time = t0;
  ++trajectory_version;
  mode = new_mode;
  stepping_out = false;
  on_detour = false;
  reason = why;
  // The new trajectory has not been checked against anything that arrived after it was planned.
  planned_map_version = map_version;
  planned_surface_version = surface_version;
  checked_surface_version = surface_version;
  last_check_time = t0;
}

bool Navigator::Impl::ended(double t) const {
  return !trajectory || t >= start_time + trajectory->duration() - 1e-9;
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
    if (insertConfirmed(s) > 0) ++map_version;
    confirmed_observations[idx] = s.observations;
  }
}

// ---------------------------------------------------------------------------------------------------

Navigator::Navigator(PinholeIntrinsics intrinsics, NavigatorConfig config)
    : impl_(std::make_unique<Impl>(intrinsics, std::move(config))) {}
Navigator::~Navigator() = default;
Navigator::Navigator(Navigator&&) noexcept = default;
Navigator& Navigator::operator=(Navigator&&) noexcept = default;

void Navigator::setGoal(const Eigen::Vector3d& goal) {
  if (!goal.allFinite()) fail("Navigator::setGoal: goal must be finite (got ", goal.transpose(), ")");
  impl_->goal = goal;
  impl_->goal_changed = true;
  impl_->goal_cleared = false;
  // Obstacles chosen for the previous goal (unreachable ready poses, detours) are reconsidered.
  impl_->unreachable.clear();
  impl_->detoured.clear();
}

void Navigator::clearGoal() {
  impl_->goal.reset();
  impl_->goal_changed = false;
  impl_->goal_cleared = true;
}

void Navigator::addFrame(const RgbdFrame& frame, const std::vector<GlassInstance>& instances) {
  if (!frame.T_world_camera) fail("Navigator::addFrame: the frame carries no T_world_camera");
  if (frame.depth.type() != CV_16UC1 || !frame.depth.isContinuous())
    fail("Navigator::addFrame: depth must be a continuous CV_16UC1 image (got type ", frame.depth.type(),
         ")");
  NavigatorTiming& timing = impl_->stats.timing;
  const ScopedTimer total(timing.total);
  impl_->insertDepth(DepthImageView::fromU16(frame.depth.ptr<std::uint16_t>(), frame.depth.cols,
                                             frame.depth.rows, frame.depth_scale),
                     *frame.T_world_camera);
  std::vector<GlassSurface> detections;
  {
    const ScopedTimer detect(timing.detection);
    FrameDetections d = impl_->detector.detect(frame, instances);
    detections = std::move(d.surfaces);
    for (const RejectedInstance& r : d.rejected) ++impl_->stats.rejected_detections[static_cast<size_t>(r.reason)];
  }
  impl_->integrateDetections(detections);
}

void Navigator::addDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera) {
  const ScopedTimer total(impl_->stats.timing.total);
  impl_->insertDepth(depth, T_world_camera);
}

void Navigator::addDetections(const std::vector<GlassSurface>& detections) {
  const ScopedTimer total(impl_->stats.timing.total);
  impl_->integrateDetections(detections);
}

void Navigator::Impl::insertDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera) {
  InsertStats s;
  {
    const ScopedTimer insertion(stats.timing.depth_insertion);
    s = vmap.insertDepth(depth, intrinsics, T_world_camera);
  }
  if (s.changed_voxels > 0) ++map_version;
  // The frame of a confirmed pane may be mapped only now (it was outside the image at the touch).
  if (s.changed_voxels > 0 && config.confirmed_glass_extension > 0)
    for (const GlassSurface* g : smap.withState(SurfaceState::Confirmed))
      if (extendToFrame(*g) > 0) ++map_version;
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

void Navigator::addContactEvent(const ContactEvent& event, const Eigen::Isometry3d& T_world_body) {
  Impl::PendingEvent e;
  e.type = event.type;
  e.module = event.module;
  // The point is computed now, from the pose when the event happened (throws for a bad module index).
  if (event.type == ContactEventType::Contact)
    e.point = impl_->contact.contactPoint(T_world_body, event.module);
  impl_->pending.push_back(e);
}

bool Navigator::addContactEvent(const ContactEvent& event, const PoseBuffer& poses) {
  const std::optional<Eigen::Isometry3d> T_world_body = poses.at(event.t);
  if (!T_world_body) {
    ++impl_->stats.events_without_pose;
    return false;
  }
  addContactEvent(event, *T_world_body);
  return true;
}

NavigatorCommand Navigator::step(double t, const VehicleState& state) {
  Impl& m = *impl_;
  const ScopedTimer total(m.stats.timing.total);
  if (!std::isfinite(t)) fail("Navigator::step: time must be finite (got ", t, ")");
  if (!finiteState(state)) fail("Navigator::step: vehicle state must be finite");
  const long version = m.trajectory_version;
  // Where the body is now, no obstacle is: its sphere counts as observed for the committed-safe rule.
  if (m.safety.sweptVoxelCount() == 0) m.safety.markTakeOff(state.position);
  m.safety.markSwept(state.position);
  if (m.came_from.empty() || (m.came_from.back() - state.position).norm() >= 0.05) {
    m.came_from.push_back(state.position);
    if (m.came_from.size() > 200) m.came_from.pop_front();
  }
  m.processEvents(t, state);
  // Hovering for want of a path that a dropped verdict may open: try again now.
  if (m.reconsiderUnreachable() && m.mode == NavigatorMode::Hovering) m.next_retry_time = t;
  if (m.goal_cleared) {
    m.goal_cleared = false;
    m.touch.reset();
    m.brake(t, m.plannable(state), m.obstacleIds(), "goal cleared");
    m.mode = NavigatorMode::Idle;
  }
  const bool replan_request = m.request_replan;
  const std::string request_reason = m.request_reason;
  switch (m.mode) {
    case NavigatorMode::Idle:
    case NavigatorMode::Reached:
      if (m.goal && m.goal_changed) m.decide(t, state, "new goal");
      break;
    case NavigatorMode::Following:
      if (m.goal_changed) {
        m.decide(t, state, "new goal");
      } else if (m.ended(t)) {
        if ((state.position - *m.goal).norm() <= m.config.goal_tolerance) {
          m.mode = NavigatorMode::Reached;
          m.reason = "goal reached";
        } else {
          m.decide(t, state, "trajectory ended away from the goal");
        }
      } else if (std::string why = m.monitor(t, false); !why.empty()) {
        if (m.on_detour && !m.detoured.empty()) {
          // The detour was chosen with the surfaces and depth known then; what blocks it now (often glass
          // seen only on the way) changes the comparison: choose again, touching allowed.
          m.detoured.clear();
          why += "; the detour is blocked: detour choices lifted";
        }
        m.decide(t, state, why);
      }
      break;
    case NavigatorMode::Approaching:
      if (m.goal_changed) {
        m.decide(t, state, "new goal");
      } else if (replan_request) {
        m.decide(t, state, request_reason);
      } else if (m.ended(t)) {
        m.startTouch(t, state);
      } else if (const std::string why = m.monitor(t, true); !why.empty()) {
        m.decide(t, state, why);
      }
      break;
    case NavigatorMode::Touching:
      if (m.ended(t)) m.finishTouchWithoutContact(t, state);
      break;
    case NavigatorMode::Returning:
      if (m.ended(t)) m.finishReturn(t, state);
      break;
    case NavigatorMode::Hovering:
      if (m.goal && (m.goal_changed || replan_request || t >= m.next_retry_time)) {
        if (!m.goal_changed) ++m.stats.hover_retries;
        m.decide(t, state,
                 m.goal_changed   ? "new goal"
                 : replan_request ? request_reason
                                  : "retry while hovering");
      }
      break;
  }
  m.request_replan = false;
  m.request_reason.clear();

  NavigatorCommand& c = m.last_command;
  c.mode = m.mode;
  c.trajectory = m.trajectory;
  c.start_time = m.start_time;
  c.new_trajectory = m.trajectory_version != version;
  c.touching = m.mode == NavigatorMode::Touching;
  c.contact_stop_distance = c.touching ? m.config.contact_stop_distance : 0.0;
  c.reason = m.reason;
  return c;
}

NavigatorMode Navigator::mode() const {
  return impl_->mode;
}
std::optional<Eigen::Vector3d> Navigator::goal() const {
  return impl_->goal;
}
const GlassSurfaceMap& Navigator::surfaces() const {
  return impl_->smap;
}
const VolumetricMap& Navigator::volumetricMap() const {
  return impl_->vmap;
}
VolumetricMap& Navigator::volumetricMap() {
  // The caller may write into the map; the next checks must look at it again.
  ++impl_->map_version;
  return impl_->vmap;
}
const GlassDetector& Navigator::detector() const {
  return impl_->detector;
}
const NavigatorStats& Navigator::stats() const {
  return impl_->stats;
}
const NavigatorConfig& Navigator::config() const {
  return impl_->config;
}
std::optional<TouchAction> Navigator::currentTouch() const {
  return impl_->touch;
}
std::vector<int> Navigator::obstacleSurfaces() const {
  const std::set<int> ids = impl_->obstacleIds();
  return {ids.begin(), ids.end()};
}
bool Navigator::sensorFaulted() const {
  return impl_->faulted();
}
const NavigatorCommand& Navigator::lastCommand() const {
  return impl_->last_command;
}

}  // namespace glassnav
