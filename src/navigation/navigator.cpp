// The Navigator's public API and its step loop; the parts it composes are listed in navigator_impl.hpp.
#include "glassnav/error.hpp"
#include "navigator_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glassnav {

namespace {

bool finiteState(const VehicleState& s) {
  return s.position.allFinite() && s.velocity.allFinite() && s.acceleration.allFinite() &&
         std::isfinite(s.yaw) && std::isfinite(s.yaw_rate);
}

// The config the navigator runs with: the caller's parts bring their own configs.
NavigatorConfig effective(NavigatorConfig config, const NavigatorParts& parts) {
  if (parts.map) config.volumetric = parts.map->config();
  if (parts.detector) config.detector = parts.detector->config();
  config.validate();
  return config;
}

std::shared_ptr<GlassDetector> detectorFor(const PinholeIntrinsics& intrinsics, const NavigatorConfig& config,
                                           std::shared_ptr<GlassDetector> given) {
  if (!given) return std::make_shared<GlassDetector>(intrinsics, config.detector);
  const PinholeIntrinsics& k = given->intrinsics();
  if (k.width != intrinsics.width || k.height != intrinsics.height || k.fx != intrinsics.fx ||
      k.fy != intrinsics.fy || k.cx != intrinsics.cx || k.cy != intrinsics.cy)
    fail("Navigator: the given detector's intrinsics (", k.width, "x", k.height, " px, fx ", k.fx,
         ") differ from the navigator's (", intrinsics.width, "x", intrinsics.height, " px, fx ", intrinsics.fx, ")");
  return given;
}

}  // namespace

Navigator::Impl::Impl(PinholeIntrinsics intrinsics_, NavigatorConfig config_, NavigatorParts parts)
    : config(effective(std::move(config_), parts)),
      intrinsics((intrinsics_.validate(), intrinsics_)),
      vmap_owner(parts.map ? parts.map : std::make_shared<VolumetricMap>(config.volumetric)),
      vmap(*vmap_owner),
      smap(config.surfaces),
      detector(detectorFor(intrinsics, config, std::move(parts.detector))),
      contact(config.contact),
      policy(makeTouchPolicy(config.policy, config.detour_advantage, config.weight_by_confidence)),
      touch(config.planning, config.rest_speed),
      planning(vmap, smap, config.planning.vehicle_radius + config.surface_clearance_margin, config.motionPlanner()),
      safety(vmap, config.planning, config.safety, config.rest_speed) {
  safety.setSeenThrough(&seen_through);
  safety.setTips(config.contact.tips);
  // Avoided surfaces are kept clear of as the rule keeps clear of them (extended to their frames): a
  // plan round the detected outline alone passes within the rule's clearance of the frame-extended one,
  // which then refuses every backup beside it (enclosure soak seed 1039: held there until time ran out).
  planning.setOutline([this](const GlassSurface& s) -> const Polygon2& { return framedPolygon(s); });
}

Navigator::Navigator(PinholeIntrinsics intrinsics, NavigatorConfig config)
    : Navigator(intrinsics, std::move(config), NavigatorParts{}) {}
Navigator::Navigator(PinholeIntrinsics intrinsics, NavigatorConfig config, NavigatorParts parts)
    : impl_(std::make_unique<Impl>(intrinsics, std::move(config), std::move(parts))) {}
Navigator::~Navigator() = default;
Navigator::Navigator(Navigator&&) noexcept = default;
Navigator& Navigator::operator=(Navigator&&) noexcept = default;

void Navigator::setGoal(const Eigen::Vector3d& goal) {
  if (!goal.allFinite()) fail("Navigator::setGoal: goal must be finite (got ", goal.transpose(), ")");
  impl_->flight.setGoal(goal);
  // Obstacles chosen for the previous goal (unreachable ready poses, detours) are reconsidered.
  impl_->unreachable.clear();
  impl_->detoured.clear();
  impl_->sightings_acted_on = false;
}

void Navigator::clearGoal() {
  impl_->flight.clearGoal();
}

void Navigator::addFrame(const RgbdFrame& frame, const std::vector<GlassInstance>& instances) {
  if (!frame.T_world_camera) fail("Navigator::addFrame: the frame carries no T_world_camera");
  if (frame.depth.type() != CV_16UC1 || !frame.depth.isContinuous())
    fail("Navigator::addFrame: depth must be a continuous CV_16UC1 image (got type ", frame.depth.type(),
         ")");
  NavigatorTiming& timing = impl_->stats.timing;
  const ScopedTimer total(timing.total);
  const DepthImageView depth = DepthImageView::fromU16(frame.depth.ptr<std::uint16_t>(), frame.depth.cols,
                                                       frame.depth.rows, frame.depth_scale);
  // Detection first: its planes bound what the depth through the glass may clear.
  FrameDetections d;
  cv::Mat unresolved;
  {
    const ScopedTimer detect(timing.detection);
    d = impl_->detector->detect(frame, instances);  // never fits an instance behind an opening
  }
  impl_->insertDepth(depth, *frame.T_world_camera, &instances, &d);
  {
    const ScopedTimer detect(timing.detection);
    for (const RejectedInstance& r : d.rejected) {
      ++impl_->stats.rejected_detections[static_cast<size_t>(r.reason)];
      if (!wantsPlane(r.reason)) continue;
      ++impl_->stats.unresolved_instances;
      if (!impl_->config.safety.enabled || !impl_->config.safety.strict_glass) continue;
      for (const GlassInstance& inst : instances) {
        if (inst.label != r.label) continue;
        if (unresolved.empty()) unresolved = cv::Mat::zeros(frame.depth.size(), CV_32FC1);
        // Where instances overlap, the nearer frame bounds the glass.
        const float range = std::isnan(r.nearest_support) ? std::numeric_limits<float>::infinity()
                                                           : static_cast<float>(r.nearest_support);
        for (int v = 0; v < unresolved.rows; ++v) {
          const std::uint8_t* m = inst.mask.ptr<std::uint8_t>(v);
          float* out = unresolved.ptr<float>(v);
          for (int u = 0; u < unresolved.cols; ++u)
            if (m[u] && (out[u] == 0.0f || range < out[u])) out[u] = range;
        }
        break;
      }
    }
  }
  if (impl_->config.safety.enabled && impl_->config.safety.strict_glass &&
      (!unresolved.empty() || impl_->safety.unresolvedVoxelCount() > 0)) {
    const ScopedTimer safety(timing.depth_insertion);
    impl_->safety.observeUnresolved(depth, unresolved.empty() ? nullptr : unresolved.ptr<float>(),
                                    impl_->intrinsics, *frame.T_world_camera,
                                    impl_->knownSurfaces());
  }
  impl_->integrateDetections(d.surfaces);
}

void Navigator::addDepth(const DepthImageView& depth, const Eigen::Isometry3d& T_world_camera) {
  const ScopedTimer total(impl_->stats.timing.total);
  impl_->insertDepth(depth, T_world_camera);
}

void Navigator::addDetections(const std::vector<GlassSurface>& detections) {
  const ScopedTimer total(impl_->stats.timing.total);
  impl_->integrateDetections(detections);
}

void Navigator::addContactEvent(const ContactEvent& event, const Eigen::Isometry3d& T_world_body) {
  Impl::PendingEvent e;
  e.type = event.type;
  e.module = event.module;
  // The point is computed now, from the pose when the event happened (throws for a bad module index).
  if (event.type == ContactEventType::Contact) {
    e.point = impl_->contact.contactPoint(T_world_body, event.module);
    e.forward = T_world_body.rotation().col(0);
  }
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

void Navigator::Impl::advance(double t, const VehicleState& state, const std::optional<std::string>& request) {
  const bool goal_changed = flight.goalChanged();
  switch (flight.mode()) {
    case NavigatorMode::Idle:
    case NavigatorMode::Reached:
      if (flight.goal() && goal_changed) decide(t, state, "new goal");
      break;
    case NavigatorMode::Following:
      if (goal_changed) {
        decide(t, state, "new goal");
      } else if (flight.ended(t)) {
        if ((state.position - *flight.goal()).norm() <= config.goal_tolerance) {
          flight.setMode(NavigatorMode::Reached);
          flight.setReason("goal reached");
        } else {
          decide(t, state, "trajectory ended away from the goal");
        }
      } else if (std::string why = monitor(t, false); !why.empty()) {
        if (flight.leg() == FlightState::Leg::Detour && !detoured.empty()) {
          // The detour was chosen with the surfaces and depth known then; what blocks it now (often glass
          // seen only on the way) changes the comparison: choose again, touching allowed.
          detoured.clear();
          why += "; the detour is blocked: detour choices lifted";
        }
        decide(t, state, why);
      }
      break;
    case NavigatorMode::Approaching:
      if (goal_changed) {
        decide(t, state, "new goal");
      } else if (request) {
        decide(t, state, *request);
      } else if (flight.ended(t)) {
        startTouch(t, state);
      } else if (const std::string why = monitor(t, true); !why.empty()) {
        decide(t, state, why);
      }
      break;
    case NavigatorMode::Touching:
      if (flight.ended(t))
        finishTouchWithoutContact(t, state);
      else if (const TouchStop stop = monitorTouch(t); !stop.why.empty())
        stopTouch(t, state, stop);
      break;
    case NavigatorMode::Returning:
      if (flight.ended(t)) finishReturn(t, state);
      break;
    case NavigatorMode::Hovering:
      if (flight.goal() && (goal_changed || request || t >= next_retry_time)) {
        if (!goal_changed) ++stats.hover_retries;
        decide(t, state, goal_changed ? "new goal" : request ? *request : "retry while hovering");
      }
      break;
  }
}

NavigatorCommand Navigator::step(double t, const VehicleState& state) {
  Impl& m = *impl_;
  const ScopedTimer total(m.stats.timing.total);
  if (!std::isfinite(t)) fail("Navigator::step: time must be finite (got ", t, ")");
  if (!finiteState(state)) fail("Navigator::step: vehicle state must be finite");
  const long version = m.flight.version();
  // Where the body is now, no obstacle is: its sphere counts as observed for the committed-safe rule.
  if (m.safety.sweptVoxelCount() == 0) m.safety.markTakeOff(state.position);
  m.safety.markSwept(state.position);
  if (m.came_from.empty() || (m.came_from.back() - state.position).norm() >= m.config.safety.trail_spacing) {
    m.came_from.push_back(state.position);
    if (m.came_from.size() > static_cast<size_t>(m.config.safety.trail_length)) m.came_from.pop_front();
  }
  m.processEvents(t, state);
  // Hovering for want of a path that a dropped verdict may open: try again now.
  if (m.reconsiderUnreachable() && m.mode() == NavigatorMode::Hovering) m.next_retry_time = t;
  if (m.flight.goalEvent() == FlightState::GoalEvent::Cleared) {
    m.flight.goalHandled();
    m.touch.reset();
    m.brake(t, m.plannable(state), m.obstacleIds(), "goal cleared");
    m.flight.setMode(NavigatorMode::Idle);
  }
  m.advance(t, state, m.flight.takeRequest());

  NavigatorCommand& c = m.last_command;
  c.mode = m.mode();
  c.trajectory = m.flight.trajectory();
  c.start_time = m.flight.startTime();
  c.new_trajectory = m.flight.version() != version;
  c.touching = m.mode() == NavigatorMode::Touching;
  c.contact_stop_distance = c.touching ? m.config.contact_stop_distance : 0.0;
  c.reason = m.flight.reason();
  return c;
}

NavigatorMode Navigator::mode() const {
  return impl_->mode();
}
std::optional<Eigen::Vector3d> Navigator::goal() const {
  return impl_->flight.goal();
}
const GlassSurfaceMap& Navigator::surfaces() const {
  return impl_->smap;
}
const VolumetricMap& Navigator::volumetricMap() const {
  return impl_->vmap;
}
VolumetricMap& Navigator::volumetricMap() {
  return impl_->vmap;
}
const GlassDetector& Navigator::detector() const {
  return *impl_->detector;
}
const NavigatorStats& Navigator::stats() const {
  return impl_->stats;
}
const NavigatorConfig& Navigator::config() const {
  return impl_->config;
}
std::optional<TouchAction> Navigator::currentTouch() const {
  return impl_->touch.action();
}
std::vector<int> Navigator::obstacleSurfaces() const {
  const ObstacleSet ids = impl_->obstacleIds();
  return {ids.begin(), ids.end()};
}
bool Navigator::sensorFaulted() const {
  return impl_->faulted();
}
const NavigatorCommand& Navigator::lastCommand() const {
  return impl_->last_command;
}

}  // namespace glassnav
